//! The scene of a task ([`crate::task`]) in each context: where its objects are, the robot's
//! posture there, and the solid shapes the physics world and the collision checker are both
//! built from. Pure geometry: no physics engine here (that is [`crate::sim`]).

use crate::robot::Arm;
use crate::task::{PlaceFrame, ShapeKind, Task, Vary};
use nalgebra::{Isometry3, Vector3};
use std::sync::Arc;

/// Where everything is, in the world frame (x forward, y left, z up, m), for one context of a
/// task ([`Task`]): each object's [x, y] (heights come from the supports they stand on), the
/// goal frame's [x, y], and the joints a context turns.
///
/// A context that moves the goal moves the objects that follow it (the pieces around the
/// goal square), as a translation on their support, since the hand path is encoded relative
/// to the goal; a demonstration's placement moves everything placed relative to the goal (the
/// board set down anew).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneLayout {
    /// The task.
    pub task: Arc<Task>,
    /// Each object's centre [x, y], in the task's order (a marker's: unused).
    pub xy: Vec<[f64; 2]>,
    /// The goal frame's [x, y] (a goal on a support; else unused).
    pub goal_xy: [f64; 2],
    /// The values of the joints a context turns (`vary = "joints"`; else unused).
    pub joints: [f64; 2],
}

impl SceneLayout {
    /// The layout of the demonstrations, as the task describes it.
    pub fn demonstrated(task: Arc<Task>) -> Self {
        let goal = task.def.goal.at.unwrap_or([0.0, 0.0]);
        let xy = task
            .def
            .objects
            .iter()
            .map(|o| match o.relative_to {
                PlaceFrame::World => o.at,
                PlaceFrame::Goal => [goal[0] + o.at[0], goal[1] + o.at[1]],
            })
            .collect();
        let joints = task.def.context.at.unwrap_or([0.0, 0.0]);
        Self {
            task,
            xy,
            goal_xy: goal,
            joints,
        }
    }

    /// The same layout with the goal at `goal` and the objects that follow it moved along.
    pub fn with_goal(&self, goal: [f64; 2]) -> Self {
        self.goal_moved(goal, |o| o.follows_goal())
    }

    /// The same layout with the goal at `goal` and everything placed relative to it moved
    /// along (the board set down anew for a demonstration).
    pub fn with_goal_set_anew(&self, goal: [f64; 2]) -> Self {
        self.goal_moved(goal, |o| o.relative_to == PlaceFrame::Goal)
    }

    fn goal_moved(&self, goal: [f64; 2], moves: impl Fn(&crate::task::ObjectDef) -> bool) -> Self {
        let d = [goal[0] - self.goal_xy[0], goal[1] - self.goal_xy[1]];
        let xy = self
            .xy
            .iter()
            .zip(&self.task.def.objects)
            .map(|(p, o)| {
                if moves(o) {
                    [p[0] + d[0], p[1] + d[1]]
                } else {
                    *p
                }
            })
            .collect();
        Self {
            xy,
            goal_xy: goal,
            ..self.clone()
        }
    }

    /// What a context of this task varies, the cost map's coordinates of this layout: the
    /// goal's [x, y] or the joints' values.
    pub fn context_coords(&self) -> [f64; 2] {
        match self.task.def.context.vary {
            Vary::Goal => self.goal_xy,
            Vary::Joints => self.joints,
        }
    }

    /// The same layout with what a context varies at `coords` ([`Self::context_coords`]).
    pub fn with_context_coords(&self, coords: [f64; 2]) -> Self {
        match self.task.def.context.vary {
            Vary::Goal => self.with_goal(coords),
            Vary::Joints => self.with_joints(coords),
        }
    }

    /// The same layout with the context's joints at `joints`.
    pub fn with_joints(&self, joints: [f64; 2]) -> Self {
        Self {
            joints,
            ..self.clone()
        }
    }

    /// Height of object `i`'s top when at rest (m).
    pub fn top(&self, i: usize) -> f64 {
        self.task.top_z[i]
    }

    /// Centre of object `i` at rest in this layout.
    pub fn object_center(&self, i: usize) -> Vector3<f64> {
        Vector3::new(self.xy[i][0], self.xy[i][1], self.task.center_z[i])
    }

