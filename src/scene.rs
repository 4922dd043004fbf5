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
