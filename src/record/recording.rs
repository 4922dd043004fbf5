//! The Rerun recording of a run (feature `rerun`). Entity paths (stable; see docs/usage.md):
//!
//! - `world/<fixture>` (`world/table`, `world/board`): the task's fixtures, static;
//!   `world/robot/<link>`: the robot's body
//!   (everything but the right arm) at its standing posture, static;
//! - `demos/<i>/arm/<link>`, `demos/<i>/objects/<name>`: the right arm and the objects of
//!   demonstration i, posed on the `sim_time` timeline (s from its start) and on `step`
//!   (sample index);
//! - `demos/<i>/hand` (world frame) and `demos/<i>/hand_rel` (relative to the goal, drawn at
//!   the demonstrated goal): hand paths; `demos/<i>/theta/<joint>`: joint angles (scalars);
//! - `model/x/states/<k>` and `model/theta/states/<k>`: GMM states as 1- and 2-sigma ellipsoids
//!   (hand states at the goal; joint states over the first three joints); `model/x/desired`: x_d(t) at
//!   the goal; `model/x/weights`: W_x(t) as a chain of 1-sigma ellipsoids along it;
//! - `reproductions/<context>/hand` (x'(t)), `.../desired` (x_d at the goal), `.../desired_joints`
//!   (f(theta_d(t))), `.../collisions` (points), `.../cost` (H(t), scalars),
//!   `.../arm/<link>` (the arm), on `step` and on `sim_time` over the demonstrations' mean
//!   duration;
//! - `reproductions/<context>/physics/arm/<link>`, `.../physics/objects/<name>` and
//!   `.../physics/hand`: the metric reproduction replayed in rapier3d (the arm as its motors
//!   moved it, the objects, the hand's path), on `sim_time` at 15 Hz;
//! - `costmap/grid` (cells where the task's `[display]` puts them: at the goals on the goal's
//!   support, or in a plane such as the pan-tilt plane in front of the face;
//!   cells out of the arm's reach veiled towards white),
//!   `costmap/image` (the map as an image), `costmap/contexts` (the named contexts).

use super::Artifacts;
use super::cost_color_plain as cost_color;
use crate::data::Modality;
use crate::robot::{Robot, Shape};
use crate::scene::{SceneLayout, scene_shapes};
use nalgebra::{Isometry3, Matrix3, Vector3};
use rerun::{RecordingStream, RecordingStreamBuilder};
use std::path::Path;

