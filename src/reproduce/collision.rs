use crate::robot::{Arm, Robot, Shape};
use crate::scene::SceneLayout;
use crate::scene::scene_shapes;
use nalgebra::{DVector, Isometry3, Unit, Vector3};
use std::sync::Arc;
// The f64 build of parry: the f32 one's GJK puts a 22 mm box and a 16 mm cylinder in contact
// when they are 3.7 mm apart (and reports 7.5 mm for the same pair), enough to turn a clear
// posture into a collision and to mislead the clearance constraints.
use parry3d::math::{Pose, Rotation, Vector};
use parry3d::shape::{Ball, Cuboid, Cylinder, SharedShape};
use parry3d_f64 as parry3d;

/// A nalgebra isometry as a parry pose (f64 throughout).
fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// A link's index, name and collision shapes (placed in the link frame).
type LinkShapes = (usize, Arc<str>, Vec<(Isometry3<f64>, SharedShape)>);

/// A collision found at one reproduction step.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// Step index.
    pub step: usize,
    /// The arm link.
    pub link: String,
    /// What it hits: a robot link or a scene object (a fixture, an obstacle) by name.
    pub other: String,
    /// How deep the two overlap (m): the penetration depth of their deepest pair of shapes.
    pub depth_m: f64,
}

/// How near one arm link comes to one obstacle, and how each arm joint changes that: the
/// linearisation the collision-aware reproduction constrains its step with.
#[derive(Debug, Clone, PartialEq)]
pub struct Clearance {
    /// The arm link.
    pub link: Arc<str>,
    /// The obstacle: a robot link or a scene element.
    pub other: Arc<str>,
    /// Signed distance between them (m), negative when they overlap.
    pub distance: f64,
    /// The distance's gradient over the chain's joints (m/rad, or m/m for a prismatic joint):
    /// `-n^T J_p`, with p the link's closest point, J_p its position Jacobian and n the unit
    /// normal from the link towards the obstacle (moving p against n opens the gap).
    pub gradient: DVector<f64>,
}

/// An arm joint that moves an arm link: its index among the chain's joints, the link it
/// moves (the joint's child), its axis in that link's frame, and whether it slides (prismatic)
/// rather than turns.
type Mover = (usize, usize, Unit<Vector3<f64>>, bool);

/// parry3d collision queries between the arm and the scene and the robot's own body.
///
/// The manipulated object is not an obstacle. The arm's unchecked links (`[robot]
/// unchecked_links`: a link inside its parent's shapes by construction) are not checked.
pub struct CollisionChecker {
    arm: Vec<LinkShapes>,
    /// For each arm link (as `arm`), the arm joints that move it, the deepest first.
    movers: Vec<Vec<Mover>>,
    /// For each arm link (as `arm`) and arm joint, a bound on how far any of the link's points
    /// lies from the joint's axis in any posture (m; 1 for a prismatic joint): a step of `dq`
    /// moves no point of the link by more than `levers . |dq|`.
    levers: Vec<DVector<f64>>,
    /// The chain's number of joints.
    dofs: usize,
    body: Vec<LinkShapes>,
    scene: Vec<(Arc<str>, Pose, SharedShape)>,
}

fn shape(s: &Shape) -> (Isometry3<f64>, SharedShape) {
    match s {
        Shape::Box { half_extents: h } => (
            Isometry3::identity(),
            SharedShape::new(Cuboid::new(Vector::new(h.x, h.y, h.z))),
        ),
        // parry's cylinders are along y; URDF's along z.
        Shape::Cylinder {
            radius,
            half_length,
        } => (
            Isometry3::rotation(nalgebra::Vector3::x() * std::f64::consts::FRAC_PI_2),
            SharedShape::new(Cylinder::new(*half_length, *radius)),
        ),
        Shape::Sphere { radius } => (Isometry3::identity(), SharedShape::new(Ball::new(*radius))),
        Shape::ConvexMesh(hull) => {
            let points: Vec<Vector> = hull
                .vertices
                .iter()
                .map(|p| Vector::new(p.x, p.y, p.z))
                .collect();
            (
                Isometry3::identity(),
                SharedShape::convex_hull(&points).expect("a hull with volume, checked on loading"),
            )
        }
    }
}

