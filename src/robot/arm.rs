//! The robot as a scenario uses it: a URDF model, the arm's chain from a base link to the hand
//! point, where the robot stands in the world, the posture of every joint the arm does not
//! move, the hand link the gripper is, and which links the collision checks compare.

use super::{Chain, Robot, RobotError};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The `[robot]` table of a scenario: which URDF, which chain of it is the arm, and how the
/// rest of the robot stands (docs/robots.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// The URDF file, relative to the scenario file's folder.
    pub urdf: PathBuf,
    /// Directories holding ROS packages, for `package://` mesh paths (relative to the
    /// scenario's folder; searched before the URDF's own ancestors).
    #[serde(default)]
    pub package_path: Vec<PathBuf>,
    /// The arm chain's base link: the hand path and the chain's kinematics are in its frame.
    pub base_link: String,
    /// The hand point: this link's origin, moved by `tip_offset_m` in its frame.
    pub tip_link: String,
    /// The hand point in `tip_link`'s frame (m), for a URDF without a hand-point link.
    #[serde(default)]
    pub tip_offset_m: [f64; 3],
    /// The link the gripper is: a grasped object is held fixed to it, and its colliders never
    /// touch the object the task takes (the open fingers surround it). `tip_link` or one of its
    /// ancestors through fixed joints.
    pub hand_link: String,
    /// Where the URDF's root link stands in the world (m; the world's z is up).
    #[serde(default)]
    pub base_xyz_m: [f64; 3],
    /// How the root link is turned in the world: roll, pitch, yaw (deg, URDF's convention).
    #[serde(default)]
    pub base_rpy_deg: [f64; 3],
    /// Every joint the arm does not control, at this position (deg; m for a prismatic joint);
    /// a movable joint named nowhere stands at 0. A joint on the chain named here is held
    /// there and not controlled (a wrist the task does not use).
    #[serde(default)]
    pub posture: BTreeMap<String, f64>,
    /// The chain's joints the demonstrator's habitual posture varies between demonstrations
    /// (the arm's redundant ones; `[demonstrations] posture_spread_rad` each). Absent: every
    /// controlled joint; the teacher's IK keeps the hand on its path, so the habit shows only
    /// in the chain's null space.
    #[serde(default)]
    pub habit_joints: Option<Vec<String>>,
    /// Links the arm moves that the kinematic collision checks leave out (a shoulder that
    /// sits inside the torso by construction). Absent: the first link the arm moves, the one
    /// its first controlled joint joins to the body.
    #[serde(default)]
    pub unchecked_links: Option<Vec<String>>,
    /// The robot's other links the arm is checked against, in the order collisions are
    /// reported (default: every link with collision shapes that the arm does not move, in the
    /// URDF's order).
    #[serde(default)]
    pub body_links: Option<Vec<String>>,
    /// The demonstrator's ready posture of the arm's joints (deg, one per controlled joint, in
    /// the chain's order): the start postures spread around it. Absent: found by inverse
    /// kinematics from the task (the hand above where the task's script begins).
    #[serde(default)]
    pub ready_deg: Option<Vec<f64>>,
    /// The posture the teacher's IK null space keeps the arm near (deg; default `ready_deg`).
    #[serde(default)]
    pub rest_deg: Option<Vec<f64>>,
    /// A hand axis the demonstrator keeps pointing one way while moving the arm: the hand
    /// point's frame's `axis` along the world's `towards` (a parallel gripper kept pointing
    /// down: `{ axis = [0, 0, 1], towards = [0, 0, -1] }`), as far as the arm's redundant joints
    /// allow (the hand point comes first). Absent: on an arm of five joints or more, the axis
    /// from `hand_link` to the hand point kept pointing down (the hand comes onto an object from
    /// above); on a shorter arm, which cannot hold it, none: the hand's orientation is left to
    /// the posture the null space pulls towards.
    #[serde(default)]
    pub keep_axis: Option<KeepAxisSpec>,
    /// Where the hand point is, relative to the centre of the object the gripper holds (m,
    /// world axes; default [0, 0, 0]: the object's centre at the hand point, as between a
    /// parallel gripper's fingertips). The same for every task and at every task scale: it is
    /// the hand's.
    #[serde(default)]
    pub grasp_offset_m: [f64; 3],
    /// The arm description file it was read from (empty for a `[robot]` table).
    #[serde(skip)]
    pub source: PathBuf,
}

