//! `summary.json`: every figure of a run, as pure functions of the stages' values.

use super::Check;
use crate::data::Modality;
use crate::record::Artifacts;
use crate::reproduce::{CostMap, Method, PhysicsOutcome, ReplayedCell, Reproduced};
use crate::scenario::Scenario;
use crate::teach::DemoSummary;
use serde::Serialize;
use std::collections::BTreeMap;

/// One recognition decision.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecognitionEntry {
    /// The file, relative to the results folder.
    pub file: String,
    /// The model that scored it.
    pub modality: Modality,
    /// The forward algorithm's log-likelihood per sample.
    pub per_sample: f64,
    /// The model's decision.
    pub accepted: bool,
    /// What it should be: true for the held-out demonstration of this task.
    pub expected: bool,
}

/// One reproduction's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContextEntry {
    /// Context name.
    pub name: String,
    /// `metric`, `joints`, `hand` or `avoid`.
    pub method: Method,
    /// Mean H.
    pub mean_cost: f64,
    /// Mean H with the joint-angle weights transferred to the context, when the scenario's
    /// `[reproduction] joint_weights = "transferred"`: the cost the collision-aware method
    /// minimises there (equal to `mean_cost` in the demonstrated context).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_cost_transferred: Option<f64>,
    /// |x'(T) - x_d(T)| (m).
    pub final_error: f64,
    /// Steps with a collision.
    pub collisions: usize,
    /// Joint-steps at a position limit.
    pub saturations: usize,
    /// Joint-steps held at the joint's speed limit.
    pub velocity_saturations: usize,
    /// The distinct `link/other` pairs that collided.
    pub collided: Vec<String>,
    /// The deepest collision of the reproduction (kinematic, over its steps), if any.
    pub deepest_collision: Option<DeepestCollision>,
    /// Physics replay outcome (metric and collision-aware reproductions).
    pub physics: Option<PhysicsOutcome>,
}

/// Where a reproduction collides deepest: the arm's link, what it hits and how deep (m).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DeepestCollision {
    /// The arm's link.
    pub link: String,
    /// The scene object or robot link it hits.
    pub other: String,
    /// The penetration depth (m).
    pub depth_m: f64,
}

/// The cost map's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CostMapSummary {
    /// Cells computed.
    pub cells: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Largest final error over the map (m).
    pub worst_final_error: f64,
    /// Smallest and largest mean H over the map.
    pub mean_cost_range: [f64; 2],
    /// Cells with a collision.
    pub cells_with_collisions: usize,
    /// Cells the reachability reference reaches (a collision-free posture at the task's end).
    pub reachable_cells: usize,
    /// Reachable cells whose reproduction ends within `costmap.solved_m` of x_d(T) with no
    /// collision ([`crate::reproduce::CostMapCell::solved`]).
    pub reachable_cells_solved: usize,
    /// Cells where the collision-aware reproduction collides.
    pub avoid_cells_with_collisions: usize,
    /// Reachable cells the collision-aware reproduction solves (the same test).
    pub reachable_cells_solved_avoid: usize,
    /// `reachable_cells_solved / reachable_cells` (1 when no cell is reachable): the rate
    /// `checks.map_solved_rate` judges for the collision-unaware method.
    pub solved_rate_reachable: f64,
    /// `reachable_cells_solved / cells`: the share of the whole map solved, the cells out of
    /// reach counted as unsolved.
    pub solved_rate_all: f64,
    /// `reachable_cells_solved_avoid / reachable_cells`.
    pub solved_rate_reachable_avoid: f64,
    /// `reachable_cells_solved_avoid / cells`.
    pub solved_rate_all_avoid: f64,
    /// The physics replays of the subsample's reachable cells, per method (empty without
    /// physics).
    pub physics: Vec<MapPhysics>,
}

/// How one method's reproductions of the cost map's subsample fare in physics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapPhysics {
    /// The method.
    pub method: Method,
    /// Reachable cells of the subsample replayed.
    pub replayed: usize,
    /// Of them, those whose object ends within `threshold_m` of its goal, no obstacle moved.
    pub passed: usize,
    /// `passed / replayed` (1 when none was replayed).
    pub pass_rate: f64,
    /// The goal distance judged (m): `checks.context_physics_error_m`, else 0.015 at the task's
    /// scale.
    pub threshold_m: f64,
    /// Replays in which an obstacle moved.
    pub obstacles_moved: usize,
    /// The largest end distance of the object from its goal (m).
    pub worst_object_error_m: f64,
}