impl CollisionChecker {
    /// Collision shapes of the arm (its checked links), the body (its body links) and the
    /// scene of `layout` (objects at rest).
    pub fn new(arm: &Arm, layout: &SceneLayout) -> Self {
        let (robot, chain) = (&arm.robot, &arm.chain);
        let links = |indices: &[usize]| {
            indices
                .iter()
                .map(|&i| (i, Arc::from(robot.links[i].name.as_str())))
                .map(|(i, n)| {
                    let shapes = robot.links[i]
                        .collisions
                        .iter()
                        .map(|g| {
                            let (fix, s) = shape(&g.shape);
                            (g.origin * fix, s)
                        })
                        .collect();
                    (i, n, shapes)
                })
                .collect::<Vec<_>>()
        };
        let manipulated = layout.task.moved_name().to_string();
        let scene = scene_shapes(layout)
            .into_iter()
            .filter(|(name, _, _)| *name != manipulated)
            .map(|(name, pose, s)| {
                let (fix, sh) = shape(&s);
                (Arc::from(name), to_pose(&(pose * fix)), sh)
            })
            .collect();
        let checked = links(&arm.checked_links);
        let movers: Vec<Vec<Mover>> = checked
            .iter()
            .map(|(link, _, _)| {
                let mut out = Vec::new();
                let mut l = *link;
                while let Some(j) = robot.parent_joint(l) {
                    let joint = &robot.joints[j];
                    let c = chain.names().iter().position(|n| *n == joint.name);
                    match (c, &joint.kind) {
                        (Some(c), crate::robot::JointKind::Revolute { axis, .. }) => {
                            out.push((c, joint.child, *axis, false));
                        }
                        (Some(c), crate::robot::JointKind::Prismatic { axis, .. }) => {
                            out.push((c, joint.child, *axis, true));
                        }
                        _ => {}
                    }
                    l = joint.parent;
                }
                out
            })
            .collect();
        let levers = arm_levers(robot, &checked, &movers, chain.dofs());
        Self {
            arm: checked,
            movers,
            levers,
            dofs: chain.dofs(),
            body: links(&arm.body_links),
            scene,
        }
    }

    /// Every arm-link / obstacle pair that a step of at most `max_step` (rad, per arm joint)
    /// from one pose of the robot (`poses`: world pose of every link) could bring closer than
    /// `margin` (m), to first order: distance `d` and gradient `g` with
    /// `d - |g| . max_step < margin`. One per pair, at the pair's closest shapes (parry3d's
    /// `contact`, its prediction distance the margin plus the farthest any arm point can move).
    pub fn clearances(
        &self,
        poses: &[Isometry3<f64>],
        margin: f64,
        max_step: &[f64],
    ) -> Vec<Clearance> {
        // On the stack: the query runs at every step of every reproduction.
        let dofs = self.dofs;
        let mut step = [0.0; crate::robot::MAX_DOFS];
        for (s, m) in step.iter_mut().zip(max_step) {
            *s = m.min(std::f64::consts::PI);
        }
        let mut out = Vec::new();
        for (((i, name, shapes), movers), levers) in
            self.arm.iter().zip(&self.movers).zip(&self.levers)
        {
            let placed = place(&poses[*i], shapes);
            // The farthest this link can come in one step, plus the margin: joint k moves a
            // point by at most its distance from k's axis per radian, which is at most the
            // posture-free lever, and in this posture at most the distance of the point's
            // shape centre from the axis plus the shape's radius (the gradient's k-th entry
            // is bounded by the same, so a pair beyond this is never kept below).
            let mut posture_levers = [0.0; crate::robot::MAX_DOFS];
            for (k, child, axis, slides) in movers {
                if *slides {
                    // A slide moves every point of the link by its own travel.
                    posture_levers[*k] = 1.0;
                    continue;
                }
                let frame = &poses[*child];
                let a = frame.rotation * axis.into_inner();
                for (p1, _, r1) in &placed {
                    let c = Vector3::new(p1.translation.x, p1.translation.y, p1.translation.z);
                    let lever = a.cross(&(c - frame.translation.vector)).norm() + r1;
                    posture_levers[*k] = f64::max(posture_levers[*k], lever);
                }
            }
            let prediction = margin
                + (0..dofs)
                    .map(|k| levers[k].min(posture_levers[k]) * step[k])
                    .sum::<f64>();
            let nearest = |p2: &Pose, s2: &SharedShape| {
                let r2 = s2.compute_local_bounding_sphere().radius;
                placed
                    .iter()
                    // Cheap bounds first: a pair farther apart than the prediction cannot
                    // be near.
                    .filter(|(p1, s1, r1)| may_be_within((p1, s1, *r1), (p2, s2, r2), prediction))
                    .filter_map(|(p1, s1, _)| {
                        parry3d::query::contact(p1, s1.as_ref(), p2, s2.as_ref(), prediction)
                            .ok()
                            .flatten()
                    })
                    .min_by(|a, b| a.dist.total_cmp(&b.dist))
            };
            let obstacles = self
                .scene
                .iter()
                .map(|(other, p2, s2)| (other, nearest(p2, s2)))
                .chain(self.body.iter().map(|(j, other, shapes2)| {
                    let c = shapes2
                        .iter()
                        .filter_map(|(o, s2)| nearest(&to_pose(&(poses[*j] * o)), s2))
                        .min_by(|a, b| a.dist.total_cmp(&b.dist));
                    (other, c)
                }));
            for (other, contact) in obstacles {
                let Some(c) = contact else { continue };
                let v = |v: Vector| Vector3::new(v.x, v.y, v.z);
                let (p, n) = (v(c.point1), v(c.normal1));
                let mut gradient = [0.0; crate::robot::MAX_DOFS];
                for (k, child, axis, slides) in movers {
                    let frame = &poses[*child];
                    let a = frame.rotation * axis.into_inner();
                    gradient[*k] = if *slides {
                        -n.dot(&a)
                    } else {
                        -n.dot(&a.cross(&(p - frame.translation.vector)))
                    };
                }
                let distance = c.dist;
                let reach: f64 = gradient[..dofs]
                    .iter()
                    .zip(max_step)
                    .map(|(g, s)| g.abs() * s)
                    .sum();
                if distance - reach >= margin {
                    continue;
                }
                out.push(Clearance {
                    link: name.clone(),
                    other: other.clone(),
                    distance,
                    gradient: DVector::from_column_slice(&gradient[..dofs]),
                });
            }
        }
        out
    }