/// Why a recording could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The rerun SDK failed.
    #[error("rerun: {0}")]
    Rerun(#[from] rerun::RecordingStreamError),
    /// Flushing the recording failed.
    #[error("rerun: {0}")]
    Flush(#[from] rerun::sink::SinkFlushError),
    /// The file could not be moved into place.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

const PALETTE: [[u8; 3]; 6] = [
    [230, 85, 13],
    [49, 130, 189],
    [49, 163, 84],
    [117, 107, 177],
    [222, 45, 38],
    [99, 99, 99],
];

fn f(v: f64) -> f32 {
    v as f32
}

fn pose(iso: &Isometry3<f64>) -> rerun::Transform3D {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    rerun::Transform3D::from_translation_rotation(
        [f(t.x), f(t.y), f(t.z)],
        rerun::Quaternion::from_xyzw([f(q.i), f(q.j), f(q.k), f(q.w)]),
    )
}

fn point(v: &Vector3<f64>) -> [f32; 3] {
    [f(v.x), f(v.y), f(v.z)]
}

/// Logs one primitive shape at `path` (its own transform, then the shape).
fn log_shape(
    rec: &RecordingStream,
    path: &str,
    origin: &Isometry3<f64>,
    shape: &Shape,
    color: [u8; 3],
) -> Result<(), RecordingError> {
    rec.log_static(path, &pose(origin))?;
    Ok(match shape {
        Shape::Box { half_extents: h } => rec.log_static(
            path,
            &rerun::Boxes3D::from_half_sizes([point(h)]).with_colors([color]),
        ),
        Shape::Cylinder {
            radius,
            half_length,
        } => rec.log_static(
            path,
            &rerun::Cylinders3D::from_lengths_and_radii([f(2.0 * half_length)], [f(*radius)])
                .with_colors([color]),
        ),
        Shape::Sphere { radius } => rec.log_static(
            path,
            &rerun::Ellipsoids3D::from_radii([f(*radius)]).with_colors([color]),
        ),
        Shape::ConvexMesh(hull) => rec.log_static(
            path,
            &rerun::Mesh3D::new(hull.vertices.iter().map(|p| point(&p.coords)))
                .with_triangle_indices(hull.triangles.iter().copied())
                .with_albedo_factor(rerun::Rgba32::from_rgb(color[0], color[1], color[2])),
        ),
    }?)
}

fn log_link(
    rec: &RecordingStream,
    path: &str,
    robot: &Robot,
    link: usize,
    color: [u8; 3],
) -> Result<(), RecordingError> {
    // A link drawn by its visual primitives, or where its visuals are meshes (not read) by
    // its collision shapes.
    let l = &robot.links[link];
    let shapes = if l.visuals.is_empty() {
        &l.collisions
    } else {
        &l.visuals
    };
    for (i, g) in shapes.iter().enumerate() {
        log_shape(rec, &format!("{path}/shape{i}"), &g.origin, &g.shape, color)?;
    }
    Ok(())
}

/// The principal axes of a 3x3 covariance: 1-sigma half sizes and the rotation taking the
/// axes to the world (eigenvectors, made a proper rotation).
fn principal_axes(cov: &Matrix3<f64>) -> ([f64; 3], rerun::Quaternion) {
    let eig = nalgebra::SymmetricEigen::new(*cov);
    let mut r = eig.eigenvectors;
    if r.determinant() < 0.0 {
        r.column_mut(2).neg_mut();
    }
    let q = *nalgebra::UnitQuaternion::from_matrix(&r).quaternion();
    let half = [0, 1, 2].map(|i| eig.eigenvalues[i].max(0.0).sqrt());
    (
        half,
        rerun::Quaternion::from_xyzw([f(q.i), f(q.j), f(q.k), f(q.w)]),
    )
}

/// 1- and 2-sigma ellipsoids of a 3x3 covariance centred at `c`.
fn ellipsoids(
    c: &Vector3<f64>,
    cov: &Matrix3<f64>,
    color: [u8; 3],
    sigmas: &[f64],
) -> rerun::Ellipsoids3D {
    let (axes, q) = principal_axes(cov);
    let half = |s: f64| axes.map(|a| f(s * a));
    rerun::Ellipsoids3D::from_centers_and_half_sizes(
        sigmas.iter().map(|_| point(c)),
        sigmas.iter().map(|s| half(*s)),
    )
    .with_quaternions(sigmas.iter().map(|_| q))
    .with_colors(sigmas.iter().map(|s| {
        if *s <= 1.0 {
            color
        } else {
            [color[0] / 2, color[1] / 2, color[2] / 2]
        }
    }))
    .with_fill_mode(rerun::components::FillMode::MajorWireframe)
}

/// Writes the recording of a run to `path` (through a temporary file, then renamed).
pub fn write_recording(path: &Path, a: &Artifacts) -> Result<(), RecordingError> {
    let tmp = crate::atomic::temp_path(path);
    let rec = RecordingStreamBuilder::new("imitate")
        .with_blueprint(blueprint(a))
        .save(&tmp)?;
    log_run(&rec, a)?;
    rec.flush_blocking()?;
    drop(rec);
    std::fs::rename(&tmp, path).map_err(|source| RecordingError::Io {
        path: path.into(),
        source,
    })?;
    Ok(())
}

/// The layout the viewer opens with: on the left, two tabs of 3-D views, the scene (the
/// demonstrations, the model and the kinematic reproductions) and the physics replays (the scene
/// with the replayed arms and objects); joint angles, the cost H(t) and the cost map image
/// stacked on the right.
fn blueprint(a: &Artifacts) -> rerun::blueprint::Blueprint {
    use rerun::blueprint::{
        Blueprint, ContainerLike, Horizontal, Spatial2DView, Spatial3DView, Tabs, TimeSeriesView,
        Vertical,
    };
    // Entity filters take a trailing `/**` only; time-series views show scalars only, so the
    // whole subtree can be given. The joint-space states (radians) stay out of the 3-D scene.
    let replays: Vec<String> = a
        .judged()
        .map(|r| format!("/reproductions/{}/physics/**", r.reproduction.context))
        .collect();
    let mut scene_filter: Vec<String> = [
        "+ /world/**",
        "+ /demos/**",
        "+ /model/x/**",
        "+ /reproductions/**",
        "+ /costmap/grid",
        "+ /costmap/contexts",
    ]
    .map(String::from)
    .to_vec();
    scene_filter.extend(replays.iter().map(|r| format!("- {r}")));
    let scene = Spatial3DView::new("scene")
        .with_origin("/")
        .with_contents(scene_filter);
    let mut physics_filter = vec!["+ /world/**".to_string()];
    physics_filter.extend(replays.iter().map(|r| format!("+ {r}")));
    let physics = Spatial3DView::new("physics replays")
        .with_origin("/")
        .with_contents(physics_filter);
    let joints =
        TimeSeriesView::new("demonstrations: joint angles (rad)").with_contents(["+ /demos/**"]);
    let cost =
        TimeSeriesView::new("reproductions: cost H(t)").with_contents(["+ /reproductions/**"]);
    let map = Spatial2DView::new("cost map").with_contents(["+ /costmap/image"]);
    let side: Vec<ContainerLike> = vec![joints.into(), cost.into(), map.into()];
    let views: Vec<ContainerLike> = vec![scene.into(), physics.into()];
    let root: Vec<ContainerLike> = vec![Tabs::new(views).into(), Vertical::new(side).into()];
    Blueprint::new(Horizontal::new(root).with_column_shares([3.0, 2.0]))
}

fn log_run(rec: &RecordingStream, a: &Artifacts) -> Result<(), RecordingError> {
    let (robot, layout) = (&a.arm.robot, &a.layout);
    rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    // Scene and body, static.
    let objects = &layout.task.def.objects;
    for (name, p, shape) in scene_shapes(layout) {
        if let Some(o) = objects
            .iter()
            .find(|o| o.name == name && o.role == crate::task::Role::Fixture)
        {
            log_shape(rec, &format!("world/{name}"), &p, &shape, o.color)?;
        }
    }
    let poses = layout.link_poses(&a.arm, a.desired.theta[0].as_slice());
    let arm = a.arm.moved_links.clone();
    for (i, link) in robot.links.iter().enumerate() {
        if arm.contains(&i) || (link.visuals.is_empty() && link.collisions.is_empty()) {
            continue;
        }
        let path = format!("world/robot/{}", link.name);
        rec.log_static(path.as_str(), &pose(&poses[i]))?;
        log_link(rec, &path, robot, i, [190, 190, 200])?;
    }
    let goal = layout.goal_marker(&a.arm);
    rec.log_static(
        "world/goal",
        &rerun::Points3D::new([point(&goal)])
            .with_radii([0.006f32])
            .with_colors([[255, 0, 0]])
            .with_labels(["goal"]),
    )?;
    log_demos(rec, a, &arm, &goal)?;
    log_model(rec, a, &goal)?;
    log_reproductions(rec, a, &arm)?;
    log_costmap(rec, a)?;
    Ok(())
}

fn log_arm_pose(
    rec: &RecordingStream,
    prefix: &str,
    robot: &Robot,
    poses: &[Isometry3<f64>],
    arm: &[usize],
) -> Result<(), RecordingError> {
    for &i in arm {
        rec.log(
            format!("{prefix}/arm/{}", robot.links[i].name),
            &pose(&poses[i]),
        )?;
    }
    Ok(())
}

/// The arm's link shapes, static, under `<prefix>/arm/<link>`.
fn log_arm_shapes(
    rec: &RecordingStream,
    prefix: &str,
    robot: &Robot,
    arm: &[usize],
    color: [u8; 3],
) -> Result<(), RecordingError> {
    for &i in arm {
        log_link(
            rec,
            &format!("{prefix}/arm/{}", robot.links[i].name),
            robot,
            i,
            color,
        )?;
    }
    Ok(())
}

/// The true hand path of a run of frames, static, as `<prefix>/hand`.
fn log_hand_path(
    rec: &RecordingStream,
    prefix: &str,
    frames: &[crate::sim::Frame],
    color: [u8; 3],
) -> Result<(), RecordingError> {
    let hand: Vec<[f32; 3]> = frames
        .iter()
        .map(|fr| [f(fr.hand[0]), f(fr.hand[1]), f(fr.hand[2])])
        .collect();
    log_strip(rec, &format!("{prefix}/hand"), hand, color, 0.0015)
}

/// One static polyline at `path`.
fn log_strip(
    rec: &RecordingStream,
    path: &str,
    points: Vec<[f32; 3]>,
    color: [u8; 3],
    radius: f32,
) -> Result<(), RecordingError> {
    rec.log_static(
        path,
        &rerun::LineStrips3D::new([points])
            .with_colors([color])
            .with_radii([radius]),
    )?;
    Ok(())
}

/// The objects' poses of one frame, under `<prefix>/objects/<name>`.
fn log_objects(
    rec: &RecordingStream,
    prefix: &str,
    fr: &crate::sim::Frame,
) -> Result<(), RecordingError> {
    for (name, p, r) in &fr.objects {
        let iso = Isometry3::from_parts(
            nalgebra::Translation3::new(p[0], p[1], p[2]),
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                r[3], r[0], r[1], r[2],
            )),
        );
        rec.log(format!("{prefix}/objects/{name}"), &pose(&iso))?;
    }
    Ok(())
}