/// The goal distance a cost-map replay is judged by when the scenario sets none (m, at a task
/// scale of 1).
pub const MAP_PHYSICS_DEFAULT_M: f64 = 0.015;

/// BIC-selected state counts, and how the states read as phases.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct States {
    /// Joint-angle model.
    pub theta: usize,
    /// Hand-path model.
    pub x: usize,
    /// The hand path's GMR covariance over the first third of the task against the last
    /// third ([`crate::learn::TaskModel::spread_ratio`]).
    pub x_spread_ratio: f64,
}

/// `summary.json`: every figure of a run and every check.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// The task's name.
    pub task: String,
    /// Whether the task has obstacles (checked not moved).
    #[serde(skip)]
    pub has_obstacles: bool,
    /// The seed of every random stream.
    pub seed: u64,
    /// States chosen by BIC.
    pub states: States,
    /// Recognition decisions.
    pub recognition: Vec<RecognitionEntry>,
    /// Reproductions at the named contexts.
    pub contexts: Vec<ContextEntry>,
    /// The cost map.
    pub costmap: CostMapSummary,
    /// Checks against the scenario's thresholds.
    pub checks: Vec<Check>,
    /// The training demonstrations.
    pub demos: Vec<DemoSummary>,
    /// Seconds per stage.
    pub timings: BTreeMap<String, f64>,
    /// The method whose reproductions the named-context checks judge
    /// (`[reproduction] method`).
    pub judged_method: Method,
}

/// The summary of a run of `scenario` from its stages' values, the checks against the
/// scenario's thresholds included. `timings` are the stages' seconds (`costmap` among them).
pub fn summarize(
    scenario: &Scenario,
    a: &Artifacts,
    recognition: Vec<RecognitionEntry>,
    timings: BTreeMap<String, f64>,
) -> Summary {
    let threshold_m = scenario
        .checks
        .context_physics_error_m
        .unwrap_or(scenario.placement.length(MAP_PHYSICS_DEFAULT_M));
    let seconds = timings.get("costmap").copied().unwrap_or(0.0);
    let costmap = costmap_summary(&a.costmap, &a.costmap_physics, threshold_m, seconds);
    let mut summary = Summary {
        scenario: scenario.name.clone(),
        task: scenario.task.def().name.clone(),
        has_obstacles: scenario.task().has_obstacles(),
        seed: scenario.seed,
        states: States {
            theta: a.models.theta.states,
            x: a.models.x.states,
            x_spread_ratio: a.models.x.spread_ratio(),
        },
        recognition,
        contexts: a.reproductions.iter().map(context_entry).collect(),
        costmap,
        checks: Vec::new(),
        demos: a.demos.train.iter().map(|d| d.summary.clone()).collect(),
        timings,
        judged_method: a.judged_method,
    };
    summary.checks = super::evaluate(&scenario.checks, &summary);
    summary
}

/// The figures of one reproduction at a named context.
pub fn context_entry(r: &Reproduced) -> ContextEntry {
    let (rep, physics) = (&r.reproduction, &r.physics);
    let mut collided: Vec<String> = rep
        .collisions
        .iter()
        .map(|c| format!("{}/{}", c.link, c.other))
        .collect();
    collided.sort();
    collided.dedup();
    let deepest_collision = rep
        .collisions
        .iter()
        .fold(None::<&crate::reproduce::Collision>, |best, c| match best {
            Some(b) if b.depth_m >= c.depth_m => Some(b),
            _ => Some(c),
        })
        .map(|c| DeepestCollision {
            link: c.link.clone(),
            other: c.other.clone(),
            depth_m: c.depth_m,
        });
    ContextEntry {
        name: rep.context.clone(),
        method: rep.method,
        mean_cost: rep.mean_cost,
        mean_cost_transferred: rep.mean_cost_transferred,
        final_error: rep.final_error,
        collisions: rep.collision_steps,
        saturations: rep.saturations,
        velocity_saturations: rep.velocity_saturations,
        collided,
        deepest_collision,
        physics: physics.clone(),
    }
}