/// `keep_axis` of an arm description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepAxisSpec {
    /// The axis in the hand point's frame (the chain's tip).
    pub axis: [f64; 3],
    /// The direction in the world it is kept along.
    pub towards: [f64; 3],
}

/// The demonstrator's postures the robot file gives (deg, one per controlled joint).
#[derive(Debug, Clone, PartialEq)]
pub struct TeacherPostures {
    /// The ready posture the start postures spread around.
    pub ready_deg: Vec<f64>,
    /// The posture the null space keeps the arm near.
    pub rest_deg: Vec<f64>,
}

/// An [`ArmSpec`] read into the robot it names.
#[derive(Debug, Clone)]
pub struct Arm {
    /// The URDF model.
    pub robot: Robot,
    /// The arm chain, base link to hand point.
    pub chain: Chain,
    /// The URDF file it was read from.
    pub urdf: PathBuf,
    /// Where its `package://` meshes are looked for first ([`super::MeshPaths`]).
    pub package_path: Vec<PathBuf>,
    /// The URDF's root link in the world.
    pub root_pose: Isometry3<f64>,
    /// The chain's base link in the world (the root's pose where they are one link).
    pub base_pose: Isometry3<f64>,
    /// Every robot joint's position when the arm does not move it (rad or m), by joint index.
    pub posture: Vec<f64>,
    /// The chain's controlled joints as robot joint indices, in the chain's order.
    pub joints: Vec<usize>,
    /// The gripper's link.
    pub hand_link: usize,
    /// The hand point in the hand link's frame.
    pub hand_point: Isometry3<f64>,
    /// The chain's joints (indices into the chain) the demonstrator's habit varies.
    pub habit_joints: Vec<usize>,
    /// The links the arm moves: along the chain from its first controlled joint to the hand,
    /// then every link below the hand that has a shape (fingers).
    pub moved_links: Vec<usize>,
    /// The gripper: the hand link and every link below it that has a shape (fingers).
    pub hand_links: Vec<usize>,
    /// The moved links the kinematic collision checks compare, in that order.
    pub checked_links: Vec<usize>,
    /// The other links they are compared with, in order.
    pub body_links: Vec<usize>,
    /// The demonstrator's postures, when the robot file gives them (else found from the task).
    pub postures: Option<TeacherPostures>,
    /// The hand axis the demonstrator keeps pointing one way (the robot file's, or its default).
    pub keep_axis: Option<KeepAxisSpec>,
    /// The hand point relative to a held object's centre (m, world axes).
    pub grasp_offset_m: Vector3<f64>,
}