/// The objects' shapes, static, under their posed entities `<prefix>/objects/<name>/shape`.
fn log_object_shapes(
    rec: &RecordingStream,
    prefix: &str,
    layout: &SceneLayout,
    fr: &crate::sim::Frame,
) -> Result<(), RecordingError> {
    let shapes = scene_shapes(layout);
    for (name, _, _) in &fr.objects {
        if let Some((_, _, shape)) = shapes.iter().find(|(n, _, _)| n == name) {
            let color = layout
                .task
                .def
                .objects
                .iter()
                .find(|o| o.name == *name)
                .map_or([150, 150, 150], |o| o.color);
            log_shape(
                rec,
                &format!("{prefix}/objects/{name}/shape"),
                &Isometry3::identity(),
                shape,
                color,
            )?;
        }
    }
    Ok(())
}

fn log_demos(
    rec: &RecordingStream,
    a: &Artifacts,
    arm: &[usize],
    goal: &Vector3<f64>,
) -> Result<(), RecordingError> {
    let (robot, layout) = (&a.arm.robot, &a.layout);
    for d in &a.demos.train {
        let prefix = format!("demos/{}", d.index);
        let color = PALETTE[(d.index - 1) % PALETTE.len()];
        log_arm_shapes(rec, &prefix, robot, arm, color)?;
        log_hand_path(rec, &prefix, &d.frames, color)?;
        let rel: Vec<[f32; 3]> = (0..d.hand.len())
            .map(|n| {
                let x = d.hand.row(n);
                [f(goal.x + x[0]), f(goal.y + x[1]), f(goal.z + x[2])]
            })
            .collect();
        log_strip(rec, &format!("{prefix}/hand_rel"), rel, color, 0.001)?;
        for (k, fr) in d.frames.iter().enumerate() {
            rec.set_duration_secs("sim_time", fr.t_s);
            rec.set_time_sequence("step", k as i64);
            log_arm_pose(
                rec,
                &prefix,
                robot,
                &layout.link_poses(&a.arm, &fr.arm),
                arm,
            )?;
            log_objects(rec, &prefix, fr)?;
            for (name, v) in a.arm.joint_names().iter().zip(&fr.arm) {
                rec.log(format!("{prefix}/theta/{name}"), &rerun::Scalars::new([*v]))?;
            }
        }
        if let Some(fr) = d.frames.first() {
            log_object_shapes(rec, &prefix, layout, fr)?;
        }
    }
    rec.reset_time();
    Ok(())
}