/// The cost map's figures, its physics replays judged against `threshold_m`; `seconds` is the
/// wall time it took.
pub fn costmap_summary(
    map: &CostMap,
    replayed: &[ReplayedCell],
    threshold_m: f64,
    seconds: f64,
) -> CostMapSummary {
    let count = |f: &dyn Fn(&crate::reproduce::CostMapCell) -> bool| {
        map.cells.iter().filter(|c| f(c)).count()
    };
    let costs = map.cells.iter().map(|c| c.mean_cost);
    let (reachable, solved, solved_avoid) = (
        count(&|c| c.reachable),
        count(&|c| c.solved(map.solved_m)),
        count(&|c| c.avoid_solved(map.solved_m)),
    );
    let rate = |n: usize, of: usize| if of == 0 { 1.0 } else { n as f64 / of as f64 };
    CostMapSummary {
        cells: map.cells.len(),
        seconds,
        worst_final_error: map.cells.iter().map(|c| c.final_error).fold(0.0, f64::max),
        mean_cost_range: [
            costs.clone().fold(f64::INFINITY, f64::min),
            costs.fold(f64::NEG_INFINITY, f64::max),
        ],
        cells_with_collisions: count(&|c| c.collisions > 0),
        reachable_cells: reachable,
        reachable_cells_solved: solved,
        avoid_cells_with_collisions: count(&|c| c.avoid.collisions > 0),
        reachable_cells_solved_avoid: solved_avoid,
        solved_rate_reachable: rate(solved, reachable),
        solved_rate_all: rate(solved, map.cells.len()),
        solved_rate_reachable_avoid: rate(solved_avoid, reachable),
        solved_rate_all_avoid: rate(solved_avoid, map.cells.len()),
        physics: map_physics(replayed, threshold_m),
    }
}

/// Per method, how the cost map's replays fare against `threshold_m`.
pub fn map_physics(replayed: &[ReplayedCell], threshold_m: f64) -> Vec<MapPhysics> {
    Method::ALL
        .into_iter()
        .filter(|m| replayed.iter().any(|r| r.method == *m))
        .map(|method| {
            let of: Vec<&ReplayedCell> = replayed.iter().filter(|r| r.method == method).collect();
            let passed = of.iter().filter(|r| r.passed(threshold_m)).count();
            MapPhysics {
                method,
                replayed: of.len(),
                passed,
                pass_rate: passed as f64 / of.len() as f64,
                threshold_m,
                obstacles_moved: of.iter().filter(|r| r.obstacles_moved).count(),
                worst_object_error_m: of.iter().map(|r| r.object_error_m).fold(0.0, f64::max),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(method: Method, object_error_m: f64, obstacles_moved: bool) -> ReplayedCell {
        ReplayedCell {
            coords: [0.0, 0.0],
            method,
            grasped: true,
            object_error_m,
            obstacles_moved,
        }
    }

    #[test]
    fn map_physics_counts_passes_per_method_in_method_order() {
        let replayed = [
            cell(Method::Metric, 0.005, false),
            cell(Method::Avoid, 0.020, false),
            cell(Method::Metric, 0.016, false),
            cell(Method::Avoid, 0.004, true),
            cell(Method::Metric, 0.001, false),
        ];
        let p = map_physics(&replayed, 0.015);
        assert_eq!(p.len(), 2);
        assert_eq!(p[0].method, Method::Metric);
        assert_eq!((p[0].replayed, p[0].passed), (3, 2));
        assert!((p[0].pass_rate - 2.0 / 3.0).abs() < 1e-15);
        assert_eq!(p[0].worst_object_error_m, 0.016);
        assert_eq!(p[0].obstacles_moved, 0);
        // An obstacle moved fails the replay however close the object ends.
        assert_eq!(p[1].method, Method::Avoid);
        assert_eq!((p[1].passed, p[1].obstacles_moved), (0, 1));
        assert_eq!(p[1].pass_rate, 0.0);
        assert_eq!(p[1].threshold_m, 0.015);
    }

    #[test]
    fn no_replays_no_map_physics() {
        assert!(map_physics(&[], 0.015).is_empty());
    }
}
