//! What the arm did to the scene, measured the same way for a demonstration and a replay: where
//! the task's object ended relative to its goal, and whether an obstacle moved.

use super::World;
use crate::scenario::Task;
use crate::scene::{ObjectKind, SceneLayout};
use nalgebra::Vector3;

/// An obstacle that moved by more than this (m) counts as knocked.
pub const OBSTACLE_MOVED_M: f64 = 0.001;

/// The scene at the start of a run, to measure the run's outcome against at its end.
#[derive(Debug, Clone)]
pub struct SceneWatch {
    task: Task,
    object: ObjectKind,
    /// Each obstacle and where it stood at the start.
    obstacles: Vec<(ObjectKind, Vector3<f64>)>,
}

impl SceneWatch {
    /// Notes where `world`'s obstacles stand now (the start of a run in `layout`).
    pub fn start(world: &World, layout: &SceneLayout) -> Self {
        let obstacles = world
            .object_kinds()
            .into_iter()
            .filter(|k| k.is_obstacle())
            .map(|k| (k, world.object_pose(k).expect("present").translation.vector))
            .collect();
        Self {
            task: layout.task,
            object: layout.task_object(),
            obstacles,
        }
    }

    /// The object the task moves (the queen or the sugar).
    pub fn object(&self) -> ObjectKind {
        self.object
    }

    /// How far the task's object is from `goal` now (m): chess, the horizontal distance of the
    /// queen's centre from the goal square's centre; sugar, the distance of the sugar's centre
    /// from the mouth marker.
    pub fn object_error_m(&self, world: &World, goal: &Vector3<f64>) -> f64 {
        let p = world
            .object_pose(self.object)
            .expect("present")
            .translation
            .vector;
        match self.task {
            Task::Chess => ((p.x - goal.x).powi(2) + (p.y - goal.y).powi(2)).sqrt(),
            Task::Sugar => (p - goal).norm(),
        }
    }

    /// Whether an obstacle now stands more than [`OBSTACLE_MOVED_M`] from where it started.
    pub fn obstacles_moved(&self, world: &World) -> bool {
        self.obstacles.iter().any(|(k, p0)| {
            (world.object_pose(*k).expect("present").translation.vector - p0).norm()
                > OBSTACLE_MOVED_M
        })
    }
}