fn log_model(
    rec: &RecordingStream,
    a: &Artifacts,
    goal: &Vector3<f64>,
) -> Result<(), RecordingError> {
    for (name, shift) in [(Modality::X, *goal), (Modality::Theta, Vector3::zeros())] {
        let model = &a.models[name];
        for (k, (m, c)) in model
            .gmm
            .means
            .iter()
            .zip(&model.gmm.covariances)
            .enumerate()
        {
            let mean = Vector3::new(m[0], m[1], m[2]) + shift;
            let cov = Matrix3::from_fn(|r, q| c[r][q]);
            let color = PALETTE[k % PALETTE.len()];
            rec.log_static(
                format!("model/{name}/states/{k}"),
                &ellipsoids(&mean, &cov, color, &[1.0, 2.0]),
            )?;
        }
    }
    let d = &a.desired;
    let path: Vec<[f32; 3]> = d.x.iter().map(|x| point(&(x + goal))).collect();
    log_strip(rec, "model/x/desired", path, [20, 20, 20], 0.002)?;
    let mut centers = Vec::new();
    let mut halves = Vec::new();
    let mut quats = Vec::new();
    for k in (0..d.len()).step_by(5) {
        let cov = d.w_x[k].try_inverse().unwrap_or_else(Matrix3::zeros);
        let (half, q) = principal_axes(&cov);
        centers.push(point(&(d.x[k] + goal)));
        halves.push(half.map(f));
        quats.push(q);
    }
    rec.log_static(
        "model/x/weights",
        &rerun::Ellipsoids3D::from_centers_and_half_sizes(centers, halves)
            .with_quaternions(quats)
            .with_colors([[120, 120, 220]])
            .with_fill_mode(rerun::components::FillMode::MajorWireframe),
    )?;
    Ok(())
}