    /// Every arm-link contact at one pose of the robot (`poses`: world pose of every link).
    pub fn check(&self, step: usize, poses: &[Isometry3<f64>]) -> Vec<Collision> {
        let mut out = Vec::new();
        for (i, name, shapes) in &self.arm {
            let placed = place(&poses[*i], shapes);
            // The deepest overlap of the link's shapes with `s2` at `p2`, if they touch.
            let depth = |p2: &Pose, s2: &SharedShape| -> Option<f64> {
                let r2 = s2.compute_local_bounding_sphere().radius;
                placed
                    .iter()
                    .filter(|(p1, s1, r1)| {
                        // Shapes a micrometre or more apart by the cheap bounds cannot touch:
                        // GJK only for the pairs that may.
                        may_be_within((p1, s1, *r1), (p2, s2, r2), 1e-6)
                            && parry3d::query::intersection_test(p1, s1.as_ref(), p2, s2.as_ref())
                                .is_ok_and(|r| r.intersecting)
                    })
                    .map(|(p1, s1, _)| {
                        parry3d::query::contact(p1, s1.as_ref(), p2, s2.as_ref(), 0.0)
                            .ok()
                            .flatten()
                            .map_or(0.0, |c| (-c.dist).max(0.0))
                    })
                    .reduce(f64::max)
            };
            for (other, p2, s2) in &self.scene {
                if let Some(depth_m) = depth(p2, s2) {
                    out.push(Collision {
                        step,
                        link: name.to_string(),
                        other: other.to_string(),
                        depth_m,
                    });
                }
            }
            for (j, other, shapes2) in &self.body {
                let deepest = shapes2
                    .iter()
                    .filter_map(|(o, s2)| depth(&to_pose(&(poses[*j] * o)), s2))
                    .reduce(f64::max);
                if let Some(depth_m) = deepest {
                    out.push(Collision {
                        step,
                        link: name.to_string(),
                        other: other.to_string(),
                        depth_m,
                    });
                }
            }
        }
        out
    }
}

/// A link's shapes placed at its world pose `link`, each with its bounding radius.
fn place<'a>(
    link: &Isometry3<f64>,
    shapes: &'a [(Isometry3<f64>, SharedShape)],
) -> Vec<(Pose, &'a SharedShape, f64)> {
    shapes
        .iter()
        .map(|(o, s)| {
            let r = s.compute_local_bounding_sphere().radius;
            (to_pose(&(link * o)), s, r)
        })
        .collect()
}

/// The gap between the bounding spheres (radii `r1`, `r2`) of two shapes posed at `p1` and
/// `p2` (every shape is centred on its frame): no point of the shapes is nearer than this.
fn sphere_gap(p1: &Pose, r1: f64, p2: &Pose, r2: f64) -> f64 {
    (p1.translation - p2.translation).length() - r1 - r2
}