    /// The object the task moves (its index in the task's objects).
    pub fn task_object(&self) -> usize {
        self.task.moved
    }
}

impl SceneLayout {
    /// The goal frame's origin in the world, the point the vision system measures the hand
    /// from: on a support, the goal's [x, y] at the height the moved object's centre rests at
    /// there; a marker, its link's origin at this layout's posture.
    pub fn goal_marker(&self, arm: &Arm) -> Vector3<f64> {
        let t = &self.task;
        match (t.goal_support, t.goal_marker) {
            (Some(s), _) => Vector3::new(
                self.goal_xy[0],
                self.goal_xy[1],
                self.top(s) + t.def.objects[t.moved].height_m() / 2.0,
            ),
            (None, Some(m)) => {
                // The arm does not move a marker off the arm: the standing posture's will do.
                let poses = self.link_poses(arm, &[]);
                let link = t.def.objects[m].link.as_deref().unwrap_or_default();
                arm.robot
                    .link_index(link)
                    .map_or_else(|_| Vector3::zeros(), |i| poses[i].translation.vector)
            }
            (None, None) => Vector3::zeros(),
        }
    }

    /// The world pose of every robot link, standing in this layout with the arm at `q`.
    #[inline]
    pub fn link_poses(&self, arm: &Arm, q: &[f64]) -> Vec<Isometry3<f64>> {
        arm.robot.link_poses(&arm.root_pose, &self.posture(arm, q))
    }

    /// [`Self::link_poses`] for many arm postures in this layout: the arm's posture with the
    /// context's joints turned, and where the arm's joints sit in it, found once.
    pub fn poser<'a>(&self, arm: &'a Arm) -> Poser<'a> {
        let robot = &arm.robot;
        let posture = self.posture(arm, &[]);
        // The joints the arm's angles move: the arm's own and every joint below them (joints
        // are stored parent-before-child).
        let mut moved = vec![false; robot.links.len()];
        let mut below_arm = Vec::new();
        for (i, j) in robot.joints.iter().enumerate() {
            if arm.joints.contains(&i) || moved[j.parent] {
                moved[j.child] = true;
                below_arm.push(i);
            }
        }
        Poser {
            arm,
            standing: robot.link_poses(&arm.root_pose, &posture),
            posture,
            below_arm,
        }
    }

    /// The context's joints and their values in this layout (none unless the task's context
    /// turns joints).
    pub fn context_joints(&self) -> Vec<(&str, f64)> {
        let c = &self.task.def.context;
        match c.vary {
            Vary::Goal => Vec::new(),
            Vary::Joints => c
                .joints
                .iter()
                .map(String::as_str)
                .zip(self.joints)
                .collect(),
        }
    }

    /// Every joint at the arm's posture, the context's joints at this layout's values and the
    /// arm at `q` (the full joint vector for [`crate::robot::Robot::link_poses`]).
    pub fn posture(&self, arm: &Arm, q: &[f64]) -> Vec<f64> {
        let turned: Vec<(usize, f64)> = self
            .context_joints()
            .into_iter()
            .filter_map(|(name, v)| arm.robot.joint_index(name).ok().map(|j| (j, v)))
            .collect();
        arm.full_posture(&turned, q)
    }
}

/// The world pose of every robot link in one layout, for any arm posture
/// ([`SceneLayout::poser`]): the collision queries' hot path, which would otherwise rebuild the
/// posture by joint names at every step.
pub struct Poser<'a> {
    arm: &'a Arm,
    /// The layout's posture (the arm's joints at 0).
    posture: Vec<f64>,
    /// Every link's world pose at `posture`.
    standing: Vec<Isometry3<f64>>,
    /// The joints whose child link the arm's angles move, parent before child.
    below_arm: Vec<usize>,
}

impl Poser<'_> {
    /// Every link's world pose with the arm at `q` (as [`SceneLayout::link_poses`], the same
    /// numbers): the links the arm does not move are the standing ones, the others are
    /// composed down from them as [`crate::robot::Robot::link_poses`] does.
    pub fn link_poses(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        let mut all = self.posture.clone();
        for (j, v) in self.arm.joints.iter().zip(q) {
            all[*j] = *v;
        }
        let mut poses = self.standing.clone();
        for &i in &self.below_arm {
            let j = &self.arm.robot.joints[i];
            poses[j.child] = poses[j.parent] * j.transform(all[i]);
        }
        poses
    }
}

