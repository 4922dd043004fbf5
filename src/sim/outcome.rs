//! What the arm did to the scene, measured the same way for a demonstration and a replay: where
//! the task's object ended relative to its goal, and whether an obstacle moved.

use super::World;
use crate::scene::SceneLayout;
use crate::task::Distance;
use nalgebra::Vector3;

/// An obstacle that moved by more than this (m) counts as knocked.
pub const OBSTACLE_MOVED_M: f64 = 0.001;

/// The scene at the start of a run, to measure the run's outcome against at its end.
#[derive(Debug, Clone)]
pub struct SceneWatch {
    distance: Distance,
    object: usize,
    /// Each obstacle and where it stood at the start.
    obstacles: Vec<(usize, Vector3<f64>)>,
}

impl SceneWatch {
    /// Notes where `world`'s obstacles stand now (the start of a run in `layout`).
    pub fn start(world: &World, layout: &SceneLayout) -> Self {
        let obstacles = world
            .object_kinds()
            .into_iter()
            .filter(|&k| layout.task.is_obstacle(k))
            .map(|k| (k, world.object_pose(k).expect("present").translation.vector))
            .collect();
        Self {
            distance: layout.task.def.outcome.distance,
            object: layout.task_object(),
            obstacles,
        }
    }

    /// The object the task moves (its index in the task's objects).
    pub fn object(&self) -> usize {
        self.object
    }

    /// How far the task's object is from `goal` now (m): the distance of its centre, in 3-D or
    /// in the horizontal plane (a pushed piece's from its square's centre) as the task's
    /// `[outcome] distance` says.
    pub fn object_error_m(&self, world: &World, goal: &Vector3<f64>) -> f64 {
        let p = world
            .object_pose(self.object)
            .expect("present")
            .translation
            .vector;
        match self.distance {
            Distance::Horizontal => ((p.x - goal.x).powi(2) + (p.y - goal.y).powi(2)).sqrt(),
            Distance::Full => (p - goal).norm(),
        }
    }

    /// The obstacle that moved farthest from where it started, by its task name, and how far
    /// (m); `None` for a task without obstacles.
    pub fn most_moved_obstacle(
        &self,
        world: &World,
        layout: &SceneLayout,
    ) -> Option<(String, f64)> {
        self.obstacles
            .iter()
            .map(|(k, p0)| {
                let d = (world.object_pose(*k).expect("present").translation.vector - p0).norm();
                (layout.task.def.objects[*k].name.clone(), d)
            })
            .fold(None, |best: Option<(String, f64)>, (n, d)| match best {
                Some((_, b)) if b >= d => best,
                _ => Some((n, d)),
            })
    }

    /// Whether an obstacle now stands more than [`OBSTACLE_MOVED_M`] from where it started.
    pub fn obstacles_moved(&self, world: &World) -> bool {
        self.obstacles.iter().any(|(k, p0)| {
            (world.object_pose(*k).expect("present").translation.vector - p0).norm()
                > OBSTACLE_MOVED_M
        })
    }
}