fn log_reproductions(
    rec: &RecordingStream,
    a: &Artifacts,
    arm: &[usize],
) -> Result<(), RecordingError> {
    let robot = &a.arm.robot;
    let duration_s = a.grasp.duration_s;
    for reproduced in a.judged() {
        let r = &reproduced.reproduction;
        let prefix = format!("reproductions/{}", r.context);
        let strip = |v: &[Vector3<f64>]| v.iter().map(point).collect::<Vec<_>>();
        for (name, points, color, radius) in [
            ("hand", &r.hand_world, [31, 119, 180], 0.002),
            ("desired", &r.desired_hand_world, [44, 160, 44], 0.0012),
            (
                "desired_joints",
                &r.desired_joints_hand_world,
                [255, 127, 14],
                0.0012,
            ),
        ] {
            log_strip(
                rec,
                &format!("{prefix}/{name}"),
                strip(points),
                color,
                radius,
            )?;
        }
        rec.log_static(
            format!("{prefix}/goal"),
            &rerun::Points3D::new([point(&r.goal)])
                .with_radii([0.005f32])
                .with_colors([[255, 0, 0]]),
        )?;
        let hits: Vec<[f32; 3]> = r
            .collisions
            .iter()
            .map(|c| point(&r.hand_world[c.step]))
            .collect();
        rec.log_static(
            format!("{prefix}/collisions"),
            &rerun::Points3D::new(hits)
                .with_radii([0.006f32])
                .with_colors([[255, 0, 255]]),
        )?;
        log_arm_shapes(rec, &prefix, robot, arm, [31, 119, 180])?;
        let context_layout = &r.layout;
        let n = r.theta.len().max(2);
        for (k, q) in r.theta.iter().enumerate() {
            // Both timelines: the reproduction plays alongside the demonstrations on `sim_time`
            // (over their mean duration) and step by step on `step`.
            rec.set_time_sequence("step", k as i64);
            rec.set_duration_secs("sim_time", duration_s * k as f64 / (n - 1) as f64);
            rec.log(format!("{prefix}/cost"), &rerun::Scalars::new([r.cost[k]]))?;
            let poses = context_layout.link_poses(&a.arm, q.as_slice());
            log_arm_pose(rec, &prefix, robot, &poses, arm)?;
        }
        rec.reset_time();
        if let Some(p) = &reproduced.physics {
            log_replay(rec, &format!("{prefix}/physics"), p, &a.arm, r, arm)?;
        }
    }
    rec.reset_time();
    Ok(())
}

/// The physics replay of a reproduction on `sim_time`: the arm as the motors moved it, the
/// objects as they were pushed or carried, and the hand's path.
fn log_replay(
    rec: &RecordingStream,
    prefix: &str,
    p: &crate::reproduce::PhysicsOutcome,
    model: &crate::robot::Arm,
    r: &crate::reproduce::Reproduction,
    arm: &[usize],
) -> Result<(), RecordingError> {
    let robot = &model.robot;
    let color = [214, 39, 40];
    log_arm_shapes(rec, prefix, robot, arm, color)?;
    log_hand_path(rec, prefix, &p.frames, color)?;
    if let Some(fr) = p.frames.first() {
        log_object_shapes(rec, prefix, &r.layout, fr)?;
    }
    for fr in &p.frames {
        rec.set_duration_secs("sim_time", fr.t_s);
        let poses = r.layout.link_poses(model, &fr.arm);
        log_arm_pose(rec, prefix, robot, &poses, arm)?;
        log_objects(rec, prefix, fr)?;
    }
    rec.reset_time();
    Ok(())
}

