use crate::robot::{Robot, Shape};
use crate::sim::{ObjectKind, SceneLayout};
use crate::sim::{scene_shapes, to_pose};
use nalgebra::Isometry3;
use parry3d::math::{Pose, Vector};
use parry3d::shape::{Ball, Cuboid, Cylinder, SharedShape};

/// A link's index, name and collision shapes (placed in the link frame).
type LinkShapes = (usize, String, Vec<(Isometry3<f64>, SharedShape)>);

/// A collision found at one reproduction step.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// Step index.
    pub step: usize,
    /// The arm link.
    pub link: String,
    /// What it hits: a robot link or a scene element (`table`, `board`, `knight`, `bishop`).
    pub other: String,
}

/// parry3d collision queries between the right arm and the scene and the robot's own body.
///
/// The manipulated object (queen, sugar) is not an obstacle. The shoulder link, which sits in
/// the torso by construction, is not checked against it.
pub struct CollisionChecker {
    arm: Vec<LinkShapes>,
    body: Vec<LinkShapes>,
    scene: Vec<(String, Pose, SharedShape)>,
}

fn shape(s: &Shape) -> (Isometry3<f64>, SharedShape) {
    match s {
        Shape::Box { half_extents: h } => (
            Isometry3::identity(),
            SharedShape::new(Cuboid::new(Vector::new(h.x as f32, h.y as f32, h.z as f32))),
        ),
        // parry's cylinders are along y; URDF's along z.
        Shape::Cylinder {
            radius,
            half_length,
        } => (
            Isometry3::rotation(nalgebra::Vector3::x() * std::f64::consts::FRAC_PI_2),
            SharedShape::new(Cylinder::new(*half_length as f32, *radius as f32)),
        ),
        Shape::Sphere { radius } => (
            Isometry3::identity(),
            SharedShape::new(Ball::new(*radius as f32)),
        ),
    }
}

const ARM: [&str; 3] = ["rarm_upper_arm", "rarm_forearm", "rarm_hand"];
const BODY: [&str; 11] = [
    "torso",
    "head_link",
    "waist",
    "larm_upper_arm",
    "larm_forearm",
    "larm_hand",
    "larm_link1",
    "rleg_thigh",
    "lleg_thigh",
    "rleg_shank",
    "lleg_shank",
];

impl CollisionChecker {
    /// Collision shapes of the arm, the body and the scene of `layout` (objects at rest).
    pub fn new(robot: &Robot, layout: &SceneLayout) -> Self {
        let links = |names: &[&str]| {
            names
                .iter()
                .filter_map(|n| robot.link_index(n).ok().map(|i| (i, n.to_string())))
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
        let manipulated = match layout.task {
            crate::scenario::Task::Chess => ObjectKind::Queen,
            crate::scenario::Task::Sugar => ObjectKind::Sugar,
        };
        let scene = scene_shapes(layout)
            .into_iter()
            .filter(|(name, _, _)| name != manipulated.name())
            .map(|(name, pose, s)| {
                let (fix, sh) = shape(&s);
                (name, to_pose(&(pose * fix)), sh)
            })
            .collect();
        Self {
            arm: links(&ARM),
            body: links(&BODY),
            scene,
        }
    }

    /// Every arm-link contact at one pose of the robot (`poses`: world pose of every link).
    pub fn check(&self, step: usize, poses: &[Isometry3<f64>]) -> Vec<Collision> {
        let mut out = Vec::new();
        for (i, name, shapes) in &self.arm {
            let placed: Vec<(Pose, &SharedShape)> = shapes
                .iter()
                .map(|(o, s)| (to_pose(&(poses[*i] * o)), s))
                .collect();
            let hits = |p2: &Pose, s2: &SharedShape| {
                placed.iter().any(|(p1, s1)| {
                    parry3d::query::intersection_test(p1, s1.as_ref(), p2, s2.as_ref())
                        .is_ok_and(|r| r.intersecting)
                })
            };
            for (other, p2, s2) in &self.scene {
                if hits(p2, s2) {
                    out.push(Collision {
                        step,
                        link: name.clone(),
                        other: other.clone(),
                    });
                }
            }
            for (j, other, shapes2) in &self.body {
                if shapes2
                    .iter()
                    .any(|(o, s2)| hits(&to_pose(&(poses[*j] * o)), s2))
                {
                    out.push(Collision {
                        step,
                        link: name.clone(),
                        other: other.clone(),
                    });
                }
            }
        }
        out
    }
}