/// The scene's solid shapes at rest: name, world pose, shape (cylinders along their local z),
/// in the task's order, markers left out. The one description both the physics world and the
/// collision checker are built from.
pub fn scene_shapes(layout: &SceneLayout) -> Vec<(String, Isometry3<f64>, crate::robot::Shape)> {
    use crate::robot::Shape;
    let objects = &layout.task.def.objects;
    let mut out = Vec::with_capacity(objects.len());
    for (i, o) in objects.iter().enumerate() {
        let shape = match o.shape {
            None => continue,
            Some(ShapeKind::Box) => {
                let s = o.size.expect("a checked box has a size");
                Shape::Box {
                    half_extents: Vector3::new(s[0] / 2.0, s[1] / 2.0, s[2] / 2.0),
                }
            }
            Some(ShapeKind::Cylinder) => Shape::Cylinder {
                radius: o.radius.expect("a checked cylinder has a radius"),
                half_length: o.height.expect("a checked cylinder has a height") / 2.0,
            },
            Some(ShapeKind::Sphere) => Shape::Sphere {
                radius: o.radius.expect("a checked sphere has a radius"),
            },
        };
        let c = layout.object_center(i);
        out.push((o.name.clone(), Isometry3::translation(c.x, c.y, c.z), shape));
    }
    out
}

/// Something wrong with where a layout puts its objects, found before anything runs.
#[derive(Debug, Clone, PartialEq)]
pub enum LayoutFault {
    /// Two solids occupy the same space.
    Overlap {
        /// The first object's index in the task.
        a: usize,
        /// The second's.
        b: usize,
        /// How far they overlap in the horizontal plane (m), the lesser of their overlaps
        /// along the two axes (boxes) or of their radii's sum beyond their distance.
        depth_m: f64,
    },
    /// An object's centre is not over the support it stands on: it would fall.
    OffSupport {
        /// The object's index.
        object: usize,
        /// Its support's index.
        support: usize,
        /// How far its centre lies beyond the support's edge (m).
        beyond_m: f64,
    },
}

/// An object's footprint seen from above: an axis-aligned rectangle (half sizes) or a disc.
#[derive(Debug, Clone, Copy)]
enum Footprint {
    Rect(f64, f64),
    Disc(f64),
}

impl Footprint {
    fn of(o: &crate::task::ObjectDef) -> Option<Self> {
        match o.shape? {
            ShapeKind::Box => o.size.map(|s| Self::Rect(s[0] / 2.0, s[1] / 2.0)),
            ShapeKind::Cylinder | ShapeKind::Sphere => o.radius.map(Self::Disc),
        }
    }

    /// How far two footprints centred `d` apart overlap (m; <= 0 when they do not).
    fn overlap(self, other: Self, d: [f64; 2]) -> f64 {
        let [dx, dy] = [d[0].abs(), d[1].abs()];
        match (self, other) {
            (Self::Rect(ax, ay), Self::Rect(bx, by)) => (ax + bx - dx).min(ay + by - dy),
            (Self::Disc(a), Self::Disc(b)) => a + b - dx.hypot(dy),
            (Self::Rect(hx, hy), Self::Disc(r)) | (Self::Disc(r), Self::Rect(hx, hy)) => {
                // The disc's centre's distance from the rectangle (0 inside it).
                let gap = (dx - hx).max(0.0).hypot((dy - hy).max(0.0));
                if gap > 0.0 {
                    r - gap
                } else {
                    r + (hx - dx).min(hy - dy)
                }
            }
        }
    }

    /// How far the point `d` from the centre lies beyond the footprint's edge (m; <= 0 inside).
    fn beyond(self, d: [f64; 2]) -> f64 {
        match self {
            Self::Rect(hx, hy) => (d[0].abs() - hx).max(d[1].abs() - hy),
            Self::Disc(r) => d[0].hypot(d[1]) - r,
        }
    }
}

/// Solids that overlap by more than this (m) are a fault; less is contact, or rounding.
const OVERLAP_TOLERANCE_M: f64 = 1e-4;