/// Whether two placed shapes (each with its bounding radius, centred on its frame) may be
/// within `within` (m) of each other: false only when a cheap lower bound on their distance
/// exceeds it. The bounding spheres' gap first; then the distance from one shape's centre to
/// the other shape, less the first's radius, both ways (a point query, closed form for boxes,
/// cylinders and balls), which is far tighter where one shape is large and flat (the table, the
/// board) or long (the forearm).
fn may_be_within(
    (p1, s1, r1): (&Pose, &SharedShape, f64),
    (p2, s2, r2): (&Pose, &SharedShape, f64),
    within: f64,
) -> bool {
    sphere_gap(p1, r1, p2, r2) <= within
        && s2.distance_to_point(p2, p1.translation, true) - r1 <= within
        && s1.distance_to_point(p1, p2.translation, true) - r2 <= within
}

/// For each arm joint, a bound on the distance from its axis to any point of the arm shapes it
/// moves, in any posture: along the chain from the joint to the shape, the sum of the rigid
/// segments between consecutive moving joints, plus the shape's centre from the deepest one
/// and its bounding radius (the triangle inequality).
fn arm_levers(
    robot: &Robot,
    arm: &[LinkShapes],
    movers: &[Vec<Mover>],
    dofs: usize,
) -> Vec<DVector<f64>> {
    let poses = robot.link_poses(&Isometry3::identity(), &robot.zero_positions());
    let origin = |child: usize| poses[child].translation.vector;
    let mut all = Vec::with_capacity(arm.len());
    for ((link, _, shapes), movers) in arm.iter().zip(movers) {
        let mut levers = DVector::zeros(dofs);
        for (o, s) in shapes {
            let centre = (poses[*link] * o).translation.vector;
            let radius = s.compute_local_bounding_sphere().radius;
            let Some(&(_, deepest, _, _)) = movers.first() else {
                continue;
            };
            let (mut reach, mut prev) = ((centre - origin(deepest)).norm() + radius, deepest);
            for &(k, child, _, slides) in movers {
                reach += (origin(prev) - origin(child)).norm();
                prev = child;
                if slides {
                    // A slide moves a point by its own travel, whatever the lever; the
                    // joints above it see the point up to its longest travel farther out.
                    levers[k] = 1.0;
                    let travel = robot
                        .parent_joint(child)
                        .and_then(|j| robot.joints[j].limits())
                        .map_or(0.0, |[lo, hi]| lo.abs().max(hi.abs()));
                    reach += travel;
                } else {
                    levers[k] = f64::max(levers[k], reach);
                }
            }
        }
        all.push(levers);
    }
    all
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::chess_scene as setup;
    #[allow(unused_imports)]
    use nalgebra::{DMatrix, DVector, Matrix3x4, Matrix4, Vector4};

    #[test]
    fn the_poser_gives_the_layout_s_link_poses_exactly() {
        let (arm, mut layout) = setup();
        layout.joints = [0.3, -0.1];
        let poser = layout.poser(&arm);
        let hand = arm.robot.link_index("rarm_hand").unwrap();
        let mut hands = Vec::new();
        for q in [[0.9, -0.3, -0.2, -1.0], [0.0; 4], [1.5, 0.2, 0.7, -0.3]] {
            let poses = poser.link_poses(&q);
            assert_eq!(poses, layout.link_poses(&arm, &q));
            hands.push(poses[hand].translation.vector);
        }
        assert!((hands[0] - hands[1]).norm() > 0.01 && (hands[1] - hands[2]).norm() > 0.01);
    }

    /// The distance of one pair at posture q (m), from a query wide enough to find it.
    fn distance(
        arm: &Arm,
        layout: &SceneLayout,
        checker: &CollisionChecker,
        q: &Vector4<f64>,
        pair: (&str, &str),
    ) -> Option<Clearance> {
        let poses = layout.link_poses(arm, q.as_slice());
        checker
            .clearances(&poses, 0.2, &[0.0; 4])
            .into_iter()
            .find(|c| &*c.link == pair.0 && &*c.other == pair.1)
    }

    #[test]
    fn the_clearance_gradient_is_the_distance_derivative() {
        // Central differences of parry3d's distance between the hand and the board, and the
        // forearm and the table, against the analytic n^T J_p, at a posture above the board.
        let (arm, layout) = setup();
        let chain = &arm.chain;
        let checker = CollisionChecker::new(&arm, &layout);
        let q = Vector4::new(0.9, -0.3, -0.2, -1.0);
        let hand = arm.to_world(&chain.position(q.as_slice())).z;
        let board = layout.task.def.object_index("board").unwrap();
        assert!(hand > layout.top(board), "the posture is above the board");
        for pair in [("rarm_hand", "board"), ("rarm_forearm", "table")] {
            let c = distance(&arm, &layout, &checker, &q, pair).expect("pair within 0.2 m");
            assert!(c.distance > 0.0, "{pair:?} separated");
            let h = 1e-3;
            for i in 0..4 {
                let mut e = Vector4::zeros();
                e[i] = h;
                let up = distance(&arm, &layout, &checker, &(q + e), pair).unwrap();
                let down = distance(&arm, &layout, &checker, &(q - e), pair).unwrap();
                let fd = (up.distance - down.distance) / (2.0 * h);
                assert!(
                    (fd - c.gradient[i]).abs() <= 0.02 * c.gradient.amax() + 1e-3,
                    "{pair:?} joint {i}: finite difference {fd}, gradient {}",
                    c.gradient[i]
                );
            }
        }
    }

    #[test]
    fn pairs_are_reported_when_a_step_could_bring_them_within_the_margin() {
        let (arm, layout) = setup();
        let checker = CollisionChecker::new(&arm, &layout);
        let q = Vector4::new(0.9, -0.3, -0.2, -1.0);
        let poses = layout.link_poses(&arm, q.as_slice());
        let all = checker.clearances(&poses, 0.2, &[0.0; 4]);
        let board = all
            .iter()
            .find(|c| &*c.link == "rarm_hand" && &*c.other == "board")
            .unwrap();
        // A margin below the distance: not reported at rest, reported once a step may close it.
        let margin = board.distance * 0.5;
        let at_rest = checker.clearances(&poses, margin, &[0.0; 4]);
        assert!(
            !at_rest
                .iter()
                .any(|c| &*c.link == "rarm_hand" && &*c.other == "board")
        );
        let step = [board.distance / board.gradient.abs().sum(); 4];
        let moving = checker.clearances(&poses, margin, &step);
        assert!(
            moving
                .iter()
                .any(|c| &*c.link == "rarm_hand" && &*c.other == "board")
        );
        // The lever bound holds: no point of a link moves faster than its levers . |dq| per
        // radian; the hand, last in the chain, is moved by all four joints.
        let hand = &checker.levers[2];
        assert!(hand.iter().all(|l| *l > 0.02 && *l < 0.5), "{hand}");
        for c in &all {
            let k = checker
                .arm
                .iter()
                .position(|(_, n, _)| *n == c.link)
                .unwrap();
            let bound = checker.levers[k].sum() + 1e-9;
            assert!(
                c.gradient.abs().sum() <= bound,
                "{}: {}",
                c.link,
                c.gradient
            );
        }
    }

    #[test]
    fn a_box_near_a_cylinder_is_measured_to_a_hundredth_of_a_millimetre() {
        // The hand's box beside a chess piece's cylinder, as a cost-map cell of chess seed 20
        // put them. Their distance, 3.704 mm, comes from sampling the box on a 81^3 grid with
        // the cylinder's exact point distance (numpy, independent of parry). parry3d's f32 GJK
        // called this pair intersecting (and its `contact` 7.5 mm apart).
        let hand = Pose::from_parts(
            Vector::new(0.1479055, -0.14205527, 0.32246405),
            Rotation::from_xyzw(-0.27595603, -0.010483288, -0.012886971, 0.96102667),
        );
        let piece = to_pose(
            &(Isometry3::translation(0.171, -0.125, 0.301)
                * shape(&Shape::Cylinder {
                    radius: 0.008,
                    half_length: 0.016,
                })
                .0),
        );
        let (_, cylinder) = shape(&Shape::Cylinder {
            radius: 0.008,
            half_length: 0.016,
        });
        let (_, cuboid) = shape(&Shape::Box {
            half_extents: Vector3::new(0.015, 0.01, 0.011),
        });
        let c = parry3d::query::contact(&hand, cuboid.as_ref(), &piece, cylinder.as_ref(), 0.02)
            .unwrap()
            .unwrap();
        assert!((c.dist - 0.003704).abs() < 1e-5, "{}", c.dist);
        let hit =
            parry3d::query::intersection_test(&hand, cuboid.as_ref(), &piece, cylinder.as_ref());
        assert!(!hit.unwrap().intersecting);
    }
}
