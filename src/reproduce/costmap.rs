use super::{
    CollisionChecker, Context, Desired, Method, ReachParams, SolverParams, reach, reproduce,
};
use crate::progress::Progress;
use crate::robot::{Chain, Robot};
use crate::scenario::Task;
use crate::scene::SceneLayout;
use rayon::prelude::*;

/// One cell of a cost map.
#[derive(Debug, Clone, PartialEq)]
pub struct CostMapCell {
    /// Chess: goal [x, y] (world, m); sugar: head [pan, tilt] (rad).
    pub coords: [f64; 2],
    /// Mean H of the metric reproduction.
    pub mean_cost: f64,
    /// |x'(T) - x_d(T)| (m).
    pub final_error: f64,
    /// Steps with a collision.
    pub collisions: usize,
    /// Joint-steps at a limit.
    pub saturations: usize,
    /// The reachability reference ([`reach`]): some collision-free posture inside the joint
    /// limits puts the hand point at the task's end, x_d(T) placed at the cell's goal.
    pub reachable: bool,
    /// How far the reference's posture misses that point (m): at most 5 mm when reachable,
    /// else the closest collision-free miss found ([`super::Reach::error`]).
    pub reach_error: f64,
    /// The collision-aware reproduction ([`Method::Avoid`]) in the same context.
    pub avoid: MethodOutcome,
}

/// How one method's reproduction ends in a cost-map cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MethodOutcome {
    /// Mean H.
    pub mean_cost: f64,
    /// |x'(T) - x_d(T)| (m).
    pub final_error: f64,
    /// Steps with a collision.
    pub collisions: usize,
}

impl MethodOutcome {
    fn of(r: &super::Reproduction) -> Self {
        Self {
            mean_cost: r.mean_cost,
            final_error: r.final_error,
            collisions: r.collision_steps,
        }
    }

    /// Ends within [`SOLVED_M`] of x_d(T) with no collision.
    pub fn solved(&self) -> bool {
        self.final_error <= SOLVED_M && self.collisions == 0
    }
}

/// A cost-map cell's reproduction solves the task when it ends within this of x_d(T) (m).
pub const SOLVED_M: f64 = 0.01;

impl CostMapCell {
    /// The reachability reference reaches the cell and the reproduction ends within
    /// [`SOLVED_M`] of x_d(T) with no collision.
    pub fn solved(&self) -> bool {
        self.reachable && self.outcome(Method::Metric).solved()
    }

    /// As [`Self::solved`], for the collision-aware reproduction.
    pub fn avoid_solved(&self) -> bool {
        self.reachable && self.avoid.solved()
    }

    /// How `method`'s reproduction ends here (the metric's or the collision-aware one's; the
    /// map computes no other).
    pub fn outcome(&self, method: Method) -> MethodOutcome {
        match method {
            Method::Avoid => self.avoid,
            _ => MethodOutcome {
                mean_cost: self.mean_cost,
                final_error: self.final_error,
                collisions: self.collisions,
            },
        }
    }
}

/// A cost map over contexts (paper Fig. 8 and 9).
#[derive(Debug, Clone)]
pub struct CostMap {
    /// The task.
    pub task: Task,
    /// Values of the first coordinate (goal x, or pan).
    pub first: Vec<f64>,
    /// Values of the second coordinate (goal y, or tilt).
    pub second: Vec<f64>,
    /// Cells, the first coordinate outer: cell (i, j) at `i * second.len() + j`.
    pub cells: Vec<CostMapCell>,
}

fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            if n == 1 {
                (lo + hi) / 2.0
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// The context of a cost-map cell at `coords`: the goal moved there (chess) or the head turned
/// there (sugar).
pub fn cell_context(robot: &Robot, layout: &SceneLayout, coords: [f64; 2]) -> Context {
    Context::new("cell", layout.with_context_coords(coords), layout, robot)
}

/// The metric reproduction and the collision-aware one over an `n x n` grid of contexts, in parallel (each cell is
/// independent, results gathered in order, so the map does not depend on the thread count).
///
/// Chess: goal squares over the board, kept where the queen's start (two squares nearer the
/// robot) and the knight and bishop (one square to either side) stay on the board. Sugar: head
/// pan x tilt over the head's limits. Each cell also gets its reachability reference
/// ([`reach`], started from the collision-aware and the metric reproductions' last postures,
/// then theta_d(T), then its own spread of starts). `progress`
/// advances as each cell finishes.
pub fn costmap(
    robot: &Robot,
    chain: &Chain,
    desired: &Desired,
    layout: &SceneLayout,
    n: usize,
    solver: &SolverParams,
    progress: &dyn Progress,
) -> CostMap {
    let (first, second) = match layout.task {
        Task::Chess => {
            let (sq, half) = (layout.square_m, 4.0 * layout.square_m);
            let [cx, cy] = layout.board_center;
            let dq = [
                layout.goal[0] - layout.queen[0],
                layout.goal[1] - layout.queen[1],
            ];
            // The knight and bishop stand one rank beyond the goal.
            let x_lo = cx - half + 0.5 * sq + dq[0].max(0.0);
            let x_hi = cx + half - 1.5 * sq + dq[0].min(0.0);
            (
                linspace(x_lo, x_hi, n),
                linspace(cy - half + 1.5 * sq, cy + half - 1.5 * sq, n),
            )
        }
        Task::Sugar => {
            // Head pan x tilt over the limits the URDF gives.
            let pan = robot.joint_limits("head_joint_1").unwrap_or([-1.0, 1.0]);
            let tilt = robot.joint_limits("head_joint_2").unwrap_or([-0.25, 1.0]);
            (linspace(pan[0], pan[1], n), linspace(tilt[0], tilt[1], n))
        }
    };
    let coords: Vec<[f64; 2]> = first
        .iter()
        .flat_map(|a| second.iter().map(move |b| [*a, *b]))
        .collect();
    let cells = coords
        .par_iter()
        .map(|&c| {
            let ctx = cell_context(robot, layout, c);
            let checker = CollisionChecker::new(robot, &ctx.layout);
            // The map keeps only the paper's H of the metric, so its transferred weights (the
            // collision-aware method's, scored for the named contexts' baselines) are not made.
            let paper = super::SolverParams {
                joint_weights: super::JointWeights::Demonstrated,
                ..*solver
            };
            let r = reproduce(
                robot,
                chain,
                desired,
                &ctx,
                Method::Metric,
                &checker,
                &paper,
            );
            let avoid = reproduce(robot, chain, desired, &ctx, Method::Avoid, &checker, solver);
            let end = desired.len() - 1;
            let target = ctx.goal + desired.x[end];
            let reference = reach(
                robot,
                chain,
                &checker,
                &ctx.layout,
                &target,
                &[
                    *avoid.theta.last().expect("steps"),
                    *r.theta.last().expect("steps"),
                    desired.theta[end],
                ],
                &ReachParams::default(),
            );
            progress.advance();
            CostMapCell {
                coords: c,
                mean_cost: r.mean_cost,
                final_error: r.final_error,
                collisions: r.collision_steps,
                saturations: r.saturations,
                reachable: reference.reachable,
                reach_error: reference.error,
                avoid: MethodOutcome::of(&avoid),
            }
        })
        .collect();
    CostMap {
        task: layout.task,
        first,
        second,
        cells,
    }
}
