//! Physics replays of a subsample of the cost map: whether the kinematic answer holds when the
//! arm's motors run it in the rapier world and the object has to follow.

use super::{
    CollisionChecker, CostMap, Desired, GraspPlan, Method, SolverParams, cell_context,
    replay_distinct, reproduce,
};
use crate::progress::Progress;
use crate::robot::Arm;
use crate::scene::SceneLayout;
use crate::sim::SimError;
use rayon::prelude::*;
use serde::Serialize;

/// One cost-map cell's reproduction replayed in physics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayedCell {
    /// The cell (as [`super::CostMapCell::coords`]).
    pub coords: [f64; 2],
    /// The reproduction replayed.
    pub method: Method,
    /// Whether the gripper closed on the object.
    pub grasped: bool,
    /// The object's distance from its goal at the end (m), as [`super::PhysicsOutcome`].
    pub object_error_m: f64,
    /// Whether an obstacle moved by more than 1 mm.
    pub obstacles_moved: bool,
}

impl ReplayedCell {
    /// The object ends within `threshold_m` of its goal and no obstacle moved.
    pub fn passed(&self, threshold_m: f64) -> bool {
        self.object_error_m <= threshold_m && !self.obstacles_moved
    }
}

/// `per_axis` grid indices spread evenly over `0..n`, the ends included (all of them when
/// `n <= per_axis`).
pub fn subsample_indices(n: usize, per_axis: usize) -> Vec<usize> {
    if n <= per_axis || per_axis < 2 {
        return (0..n).collect();
    }
    let mut v: Vec<usize> = (0..per_axis)
        .map(|i| (i * (n - 1) + (per_axis - 1) / 2) / (per_axis - 1))
        .collect();
    v.dedup();
    v
}

/// Replays, for each of `cells` (indices into `map.cells`, as [`subsample_cells`] gives
/// them), each of `methods`' reproductions in physics ([`replay_distinct`]: a method whose
/// trajectory equals an earlier one's in the same cell takes its outcome). Results in cell
/// order, then method order, whatever the thread count; `progress` advances once per result.
#[allow(clippy::too_many_arguments)]
pub fn replay_subsample(
    arm: &Arm,
    desired: &Desired,
    layout: &SceneLayout,
    map: &CostMap,
    cells: &[usize],
    methods: &[Method],
    solver: &SolverParams,
    grasp: &GraspPlan,
    progress: &dyn Progress,
) -> Result<Vec<ReplayedCell>, SimError> {
    let contexts: Vec<_> = cells
        .iter()
        .map(|&c| cell_context(arm, layout, map.cells[c].coords))
        .collect();
    let jobs: Vec<(usize, Method)> = (0..cells.len())
        .flat_map(|k| methods.iter().map(move |m| (k, *m)))
        .collect();
    let reps: Vec<_> = jobs
        .par_iter()
        .map(|&(k, method)| {
            let checker = CollisionChecker::new(arm, &contexts[k].layout);
            reproduce(arm, desired, &contexts[k], method, &checker, solver)
        })
        .collect();
    let items: Vec<_> = jobs
        .iter()
        .zip(&reps)
        .map(|(&(k, _), r)| (k, &contexts[k], r))
        .collect();
    let outcomes = replay_distinct(arm, &items, grasp, progress)?;
    Ok(jobs
        .iter()
        .zip(outcomes)
        .map(|(&(k, method), o)| ReplayedCell {
            coords: map.cells[cells[k]].coords,
            method,
            grasped: o.grasped,
            object_error_m: o.object_error_m,
            obstacles_moved: o.obstacles_moved,
        })
        .collect())
}

/// The reachable cells of the subsample, as indices into `map.cells`.
pub fn subsample_cells(map: &CostMap, per_axis: usize) -> Vec<usize> {
    let (a, b) = (map.first.len(), map.second.len());
    let (ia, ib) = (
        subsample_indices(a, per_axis),
        subsample_indices(b, per_axis),
    );
    ia.iter()
        .flat_map(|i| ib.iter().map(move |j| i * b + j))
        .filter(|&c| map.cells[c].reachable)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_subsample_spreads_over_the_grid_with_its_ends() {
        assert_eq!(subsample_indices(21, 5), vec![0, 5, 10, 15, 20]);
        assert_eq!(subsample_indices(9, 5), vec![0, 2, 4, 6, 8]);
        assert_eq!(subsample_indices(6, 5), vec![0, 1, 3, 4, 5]);
        assert_eq!(subsample_indices(5, 5), vec![0, 1, 2, 3, 4]);
        assert_eq!(subsample_indices(3, 5), vec![0, 1, 2]);
        for n in 5..60 {
            let v = subsample_indices(n, 5);
            assert_eq!((v.len(), v[0], v[4]), (5, 0, n - 1), "{n}: {v:?}");
            assert!(v.windows(2).all(|w| w[0] < w[1]));
        }
    }
}
