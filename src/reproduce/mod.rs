//! Reproduction in new contexts (paper sections III-B, III-C and IV-B): the desired trajectories
//! and weights from GMR, the metric H of eq. 2, the Lagrange step of eq. 5 under joint limits
//! with collision checks, two baselines, cost maps over many contexts, and the physics replay.

mod collision;
mod costmap;
mod desired;
mod reach;
mod replay;
mod solver;
mod subsample;

pub use collision::{Clearance, Collision, CollisionChecker};
pub use costmap::{CostMap, CostMapCell, MethodOutcome, SOLVED_M, cell_context, costmap};
pub use desired::{Desired, ReproduceError};
pub use reach::{Reach, ReachParams, reach};
pub use replay::{GraspPlan, PhysicsOutcome, replay, replay_distinct};
pub use solver::{
    ClearanceParams, Context, DEMONSTRATED, Method, Reproduction, SolverParams, StepSolver, cost,
    reproduce,
};
pub use subsample::{ReplayedCell, replay_subsample, subsample_cells, subsample_indices};