/// Why an [`ArmSpec`] does not describe an arm of its robot: the field and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("[robot] {field}: {message}")]
pub struct ArmError {
    /// The field of `[robot]` at fault (`posture.<joint>` for a held joint).
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl ArmError {
    fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Degrees to radians as the code always did (`v * (pi / 180)`).
fn rad(v: f64) -> f64 {
    v * (std::f64::consts::PI / 180.0)
}

impl Arm {
    /// Reads the URDF `spec` names (paths relative to `dir`) and builds the arm.
    pub fn load(spec: &ArmSpec, dir: &Path) -> Result<Self, ArmLoadError> {
        let at = |p: &Path| {
            if p.is_absolute() {
                p.to_path_buf()
            } else {
                dir.join(p)
            }
        };
        let urdf = at(&spec.urdf);
        let package_path: Vec<PathBuf> = spec.package_path.iter().map(|p| at(p)).collect();
        let robot = Robot::from_file_with(&urdf, &package_path)?;
        let mut arm = Self::new(robot, urdf, spec)?;
        arm.package_path = package_path;
        Ok(arm)
    }

    /// The arm `spec` describes on `robot` (read from `urdf`).
    pub fn new(robot: Robot, urdf: PathBuf, spec: &ArmSpec) -> Result<Self, ArmError> {
        let link = |field: &'static str, name: &str| {
            robot
                .link_index(name)
                .map_err(|e| ArmError::new(field, e.to_string()))
        };
        let base = link("base_link", &spec.base_link)?;
        let tip = link("tip_link", &spec.tip_link)?;
        let hand_link = link("hand_link", &spec.hand_link)?;
        // The posture: every named joint at its value, in rad (m for a prismatic joint).
        let mut posture = robot.zero_positions();
        for (name, v) in &spec.posture {
            let j = robot
                .joint_index(name)
                .map_err(|e| ArmError::new("posture", e.to_string()))?;
            if !v.is_finite() {
                return Err(ArmError::new(
                    format!("posture.{name}"),
                    format!("{v}: not a number"),
                ));
            }
            posture[j] = match robot.joints[j].kind {
                super::JointKind::Prismatic { .. } => *v,
                _ => rad(*v),
            };
            if let Some([lo, hi]) = robot.joints[j].limits()
                && !(posture[j] >= lo && posture[j] <= hi)
            {
                let (unit, lo, hi) = match robot.joints[j].kind {
                    super::JointKind::Prismatic { .. } => ("m", lo, hi),
                    _ => ("deg", lo.to_degrees(), hi.to_degrees()),
                };
                return Err(ArmError::new(
                    format!("posture.{name}"),
                    format!(
                        "{v} {unit}, outside its URDF limits [{lo:.4}, {hi:.4}] {unit}; hold it at a position inside them"
                    ),
                ));
            }
        }
        let held = |name: &str| {
            spec.posture
                .contains_key(name)
                .then(|| posture[robot.joint_index(name).expect("a posture joint")])
        };
        let chain = Chain::between(&robot, &spec.base_link, &spec.tip_link, held)
            .map_err(|e| ArmError::new("tip_link", e.to_string()))?;
        let offset = Vector3::from(spec.tip_offset_m);
        if !offset.iter().all(|v| v.is_finite()) {
            return Err(ArmError::new("tip_offset_m", "not a number"));
        }
        let chain = if offset == Vector3::zeros() {
            chain
        } else {
            chain.with_tip_offset(&offset)
        };
        let joints: Vec<usize> = chain
            .names()
            .iter()
            .map(|n| robot.joint_index(n).expect("a chain joint"))
            .collect();
        let hand_point = hand_point(&robot, hand_link, tip, &offset).ok_or_else(|| {
            ArmError::new(
                "hand_link",
                format!(
                    "`{}` is not `{}` or an ancestor of it through fixed joints",
                    spec.hand_link, spec.tip_link
                ),
            )
        })?;
        let all_joints = chain.names().to_vec();
        let habit_joints = spec
            .habit_joints
            .as_ref()
            .unwrap_or(&all_joints)
            .iter()
            .map(|n| {
                chain.names().iter().position(|c| c == n).ok_or_else(|| {
                    ArmError::new(
                        "habit_joints",
                        format!(
                            "`{n}` is not a controlled joint of the arm (its joints: {})",
                            chain.names().join(", ")
                        ),
                    )
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        for v in spec.base_xyz_m.iter().chain(&spec.base_rpy_deg) {
            if !v.is_finite() {
                return Err(ArmError::new("base_xyz_m", "not a number"));
            }
        }
        let [x, y, z] = spec.base_xyz_m;
        let [r, p, w] = spec.base_rpy_deg.map(rad);
        let root_pose = if [r, p, w] == [0.0; 3] {
            Isometry3::translation(x, y, z)
        } else {
            Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_euler_angles(r, p, w),
            )
        };
        // The base link in the world: the root's pose, times the (held) joints between them.
        let base_pose = if base == robot.root {
            root_pose
        } else {
            robot.link_poses(&root_pose, &posture)[base]
        };
        let moved_links = moved_links(&robot, &joints, hand_link);
        let hand_at = moved_links
            .iter()
            .position(|l| *l == hand_link)
            .expect("the hand is a moved link");
        let hand_links = moved_links[hand_at..].to_vec();
        let unchecked = match &spec.unchecked_links {
            Some(names) => names
                .iter()
                .map(|n| link("unchecked_links", n))
                .collect::<Result<Vec<_>, _>>()?,
            None => moved_links.first().copied().into_iter().collect(),
        };
        let checked_links = moved_links
            .iter()
            .copied()
            .filter(|l| !unchecked.contains(l) && !robot.links[*l].collisions.is_empty())
            .collect();
        let body_links = match &spec.body_links {
            Some(names) => names
                .iter()
                .map(|n| link("body_links", n))
                .collect::<Result<Vec<_>, _>>()?,
            None => (0..robot.links.len())
                .filter(|l| !moved_links.contains(l) && !robot.links[*l].collisions.is_empty())
                .collect(),
        };
        if let Some(&l) = body_links.iter().find(|l| moved_links.contains(l)) {
            return Err(ArmError::new(
                "body_links",
                format!("`{}` moves with the arm", robot.links[l].name),
            ));
        }
        let postures = teacher_postures(spec, &chain)?;
        let keep_axis = keep_axis(spec, &hand_point, chain.dofs())?;
        let grasp_offset_m = Vector3::from(spec.grasp_offset_m);
        if !grasp_offset_m
            .iter()
            .all(|v| v.is_finite() && v.abs() <= 1.0)
        {
            return Err(ArmError::new(
                "grasp_offset_m",
                format!(
                    "{}: [x, y, z] within 1 m (m)",
                    crate::report::numbers(&spec.grasp_offset_m)
                ),
            ));
        }
        Ok(Self {
            robot,
            chain,
            urdf,
            package_path: spec.package_path.clone(),
            root_pose,
            base_pose,
            posture,
            joints,
            hand_link,
            hand_point,
            habit_joints,
            moved_links,
            hand_links,
            checked_links,
            body_links,
            postures,
            keep_axis,
            grasp_offset_m,
        })
    }

    /// Number of controlled joints n.
    pub fn dofs(&self) -> usize {
        self.chain.dofs()
    }

    /// A point in the chain's base frame (as the chain gives the hand) in the world frame.
    #[inline]
    pub fn to_world(&self, p_base: &Vector3<f64>) -> Vector3<f64> {
        (self.base_pose * Point3::from(*p_base)).coords
    }

    /// A world-frame point in the chain's base frame.
    #[inline]
    pub fn to_base(&self, p_world: &Vector3<f64>) -> Vector3<f64> {
        (self.base_pose.inverse() * Point3::from(*p_world)).coords
    }

    /// The hand point in the world at arm posture `q`.
    pub fn hand_world(&self, q: &[f64]) -> Vector3<f64> {
        self.to_world(&self.chain.position(q))
    }

    /// Every joint's position: the arm's posture, then `overrides` (joint index, value), then
    /// the arm's joints at `q`.
    pub fn full_posture(&self, overrides: &[(usize, f64)], q: &[f64]) -> Vec<f64> {
        let mut all = self.posture.clone();
        for &(j, v) in overrides {
            all[j] = v;
        }
        for (j, v) in self.joints.iter().zip(q) {
            all[*j] = *v;
        }
        all
    }

    /// The names of the arm's joints, the columns of a joint-angle file.
    pub fn joint_names(&self) -> &[String] {
        self.chain.names()
    }
}

/// The robot file's `ready_deg` and `rest_deg` (rest defaults to ready), each one angle per
/// controlled joint of `chain`, finite and inside the joint's limits.
fn teacher_postures(spec: &ArmSpec, chain: &Chain) -> Result<Option<TeacherPostures>, ArmError> {
    let Some(ready) = &spec.ready_deg else {
        if spec.rest_deg.is_some() {
            return Err(ArmError::new(
                "rest_deg",
                "given without `ready_deg`: give both, or neither (both are then found from the task)",
            ));
        }
        return Ok(None);
    };
    let rest = spec.rest_deg.as_ref().unwrap_or(ready);
    for (field, v) in [("ready_deg", ready), ("rest_deg", rest)] {
        posture_within_limits(field, v, chain)?;
    }
    Ok(Some(TeacherPostures {
        ready_deg: ready.clone(),
        rest_deg: rest.clone(),
    }))
}

/// `v` (deg) has one finite angle per controlled joint of `chain`, each inside its limits.
fn posture_within_limits(field: &'static str, v: &[f64], chain: &Chain) -> Result<(), ArmError> {
    let names = chain.names();
    if v.len() != names.len() {
        return Err(ArmError::new(
            field,
            format!(
                "{}: {} angles where the arm has {} joints ({}), one angle per joint (deg)",
                crate::report::numbers(v),
                v.len(),
                names.len(),
                names.join(", ")
            ),
        ));
    }
    for (k, (&deg, name)) in v.iter().zip(names).enumerate() {
        let [lo, hi] = chain.limits()[k];
        if !(deg.is_finite() && deg.to_radians() >= lo && deg.to_radians() <= hi) {
            return Err(ArmError::new(
                field,
                format!(
                    "`{name}` at {deg} deg: outside its limits [{:.1}, {:.1}] deg; a posture inside the URDF's limits",
                    lo.to_degrees(),
                    hi.to_degrees()
                ),
            ));
        }
    }
    Ok(())
}

/// The robot file's `keep_axis`: two non-zero finite directions.
fn keep_axis(
    spec: &ArmSpec,
    hand_point: &Isometry3<f64>,
    dofs: usize,
) -> Result<Option<KeepAxisSpec>, ArmError> {
    let Some(k) = &spec.keep_axis else {
        return Ok(default_keep_axis(hand_point, dofs));
    };
    let unit = |v: &[f64; 3]| {
        v.iter().all(|c| c.is_finite()) && v.iter().map(|c| c * c).sum::<f64>() > 1e-12
    };
    if !unit(&k.axis) || !unit(&k.towards) {
        return Err(ArmError::new(
            "keep_axis",
            format!(
                "{{ axis = {}, towards = {} }}: two non-zero directions",
                crate::report::numbers(&k.axis),
                crate::report::numbers(&k.towards)
            ),
        ));
    }
    Ok(Some(k.clone()))
}

/// The approach a robot file leaves unsaid: on an arm of at least [`KEEP_AXIS_MIN_DOFS`]
/// joints (three for the hand's position, two for an axis), the hand's own axis, from
/// `hand_link` to the hand point (in the hand point's frame), kept pointing down, so that the
/// hand comes onto an object from above as a gripper does; none on a shorter arm, which
/// cannot hold it, or when the hand point is the hand link's origin.
fn default_keep_axis(hand_point: &Isometry3<f64>, dofs: usize) -> Option<KeepAxisSpec> {
    let along = hand_point.translation.vector;
    if dofs < KEEP_AXIS_MIN_DOFS || along.norm() < 1e-6 {
        return None;
    }
    let axis = (hand_point.rotation.inverse() * along).normalize();
    Some(KeepAxisSpec {
        axis: [axis.x, axis.y, axis.z],
        towards: [0.0, 0.0, -1.0],
    })
}

/// The fewest arm joints that hold the hand's position and one axis of it.
pub const KEEP_AXIS_MIN_DOFS: usize = 5;

/// The hand point in `hand`'s frame: `tip`'s origin (moved by `offset`) through the fixed
/// joints from `hand` down to it; `None` when `hand` is not `tip` or such an ancestor of it.
fn hand_point(
    robot: &Robot,
    hand: usize,
    tip: usize,
    offset: &Vector3<f64>,
) -> Option<Isometry3<f64>> {
    let mut origins = Vec::new();
    let mut l = tip;
    while l != hand {
        let j = robot.parent_joint(l)?;
        let joint = &robot.joints[j];
        if joint.kind.is_movable() {
            return None;
        }
        origins.push(joint.origin);
        l = joint.parent;
    }
    // Composed from the hand down, without an identity factor where there is one joint.
    let mut t: Option<Isometry3<f64>> = None;
    for o in origins.into_iter().rev() {
        t = Some(t.map_or(o, |t| t * o));
    }
    let t = t.unwrap_or_else(Isometry3::identity);
    Some(if *offset == Vector3::zeros() {
        t
    } else {
        t * Translation3::from(*offset)
    })
}

/// The links the arm's joints move: along the chain from the first controlled joint's child to
/// the hand, then every link below the hand that has a shape, parents first.
fn moved_links(robot: &Robot, joints: &[usize], hand: usize) -> Vec<usize> {
    let first = robot.joints[joints[0]].child;
    let mut path = Vec::new();
    let mut l = hand;
    loop {
        path.push(l);
        if l == first {
            break;
        }
        match robot.parent_joint(l) {
            Some(j) => l = robot.joints[j].parent,
            // The hand is not below the first joint (checked: it is on the chain's tip side).
            None => break,
        }
    }
    path.reverse();
    let mut below = vec![false; robot.links.len()];
    below[hand] = true;
    for j in &robot.joints {
        if below[j.parent] {
            below[j.child] = true;
            let link = &robot.links[j.child];
            if !link.collisions.is_empty() || !link.visuals.is_empty() {
                path.push(j.child);
            }
        }
    }
    path
}

/// Why an arm could not be loaded: its URDF, or its `[robot]` table.
#[derive(Debug, thiserror::Error)]
pub enum ArmLoadError {
    /// The URDF.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The table.
    #[error(transparent)]
    Spec(#[from] ArmError),
}