impl SceneLayout {
    /// What is wrong with where this layout puts its objects: pairs of solids that overlap
    /// (their heights and footprints both, by more than 0.1 mm), and objects whose centre is not
    /// over the support they stand on, in the task's object order.
    pub fn faults(&self) -> Vec<LayoutFault> {
        let def = &self.task.def;
        let task = &self.task;
        let mut out = Vec::new();
        for (i, o) in def.objects.iter().enumerate() {
            let Some(support) = o.on.as_ref().and_then(|s| def.object_index(s)) else {
                continue;
            };
            let Some(f) = Footprint::of(&def.objects[support]) else {
                continue;
            };
            let d = [
                self.xy[i][0] - self.xy[support][0],
                self.xy[i][1] - self.xy[support][1],
            ];
            let beyond_m = f.beyond(d);
            if beyond_m >= 0.0 {
                out.push(LayoutFault::OffSupport {
                    object: i,
                    support,
                    beyond_m,
                });
            }
        }
        let solids: Vec<(usize, Footprint)> = def
            .objects
            .iter()
            .enumerate()
            .filter(|(_, o)| o.is_solid())
            .filter_map(|(i, o)| Footprint::of(o).map(|f| (i, f)))
            .collect();
        for (k, &(a, fa)) in solids.iter().enumerate() {
            for &(b, fb) in &solids[k + 1..] {
                let (za, zb) = (
                    task.top_z[a] - def.objects[a].height_m(),
                    task.top_z[b] - def.objects[b].height_m(),
                );
                let vertical = task.top_z[a].min(task.top_z[b]) - za.max(zb);
                if vertical <= OVERLAP_TOLERANCE_M {
                    continue;
                }
                let d = [self.xy[b][0] - self.xy[a][0], self.xy[b][1] - self.xy[a][1]];
                let depth_m = fa.overlap(fb, d);
                if depth_m > OVERLAP_TOLERANCE_M {
                    out.push(LayoutFault::Overlap { a, b, depth_m });
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod fault_tests {
    use super::*;

    fn chess() -> Arc<Task> {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/tasks/chess.toml");
        Arc::new(Task::new(crate::task::TaskDef::from_file(&p).unwrap()))
    }

    #[test]
    fn the_shipped_chess_layout_has_no_fault() {
        assert_eq!(SceneLayout::demonstrated(chess()).faults(), vec![]);
    }

    #[test]
    fn a_piece_on_another_and_a_piece_off_the_board_are_faults() {
        let task = chess();
        let i = |n: &str| task.def.object_index(n).unwrap();
        let mut l = SceneLayout::demonstrated(task.clone());
        l.xy[i("knight")] = l.xy[i("queen")];
        let f = l.faults();
        assert!(
            matches!(f[..], [LayoutFault::Overlap { a, b, depth_m }]
                if a == i("queen") && b == i("knight") && (depth_m - 0.016).abs() < 1e-12),
            "{f:?}"
        );
        let mut l = SceneLayout::demonstrated(task.clone());
        let board = l.xy[i("board")];
        l.xy[i("queen")] = [board[0] - 0.1 - 0.002, board[1]];
        let f = l.faults();
        assert!(
            matches!(f[..], [LayoutFault::OffSupport { object, support, beyond_m }]
                if object == i("queen") && support == i("board") && (beyond_m - 0.002).abs() < 1e-9),
            "{f:?}"
        );
    }

    #[test]
    fn footprints_overlap_as_their_geometry_says() {
        let (r, d) = (Footprint::Rect(0.01, 0.02), Footprint::Disc(0.005));
        assert!((r.overlap(d, [0.013, 0.0]) - 0.002).abs() < 1e-12);
        // Beyond the corner: by the distance to the corner.
        let gap = (0.003f64).hypot(0.003);
        assert!((r.overlap(d, [0.013, 0.023]) - (0.005 - gap)).abs() < 1e-12);
        assert!((d.overlap(d, [0.0, 0.004]) - 0.006).abs() < 1e-12);
        assert!(r.beyond([0.0, 0.0]) < 0.0 && (r.beyond([0.0, 0.025]) - 0.005).abs() < 1e-12);
    }
}
