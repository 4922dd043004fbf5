use super::{
    CollisionChecker, Context, Desired, Method, ReachParams, SolverParams, reach, reproduce,
};
use crate::progress::Progress;
use crate::robot::{Arm, Robot};
use crate::scene::SceneLayout;
use crate::task::{Task, Vary};
use rayon::prelude::*;
use std::sync::Arc;

/// One cell of a cost map.
#[derive(Debug, Clone, PartialEq)]
pub struct CostMapCell {
    /// What the task's context varies, at this cell (a goal's [x, y] in m, joints in rad).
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
    /// limits puts the point the collision-aware method steers at the task's end, placed at the
    /// cell's goal: the hand point at x_d(T), or where the task carries an object its centre
    /// where [`super::HeldPoint`] wants it.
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

    /// Ends within `solved_m` of x_d(T) with no collision.
    pub fn solved(&self, solved_m: f64) -> bool {
        self.final_error <= solved_m && self.collisions == 0
    }
}

impl CostMapCell {
    /// The reachability reference reaches the cell and the reproduction ends within
    /// `solved_m` of x_d(T) with no collision.
    pub fn solved(&self, solved_m: f64) -> bool {
        self.reachable && self.outcome(Method::Metric).solved(solved_m)
    }

    /// As [`Self::solved`], for the collision-aware reproduction.
    pub fn avoid_solved(&self, solved_m: f64) -> bool {
        self.reachable && self.avoid.solved(solved_m)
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
    pub task: Arc<Task>,
    /// Values of the first coordinate (what the context varies: a goal's x, a joint).
    pub first: Vec<f64>,
    /// Values of the second coordinate.
    pub second: Vec<f64>,
    /// Cells, the first coordinate outer: cell (i, j) at `i * second.len() + j`.
    pub cells: Vec<CostMapCell>,
    /// A cell's reproduction solves the task when it ends within this of x_d(T) (m;
    /// `[costmap] solved_m`); its reachability reference reaches within half of it.
    pub solved_m: f64,
}

/// The ranges of the cost map's two coordinates: the task's `[context.map] range` if given;
/// else, for a goal moved on a support (`keep_on`), the goals that keep every object following
/// the goal (and the goal itself) on that support, each centre at least `margin_m` inside its
/// edges; for joints, their limits from the URDF.
pub fn map_ranges(robot: &Robot, layout: &SceneLayout) -> [[f64; 2]; 2] {
    let def = &layout.task.def;
    let map = &def.context.map;
    if let Some(r) = map.range {
        return r;
    }
    match def.context.vary {
        Vary::Goal => {
            let support = map
                .keep_on
                .as_ref()
                .and_then(|s| def.object_index(s))
                .expect("a checked task names the map's support");
            let c = layout.xy[support];
            let size = def.objects[support].size.unwrap_or([0.0; 3]);
            // The offsets of the objects that follow the goal, as the task places them.
            let offsets: Vec<[f64; 2]> = def
                .objects
                .iter()
                .filter(|o| o.follows_goal() && o.on.as_ref() == Some(&def.objects[support].name))
                .map(|o| o.at)
                .collect();
            let axis = |k: usize| {
                let half = size[k] / 2.0;
                let below = offsets.iter().map(|o| -o[k]).fold(0.0f64, f64::max);
                let above = offsets.iter().map(|o| o[k]).fold(0.0f64, f64::max);
                [
                    c[k] - half + (map.margin_m + below),
                    c[k] + half - (map.margin_m + above),
                ]
            };
            [axis(0), axis(1)]
        }
        Vary::Joints => {
            let limit = |name: &str| {
                robot
                    .joint_limits(name)
                    .unwrap_or([-std::f64::consts::PI, std::f64::consts::PI])
            };
            [limit(&def.context.joints[0]), limit(&def.context.joints[1])]
        }
    }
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

/// The context of a cost-map cell at `coords`: what the task's context varies set there.
pub fn cell_context(arm: &Arm, layout: &SceneLayout, coords: [f64; 2]) -> Context {
    Context::new("cell", layout.with_context_coords(coords), layout, arm)
}

/// The metric reproduction and the collision-aware one over an `n x n` grid of contexts, in parallel (each cell is
/// independent, results gathered in order, so the map does not depend on the thread count).
///
/// The grid spans [`map_ranges`]. Each cell also gets its reachability reference
/// ([`reach`], started from the collision-aware and the metric reproductions' last postures,
/// then theta_d(T), then its own spread of starts). `progress`
/// advances as each cell finishes.
pub fn costmap(
    arm: &Arm,
    desired: &Desired,
    layout: &SceneLayout,
    n: usize,
    solver: &SolverParams,
    solved_m: f64,
    progress: &dyn Progress,
) -> CostMap {
    let reach_params = ReachParams {
        tolerance_m: solved_m / 2.0,
        ..ReachParams::default()
    };
    // The reference asks for the point the collision-aware method steers at the end: the
    // held object's centre where the task carries one, else the hand point.
    let optima = desired.optima_at(arm, &layout.goal_marker(arm));
    let held = super::HeldPoint::new(arm, desired, &optima);
    let end = desired.len() - 1;
    let (chain, end_x) = super::HeldPoint::steered(held.as_ref(), arm, desired, end);
    let [r1, r2] = map_ranges(&arm.robot, layout);
    let (first, second) = (linspace(r1[0], r1[1], n), linspace(r2[0], r2[1], n));
    let coords: Vec<[f64; 2]> = first
        .iter()
        .flat_map(|a| second.iter().map(move |b| [*a, *b]))
        .collect();
    let cells = coords
        .par_iter()
        .map(|&c| {
            let ctx = cell_context(arm, layout, c);
            let checker = CollisionChecker::new(arm, &ctx.layout);
            // The map keeps only the paper's H of the metric, so its transferred weights (the
            // collision-aware method's, scored for the named contexts' baselines) are not made.
            let paper = super::SolverParams {
                joint_weights: super::JointWeights::Demonstrated,
                ..*solver
            };
            let r = reproduce(arm, desired, &ctx, Method::Metric, &checker, &paper);
            let avoid = reproduce(arm, desired, &ctx, Method::Avoid, &checker, solver);
            let target = ctx.goal + end_x;
            let reference = reach(
                arm,
                chain,
                &checker,
                &ctx.layout,
                &target,
                &[
                    avoid.theta.last().expect("steps").clone(),
                    r.theta.last().expect("steps").clone(),
                    desired.theta[end].clone(),
                ],
                &reach_params,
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
        task: layout.task.clone(),
        first,
        second,
        cells,
        solved_m,
    }
}
