//! Reproduction in new contexts (paper sections III-B, III-C and IV-B): the desired trajectories
//! and weights from GMR, the metric H of eq. 2, the Lagrange step of eq. 5 under joint limits
//! with collision checks, two baselines, cost maps over many contexts, and the physics replay.

mod collision;
mod costmap;
mod desired;
mod held;
mod reach;
mod replay;
mod solver;
mod subsample;
mod transfer;

pub use collision::{Clearance, Collision, CollisionChecker};
pub use costmap::{CostMap, CostMapCell, MethodOutcome, cell_context, costmap, map_ranges};
pub use desired::{Desired, Optima, ReproduceError};
pub use held::HeldPoint;
pub use reach::{Reach, ReachParams, reach};
pub use replay::{GraspPlan, PhysicsOutcome, Reproduced, replay, replay_distinct};
pub use solver::{
    ClearanceParams, Context, DEMONSTRATED, Method, Reproduction, SolverParams, StepSolver, cost,
    reproduce,
};
pub use subsample::{ReplayedCell, replay_subsample, subsample_cells, subsample_indices};
pub use transfer::{JointWeights, transferred_weights};

/// A posture (or any vector over the arm's joints) as the fixed-size vector of a kernel over N
/// joints ([`crate::with_dofs!`]): the same numbers, on the stack.
#[inline]
pub(crate) fn fixed<const N: usize>(v: &nalgebra::DVector<f64>) -> nalgebra::SVector<f64, N> {
    nalgebra::SVector::from_column_slice(v.as_slice())
}

/// An N x N matrix over the joints (W_theta) as a kernel's fixed-size one.
#[inline]
pub(crate) fn fixed_matrix<const N: usize>(
    m: &nalgebra::DMatrix<f64>,
) -> nalgebra::SMatrix<f64, N, N> {
    nalgebra::SMatrix::from_column_slice(m.as_slice())
}

/// A kernel's fixed-size vector as the stage's dynamic one.
#[inline]
pub(crate) fn dynamic<const N: usize>(v: &nalgebra::SVector<f64, N>) -> nalgebra::DVector<f64> {
    nalgebra::DVector::from_column_slice(v.as_slice())
}

/// A kernel's fixed-size N x N matrix as the stage's dynamic one.
#[inline]
pub(crate) fn dynamic_matrix<const N: usize>(
    m: &nalgebra::SMatrix<f64, N, N>,
) -> nalgebra::DMatrix<f64> {
    nalgebra::DMatrix::from_column_slice(N, N, m.as_slice())
}

/// The HOAP-2 and its right arm and the chess scenario's demonstrated layout: the scene the
/// stage's unit tests reproduce in.
#[cfg(test)]
fn chess_scene() -> (crate::robot::Arm, crate::scene::SceneLayout) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/chess.toml");
    let s = crate::scenario::Scenario::from_file(std::path::Path::new(path)).unwrap();
    let layout = crate::scene::SceneLayout::demonstrated(s.task());
    (s.arm().unwrap(), layout)
}
