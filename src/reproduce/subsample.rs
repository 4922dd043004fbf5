//! Physics replays of a subsample of the cost map: whether the kinematic answer holds when the
//! arm's motors run it in the rapier world and the object has to follow.

use super::{
    CollisionChecker, CostMap, Desired, GraspPlan, Method, SolverParams, cell_context, replay,
    reproduce,
};
use crate::robot::{Chain, Robot};
use crate::sim::{SceneLayout, SimError};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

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
    /// Chess: whether the knight or the bishop moved by more than 1 mm.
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

/// Replays, for every reachable cell of the `per_axis x per_axis` subsample of `map`, each of
/// `methods`' reproductions in physics, the cells in parallel (results in cell order, then
/// method order, whatever the thread count). A replay is a deterministic function of the
/// context and the joint trajectory, so a method whose trajectory equals an earlier one's in
/// the same cell (the collision-aware reproduction wherever no constraint binds) takes that
/// replay's outcome instead of running it again. `on_cell` is called as each cell finishes.
#[allow(clippy::too_many_arguments)]
pub fn replay_subsample(
    urdf: &Path,
    robot: &Robot,
    chain: &Chain,
    desired: &Desired,
    layout: &SceneLayout,
    map: &CostMap,
    per_axis: usize,
    methods: &[Method],
    solver: &SolverParams,
    grasp: &GraspPlan,
    on_cell: &(dyn Fn() + Sync),
) -> Result<Vec<ReplayedCell>, SimError> {
    let cells: Vec<Vec<ReplayedCell>> = subsample_cells(map, per_axis)
        .par_iter()
        .map(|&c| {
            let coords = map.cells[c].coords;
            let ctx = cell_context(robot, layout, coords);
            let checker = CollisionChecker::new(robot, &ctx.layout);
            let mut done: Vec<(Vec<nalgebra::Vector4<f64>>, ReplayedCell)> = Vec::new();
            for &method in methods {
                let rep = reproduce(robot, chain, desired, &ctx, method, &checker, solver);
                let cell = match done.iter().find(|(theta, _)| *theta == rep.theta) {
                    Some((_, twin)) => ReplayedCell {
                        method,
                        ..twin.clone()
                    },
                    None => {
                        let outcome = replay(urdf, robot, &ctx, &rep, grasp)?;
                        ReplayedCell {
                            coords,
                            method,
                            grasped: outcome.grasped,
                            object_error_m: outcome.object_error_m,
                            obstacles_moved: outcome.obstacles_moved,
                        }
                    }
                };
                done.push((rep.theta, cell));
            }
            on_cell();
            Ok(done.into_iter().map(|(_, c)| c).collect())
        })
        .collect::<Result<_, SimError>>()?;
    Ok(cells.into_iter().flatten().collect())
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