/// The judged method's cost map in the 3-D view (a box per cell where the cell's context is)
/// and as an image, and the named contexts marked on it.
fn log_costmap(rec: &RecordingStream, a: &Artifacts) -> Result<(), RecordingError> {
    let map = &a.costmap;
    let colors = cell_colors(map, a.judged_method);
    let placement = MapPlacement::new(map, &a.layout);
    let centers: Vec<[f32; 3]> = map
        .cells
        .iter()
        .map(|c| placement.place(c.coords[0], c.coords[1]))
        .collect();
    rec.log_static(
        "costmap/grid",
        &rerun::Boxes3D::from_centers_and_half_sizes(
            centers,
            std::iter::repeat_n(placement.half, map.cells.len()),
        )
        .with_colors(colors.clone()),
    )?;
    let (n1, n2) = (map.first.len(), map.second.len());
    rec.log_static(
        "costmap/image",
        &rerun::Image::from_rgb24(map_image(&colors, n1, n2), [n1 as u32, n2 as u32]),
    )?;
    let named: Vec<&crate::reproduce::Reproduction> = a.judged().map(|r| &r.reproduction).collect();
    let marks: Vec<[f32; 3]> = named
        .iter()
        .map(|r| {
            let [a, b] = r.layout.context_coords();
            placement.place(a, b)
        })
        .collect();
    rec.log_static(
        "costmap/contexts",
        &rerun::Points3D::new(marks)
            .with_radii([0.004f32])
            .with_colors([[255, 0, 0]])
            .with_labels(named.iter().map(|r| r.context.clone())),
    )?;
    Ok(())
}

/// Each cell's colour: `method`'s mean H on the map's log scale, the cells the reachability
/// reference finds out of reach veiled as in fig_costmap.png.
fn cell_colors(map: &crate::reproduce::CostMap, method: crate::reproduce::Method) -> Vec<[u8; 3]> {
    let mean_cost = |c: &crate::reproduce::CostMapCell| c.outcome(method).mean_cost;
    let (lo, hi) = map
        .cells
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
            (a.min(mean_cost(c)), b.max(mean_cost(c)))
        });
    map.cells
        .iter()
        .map(|c| {
            let rgb = cost_color(mean_cost(c), lo, hi);
            if c.reachable {
                rgb
            } else {
                let w = super::OUT_OF_REACH_VEIL;
                rgb.map(|v| ((1.0 - w) * f64::from(v) + w * 255.0).round() as u8)
            }
        })
        .collect()
}

/// The cells' colours as an RGB image: rows are the second coordinate (top = largest), columns
/// the first.
fn map_image(colors: &[[u8; 3]], n1: usize, n2: usize) -> Vec<u8> {
    let mut bytes = vec![0u8; n1 * n2 * 3];
    for i in 0..n1 {
        for j in 0..n2 {
            let c = colors[i * n2 + j];
            let row = n2 - 1 - j;
            bytes[(row * n1 + i) * 3..(row * n1 + i) * 3 + 3].copy_from_slice(&c);
        }
    }
    bytes
}

/// Where the map's cells are drawn in the world: `origin + a * axes[0] + b * axes[1]` for map
/// coordinates (a, b), the task's `[display] map_origin` and `map_axes`, by default at the goal
/// positions 0.5 mm above the goal's support.
struct MapPlacement {
    origin: [f64; 3],
    axes: [[f64; 3]; 2],
    /// A cell's box half sizes.
    half: [f32; 3],
}

impl MapPlacement {
    fn new(map: &crate::reproduce::CostMap, layout: &SceneLayout) -> Self {
        let step = |v: &[f64]| {
            if v.len() > 1 {
                (v[1] - v[0]).abs()
            } else {
                0.01
            }
        };
        let d = &layout.task.def.display;
        let top = layout.task.goal_support.map_or(0.0, |s| layout.top(s));
        let origin = d.map_origin.unwrap_or([0.0, 0.0, top + 0.0005]);
        let axes = d.map_axes.unwrap_or([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let (s1, s2) = (step(&map.first), step(&map.second));
        // Each world axis the map spans gets half a cell; the others a thin slab.
        let half = std::array::from_fn(|k| {
            let h = axes[0][k].abs() * s1 / 2.0 + axes[1][k].abs() * s2 / 2.0;
            if h == 0.0 { 0.0002 } else { f(h) }
        });
        Self { origin, axes, half }
    }

    /// The centre of the cell at map coordinates (`a`, `b`).
    fn place(&self, a: f64, b: f64) -> [f32; 3] {
        std::array::from_fn(|k| f(self.origin[k] + self.axes[0][k] * a + self.axes[1][k] * b))
    }
}
