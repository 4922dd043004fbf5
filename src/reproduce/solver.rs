#[cfg(test)]
use super::dynamic_matrix;
use super::{Collision, CollisionChecker, Desired};
use super::{dynamic, fixed, fixed_matrix};
use crate::robot::Arm;
use crate::scene::SceneLayout;
use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};
use serde::Serialize;

/// How a reproduction chooses its joint trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The paper's: the Lagrange solution of eq. 5, trading joint and hand constraints by W(t).
    Metric,
    /// Baseline: replay theta_d(t) alone (clamped to the limits).
    Joints,
    /// Baseline: follow x_d(t) alone by least-norm inverse kinematics.
    Hand,
    /// The paper's metric under the body's clearance too: each step solves eq. 5 inside the
    /// joint and speed limits and one linear inequality per arm-link / obstacle pair closer
    /// than the margin (the velocity damper of Faverjon & Tournassoud, 1987, as in Kanehiro
    /// et al., 2008), so the arm slides along an obstacle instead of into it. After the grasp
    /// its x is the held object's centre ([`super::HeldPoint`]), not the hand point.
    Avoid,
}

impl Method {
    /// The name in results files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Metric => "metric",
            Self::Joints => "joints",
            Self::Hand => "hand",
            Self::Avoid => "avoid",
        }
    }

    /// All methods, the paper's first.
    pub const ALL: [Method; 4] = [Method::Metric, Method::Joints, Method::Hand, Method::Avoid];

    /// A baseline the metric of imitation is compared with (one constraint alone).
    pub fn is_baseline(self) -> bool {
        matches!(self, Self::Joints | Self::Hand)
    }
}

/// The name of the context the demonstrations were given in.
pub const DEMONSTRATED: &str = "demonstrated";

/// A context to reproduce the task in: a layout (goal moved or head turned) and its goal marker.
#[derive(Debug, Clone)]
pub struct Context {
    /// Name in results files.
    pub name: String,
    /// Scene layout.
    pub layout: SceneLayout,
    /// Goal marker, world frame (m).
    pub goal: Vector3<f64>,
    /// How far the goal marker moved from the demonstrations' (world, m): zero in the
    /// demonstrated context.
    pub shift: Vector3<f64>,
    /// How far the object the task moves (the queen, the sugar) moved from where the
    /// demonstrations found it (world, m): the goal's shift where the object follows the goal,
    /// none where it stays (a cube on the table brought to a marker).
    pub object_shift: Vector3<f64>,
}

impl Context {
    /// "demonstrated" (the demonstrations' layout) and the scenario's named contexts: what the
    /// task's context varies set to each one's value (the goal moved, joints turned).
    pub fn named(scenario: &crate::scenario::Scenario, base: &SceneLayout, arm: &Arm) -> Vec<Self> {
        let mut out = vec![Self::new(DEMONSTRATED, base.clone(), base, arm)];
        for c in &scenario.contexts {
            let layout = base.with_context_coords(c.coords());
            out.push(Self::new(c.name.clone(), layout, base, arm));
        }
        out
    }

    /// A context from a layout, computing its goal marker and how far it moved from the
    /// goal of `demonstrated`, the layout the demonstrations were given in.
    pub fn new(
        name: impl Into<String>,
        layout: SceneLayout,
        demonstrated: &SceneLayout,
        arm: &Arm,
    ) -> Self {
        let goal = layout.goal_marker(arm);
        let object = layout.task_object();
        Self {
            name: name.into(),
            shift: goal - demonstrated.goal_marker(arm),
            object_shift: layout.object_center(object) - demonstrated.object_center(object),
            layout,
            goal,
        }
    }
}

/// One reproduction: the trajectories, their cost and what went wrong.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// Context name.
    pub context: String,
    /// Method.
    pub method: Method,
    /// Goal marker (world, m).
    pub goal: Vector3<f64>,
    /// Times (as the desired trajectory).
    pub times: Vec<f64>,
    /// theta'(t) (rad, or m for a prismatic joint).
    pub theta: Vec<DVector<f64>>,
    /// x'(t) = f(theta'(t)) relative to the goal (m).
    pub x: Vec<Vector3<f64>>,
    /// H(t), eq. 2.
    pub cost: Vec<f64>,
    /// Mean of H(t).
    pub mean_cost: f64,
    /// Mean of H(t) with W_theta(t) transferred to the context ([`super::transferred_weights`]),
    /// when the solver's `joint_weights` are transferred (for every method): the cost the
    /// collision-aware method then minimises.
    pub mean_cost_transferred: Option<f64>,
    /// |x'(T) - x_d(T)|: how far the point the method steers ends from where the task wants it
    /// relative to the goal (m): the hand point's, or for [`Method::Avoid`] after a grasp the held
    /// object's centre's ([`super::HeldPoint`]).
    pub final_error: f64,
    /// Joint-steps at a position limit (a joint clamped at one step counts once).
    pub saturations: usize,
    /// Joint-steps held at the joint's speed limit (URDF `velocity`).
    pub velocity_saturations: usize,
    /// Steps with at least one collision.
    pub collision_steps: usize,
    /// Every collision found.
    pub collisions: Vec<Collision>,
    /// x_d(t) placed at the goal (world, m): the dashed path of Fig. 8.
    pub desired_hand_world: Vec<Vector3<f64>>,
    /// f(theta_d(t)) (world, m): the dotted path of Fig. 8.
    pub desired_joints_hand_world: Vec<Vector3<f64>>,
    /// x'(t) in the world frame (m).
    pub hand_world: Vec<Vector3<f64>>,
    /// The context's layout.
    pub layout: SceneLayout,
}

/// The metric of imitation H at one time (paper eq. 2):
/// `(theta - theta_d)^T W_theta (theta - theta_d) + (x - x_d)^T W_x (x - x_d)`.
pub fn cost(theta: &DVector<f64>, x: &Vector3<f64>, d: &Desired, k: usize) -> f64 {
    crate::with_dofs!(theta.len(), N => fixed_cost::<N>(&fixed(theta), x, d, k))
}

/// [`cost`] for a kernel over N joints.
fn fixed_cost<const N: usize>(
    theta: &SVector<f64, N>,
    x: &Vector3<f64>,
    d: &Desired,
    k: usize,
) -> f64 {
    metric(
        &(theta - fixed::<N>(&d.theta[k])),
        &(x - d.x[k]),
        &fixed_matrix(&d.w_theta[k]),
        &d.w_x[k],
    )
}

/// Eq. 2 from the deviations: `dt^T W_theta dt + dx^T W_x dx`.
fn metric<const N: usize>(
    dt: &SVector<f64, N>,
    dx: &Vector3<f64>,
    wt: &SMatrix<f64, N, N>,
    wx: &Matrix3<f64>,
) -> f64 {
    (dt.transpose() * wt * dt)[0] + (dx.transpose() * wx * dx)[0]
}

/// Minimises the quadratic of eq. 4 over the step q,
/// `(q - c1)^T Wt (q - c1) + (J q - c2)^T Wx (J q - c2)`, whose unconstrained minimum is eq. 5,
/// `q = (Wt + J^T Wx J)^-1 (Wt c1 + J^T Wx c2)`, with each component of q kept inside `bounds`
/// (the joint limits and the speed limit, relative to the point of linearisation; every bound
/// contains 0): the exact minimum over the box ([`crate::qp::box_qp`]). Returns the step and
/// which components end held at a bound.
fn lagrange_step<const N: usize>(
    j: &SMatrix<f64, 3, N>,
    wt: &SMatrix<f64, N, N>,
    wx: &Matrix3<f64>,
    c1: &SVector<f64, N>,
    c2: &Vector3<f64>,
    bounds: &[[f64; 2]; N],
) -> (SVector<f64, N>, [bool; N]) {
    let (a, b) = eq4_quadratic(j, wt, wx, c1, c2);
    crate::qp::box_qp(&a, &b, bounds)
}

/// Eq. 4 as `q^T A q / 2 - b^T q` (up to a constant): `A = Wt + J^T Wx J`,
/// `b = Wt c1 + J^T Wx c2` (the factor 2 of both terms dropped).
fn eq4_quadratic<const N: usize>(
    j: &SMatrix<f64, 3, N>,
    wt: &SMatrix<f64, N, N>,
    wx: &Matrix3<f64>,
    c1: &SVector<f64, N>,
    c2: &Vector3<f64>,
) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
    (
        wt + j.transpose() * wx * j,
        wt * c1 + j.transpose() * wx * c2,
    )
}

/// How the collision-aware reproduction keeps the arm clear of obstacles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClearanceParams {
    /// Pairs closer than this are constrained (the damper's influence distance, m).
    pub margin_m: f64,
    /// The gap the damper holds (its safety distance, m): a pair at distance d may close by
    /// at most `DAMPING * (d - clearance_m)` in one step, and one inside it must open by that.
    pub clearance_m: f64,
}

impl Default for ClearanceParams {
    fn default() -> Self {
        Self {
            margin_m: 0.02,
            clearance_m: 0.002,
        }
    }
}

/// The share of the gap above the safety distance one step may close (the damper's xi per
/// step): the gap shrinks at most geometrically and, to first order, never below it.
const DAMPING: f64 = 0.5;

/// How each time step of a reproduction minimises its metric H(t).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StepSolver {
    /// The paper's: one locally linear step of eq. 5 from the previous posture (J there).
    SingleStep,
    /// Eq. 5 re-linearised at the current estimate (Gauss-Newton) with a backtracking line
    /// search on the true H(t), inside the same joint and speed limits, until H(t) stops falling:
    /// the constrained minimum of H(t) near the previous posture.
    #[default]
    GaussNewton,
}

/// Settings of the per-step minimisation of a reproduction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverParams {
    /// The method.
    pub solver: StepSolver,
    /// Most Gauss-Newton iterations per time step (ignored by the single step).
    pub max_iterations: usize,
    /// The clearance constraints of [`Method::Avoid`] (ignored by the others).
    pub clearance: ClearanceParams,
    /// The joint-angle weights [`Method::Avoid`] minimises with in a context whose goal moved
    /// (the others, the paper's metric among them, keep the demonstrated ones). H is reported
    /// with the demonstrated weights for every method.
    pub joint_weights: super::JointWeights,
}

impl Default for SolverParams {
    fn default() -> Self {
        Self {
            solver: StepSolver::GaussNewton,
            max_iterations: 20,
            clearance: ClearanceParams::default(),
            joint_weights: super::JointWeights::Demonstrated,
        }
    }
}

/// The hand relative to the goal at a posture, and its position Jacobian there.
type Hand<const N: usize> = (Vector3<f64>, SMatrix<f64, 3, N>);

/// One time step's problem: reach the minimum of
/// `H(theta) = (theta - theta_d)^T Wt (theta - theta_d) + (x(theta) - x_d)^T Wx (x(theta) - x_d)`
/// (eq. 2, x relative to the goal) over theta in the box `lo..hi` (absolute joint angles).
struct StepProblem<'a, const N: usize> {
    arm: &'a Arm,
    /// The chain whose tip is the point x: the arm's (the hand point), or after the grasp,
    /// for [`Method::Avoid`], the held object's ([`super::HeldPoint`]).
    chain: &'a crate::robot::Chain,
    goal: &'a Vector3<f64>,
    theta_d: SVector<f64, N>,
    x_d: Vector3<f64>,
    wt: SMatrix<f64, N, N>,
    wx: Matrix3<f64>,
    box_: [[f64; 2]; N],
    /// The clearance constraints on absolute joint angles, `g^T theta >= h` (none for the
    /// collision-unaware methods).
    halfspaces: Vec<crate::qp::HalfSpace<N>>,
}

impl<'a, const N: usize> StepProblem<'a, N> {
    /// Time `k` of `desired` minimised with joint weights `wt` over the whole joint box: no
    /// speed limit, no clearance (the task as the metric wants it at that time, not a path).
    fn over_limits(
        arm: &'a Arm,
        goal: &'a Vector3<f64>,
        desired: &Desired,
        k: usize,
        wt: SMatrix<f64, N, N>,
    ) -> Self {
        let limits = arm.chain.limits();
        Self {
            arm,
            chain: &arm.chain,
            goal,
            theta_d: fixed(&desired.theta[k]),
            x_d: desired.x[k],
            wt,
            wx: desired.w_x[k],
            box_: std::array::from_fn(|i| limits[i]),
            halfspaces: Vec::new(),
        }
    }

    /// Whether `theta` satisfies every clearance constraint (to the QP solver's accuracy).
    fn clear(&self, theta: &SVector<f64, N>) -> bool {
        self.halfspaces
            .iter()
            .all(|h| h.normal.dot(theta) >= h.offset - 1e-7)
    }

    /// The point x (the chain's tip) relative to the goal at `theta`, and the position
    /// Jacobian there.
    fn hand(&self, theta: &SVector<f64, N>) -> Hand<N> {
        let (p, j) = self.chain.position_jacobian_fixed(theta.as_slice());
        (self.arm.to_world(&p) - self.goal, j)
    }

    /// H at `theta` (the tests' measure of a solution).
    #[cfg(test)]
    fn cost(&self, theta: &SVector<f64, N>) -> f64 {
        let x = self.arm.to_world(&self.chain.position(theta.as_slice())) - self.goal;
        self.cost_with(theta, &x)
    }

    /// H at `theta` with the hand `x` there (relative to the goal).
    fn cost_with(&self, theta: &SVector<f64, N>, x: &Vector3<f64>) -> f64 {
        metric(&(theta - self.theta_d), &(x - self.x_d), &self.wt, &self.wx)
    }

    /// One linearised step from `theta` (eq. 5 with J at `theta`, inside the box), the hand and
    /// its Jacobian there `at` ([`Self::hand`]): the step and the components held at a bound.
    fn linear_step(&self, theta: &SVector<f64, N>, at: &Hand<N>) -> (SVector<f64, N>, [bool; N]) {
        let (x, j) = *at;
        let bounds = std::array::from_fn(|i| {
            [
                (self.box_[i][0] - theta[i]).min(0.0),
                (self.box_[i][1] - theta[i]).max(0.0),
            ]
        });
        if self.halfspaces.is_empty() {
            return lagrange_step(
                &j,
                &self.wt,
                &self.wx,
                &(self.theta_d - theta),
                &(self.x_d - x),
                &bounds,
            );
        }
        let (a, b) = eq4_quadratic(
            &j,
            &self.wt,
            &self.wx,
            &(self.theta_d - theta),
            &(self.x_d - x),
        );
        // The constraints on the step s from theta: g^T s >= h - g^T theta.
        let on_step: Vec<_> = self
            .halfspaces
            .iter()
            .map(|h| crate::qp::HalfSpace {
                normal: h.normal,
                offset: h.offset - h.normal.dot(theta),
            })
            .collect();
        match crate::qp::halfspace_qp(&a, &b, &bounds, &on_step) {
            Ok((q, _)) => (q, [false; N]),
            // No step inside the speed limits opens the gap as fast as the damper asks: hold
            // still rather than close it (s = 0 is then feasible when theta is clear).
            Err(_) => (SVector::zeros(), [false; N]),
        }
    }

    /// The minimum from `start` (inside the box) by `params`.
    fn solve(&self, start: SVector<f64, N>, params: &SolverParams) -> SVector<f64, N> {
        let at = self.hand(&start);
        let (mut step, _) = self.linear_step(&start, &at);
        if params.solver == StepSolver::SingleStep {
            return start + step;
        }
        let (mut theta, mut h) = (start, self.cost_with(&start, &at.0));
        for _ in 0..params.max_iterations.max(1) {
            // Backtracking: the step minimises a convex model whose gradient at 0 is H's, so it
            // is a descent direction; halve it until H falls. The clearance constraints are
            // linear, so every point between two clear postures is clear; from a posture that
            // is not (a pair already inside the safety distance), any clear candidate is taken.
            // Each candidate's hand comes with its Jacobian, the next step's linearisation
            // should it be taken (the first usually is).
            let restoring = !self.clear(&theta);
            let mut alpha = 1.0;
            let mut accepted = None;
            for _ in 0..30 {
                let candidate = theta + step * alpha;
                let at = self.hand(&candidate);
                let hc = self.cost_with(&candidate, &at.0);
                if (hc < h || restoring) && self.clear(&candidate) {
                    accepted = Some((candidate, hc, at));
                    break;
                }
                alpha *= 0.5;
            }
            let Some((next, hn, at)) = accepted else {
                break;
            };
            let moved = (next - theta).amax();
            let fell = h - hn;
            theta = next;
            h = hn;
            if moved < 1e-10 || fell <= 1e-14 * h.max(1e-300) {
                break;
            }
            step = self.linear_step(&theta, &at).0;
        }
        theta
    }
}

/// The collision-aware step's safeguard against its own linearisation: the constraints hold
/// to first order, but a long step turns a link through a curve the tangent does not see. The
/// step from `prev` (its near pairs `at_prev`) towards `next` is kept whole when the true
/// smallest clearance there (over the near pairs `near` finds, which include every pair within
/// the margin) stays at least half the safety distance, or no lower than at `prev` if that was
/// already closer; else it is halved until it does (at most 6 times), or not taken. Returns the
/// posture and its near pairs.
fn clear_step<const N: usize>(
    prev: SVector<f64, N>,
    next: SVector<f64, N>,
    at_prev: Vec<super::Clearance>,
    near: &dyn Fn(&SVector<f64, N>) -> Vec<super::Clearance>,
    clearance_m: f64,
) -> (SVector<f64, N>, Vec<super::Clearance>) {
    let nearest =
        |c: &[super::Clearance]| c.iter().map(|c| c.distance).fold(f64::INFINITY, f64::min);
    let floor = (0.5 * clearance_m).min(nearest(&at_prev));
    let mut alpha = 1.0;
    for _ in 0..7 {
        let candidate = prev + (next - prev) * alpha;
        let at = near(&candidate);
        if nearest(&at) >= floor {
            return (candidate, at);
        }
        alpha *= 0.5;
    }
    (prev, at_prev)
}

/// The bounds of one step from `theta`: inside the joint limits and no faster than the joints'
/// speed limits over `step_s` seconds.
fn step_bounds<const N: usize>(
    theta: &SVector<f64, N>,
    limits: &[[f64; 2]],
    max_step: &SVector<f64, N>,
) -> [[f64; 2]; N] {
    std::array::from_fn(|i| {
        [
            (limits[i][0] - theta[i]).max(-max_step[i]).min(0.0),
            (limits[i][1] - theta[i]).min(max_step[i]).max(0.0),
        ]
    })
}

/// Reproduces the task in `ctx` with `method` (paper section III-C): from theta_d(0) (clamped
/// into the limits), each step solves eq. 5 with J at the previous posture,
/// `c1 = theta_d(t) - theta(t-1)` and `c2 = x_d(t) - x(t-1)`, then
/// `theta(t) = theta(t-1) + theta_dot(t)`. The robot's body bounds every step: the joint limits,
/// and, when the desired trajectory has a duration, the joints' speed limits (a step of at most
/// `velocity * step_s`). [`Method::Avoid`] adds, at each step, one linear inequality per
/// arm-link / obstacle pair within `solver.clearance.margin_m` of each other at theta(t-1):
/// `grad d^T theta_dot >= -DAMPING (d - clearance_m)`, d the pair's distance and grad d its
/// gradient over the joints ([`CollisionChecker::clearances`]). Every step is checked for
/// collisions.
pub fn reproduce(
    arm: &Arm,
    desired: &Desired,
    ctx: &Context,
    method: Method,
    checker: &CollisionChecker,
    solver: &SolverParams,
) -> Reproduction {
    crate::with_dofs!(arm.dofs(), N => {
        reproduce_fixed::<N>(arm, desired, ctx, method, checker, solver)
    })
}

/// [`reproduce`] for a chain of N joints.
fn reproduce_fixed<const N: usize>(
    arm: &Arm,
    desired: &Desired,
    ctx: &Context,
    method: Method,
    checker: &CollisionChecker,
    solver: &SolverParams,
) -> Reproduction {
    let chain = &arm.chain;
    let limits = chain.limits();
    let clamp = |q: SVector<f64, N>| chain.clamp_to_limits(&q);
    let world = |q: &SVector<f64, N>| arm.hand_world(q.as_slice());
    let n = desired.len();
    let max_step = match desired.step_s() {
        Some(dt) => SVector::<f64, N>::from_fn(|i, _| chain.max_velocity()[i] * dt),
        None => SVector::repeat(f64::INFINITY),
    };
    let mut theta: Vec<SVector<f64, N>> = Vec::with_capacity(n);
    let (mut saturations, mut velocity_saturations) = (0, 0);
    let theta_d0 = fixed::<N>(&desired.theta[0]);
    let start = clamp(theta_d0);
    saturations += (0..N).filter(|&i| start[i] != theta_d0[i]).count();
    theta.push(start);
    // The link poses of the context's layout, for the clearance queries and the collision check.
    let poser = ctx.layout.poser(arm);
    let mut guard = (method == Method::Avoid).then_some(ClearanceGuard {
        poser: &poser,
        checker,
        params: &solver.clearance,
        max_step,
        near: None,
    });
    let transferred = (solver.joint_weights == super::JointWeights::Transferred).then(|| {
        let optima = desired.optima_at(arm, &(ctx.goal - ctx.shift));
        super::transferred_weights(desired, chain, &optima, &ctx.shift, &ctx.object_shift)
    });
    let w_theta = match (method, &transferred) {
        (Method::Avoid, Some(w)) => w,
        _ => &desired.w_theta,
    };
    let held = (method == Method::Avoid)
        .then(|| {
            let optima = desired.optima_at(arm, &(ctx.goal - ctx.shift));
            super::HeldPoint::new(arm, desired, &optima)
        })
        .flatten();
    let steps = Steps {
        arm,
        desired,
        w_theta,
        held: held.as_ref(),
        ctx,
        method,
        solver,
        max_step,
    };
    for k in 1..n {
        let prev = theta[k - 1];
        let next = steps.next(k, prev, &mut guard);
        let (at_limit, at_speed) = held_joints(&prev, &next, limits, &max_step);
        saturations += at_limit;
        velocity_saturations += at_speed;
        theta.push(next);
    }
    let hand_world: Vec<Vector3<f64>> = theta.iter().map(world).collect();
    let x: Vec<Vector3<f64>> = hand_world.iter().map(|h| h - ctx.goal).collect();
    let cost: Vec<f64> = (0..n)
        .map(|k| fixed_cost(&theta[k], &x[k], desired, k))
        .collect();
    let mean_cost_transferred = transferred.map(|w| {
        let h = |k: usize| {
            metric(
                &(theta[k] - fixed::<N>(&desired.theta[k])),
                &(x[k] - desired.x[k]),
                &fixed_matrix(&w[k]),
                &desired.w_x[k],
            )
        };
        (0..n).map(h).sum::<f64>() / n as f64
    });
    // The final error of the point the method steered: the held object's, after a grasp.
    let last = n - 1;
    let (chain, x_d) = super::HeldPoint::steered(held.as_ref(), arm, desired, last);
    let final_error =
        (arm.to_world(&chain.position(theta[last].as_slice())) - ctx.goal - x_d).norm();
    let (collisions, collision_steps) = check_collisions(checker, &poser, &theta);
    Reproduction {
        context: ctx.name.clone(),
        method,
        goal: ctx.goal,
        times: desired.times.clone(),
        mean_cost: cost.iter().sum::<f64>() / n as f64,
        mean_cost_transferred,
        final_error,
        cost,
        desired_hand_world: desired.x.iter().map(|x| x + ctx.goal).collect(),
        desired_joints_hand_world: desired
            .theta
            .iter()
            .map(|q| world(&clamp(fixed(q))))
            .collect(),
        theta: theta.iter().map(dynamic).collect(),
        x,
        saturations,
        velocity_saturations,
        collision_steps,
        collisions,
        hand_world,
        layout: ctx.layout.clone(),
    }
}

/// Most Gauss-Newton iterations of [`demonstrated_optima`], each from theta_d(t) rather than
/// from the previous time's posture.
const OPTIMUM_ITERATIONS: usize = 100;

/// theta*(t) ([`super::Optima`]): at every time the minimum of H(t) in the demonstrated context
/// (goal marker `goal`, world, m) that Gauss-Newton reaches from theta_d(t) (clamped into the
/// limits) inside the joint limits, with the demonstrated weights and no speed limit or
/// clearance (the task as the metric wants it, not a path).
pub(super) fn demonstrated_optima(
    arm: &Arm,
    desired: &Desired,
    goal: &Vector3<f64>,
) -> Vec<DVector<f64>> {
    let params = SolverParams {
        solver: StepSolver::GaussNewton,
        max_iterations: OPTIMUM_ITERATIONS,
        ..SolverParams::default()
    };
    crate::with_dofs!(arm.dofs(), N => {
        (0..desired.len())
            .map(|k| {
                let wt = fixed_matrix::<N>(&desired.w_theta[k]);
                let problem = StepProblem::over_limits(arm, goal, desired, k, wt);
                let start = arm.chain.clamp_to_limits(&fixed::<N>(&desired.theta[k]));
                dynamic(&problem.solve(start, &params))
            })
            .collect()
    })
}

/// What every time step of one reproduction shares.
struct Steps<'a, const N: usize> {
    arm: &'a Arm,
    desired: &'a Desired,
    /// The W_theta(t) the method minimises with (the desired one, or transferred to the context).
    w_theta: &'a [DMatrix<f64>],
    /// The point [`Method::Avoid`] steers after the grasp (`None` for the other methods, or
    /// without a grasp).
    held: Option<&'a super::HeldPoint>,
    ctx: &'a Context,
    method: Method,
    solver: &'a SolverParams,
    /// The largest step of each joint (its speed limit times the time step).
    max_step: SVector<f64, N>,
}

impl<const N: usize> Steps<'_, N> {
    /// Time step `k`'s posture from `prev`: the method's constrained minimum inside the joint
    /// and speed limits (and, for [`Method::Avoid`], the clearance constraints of `guard`), or
    /// for [`Method::Joints`] theta_d(t) clamped to them.
    fn next(
        &self,
        k: usize,
        prev: SVector<f64, N>,
        guard: &mut Option<ClearanceGuard<N>>,
    ) -> SVector<f64, N> {
        let (desired, method) = (self.desired, self.method);
        let bounds = step_bounds(&prev, self.arm.chain.limits(), &self.max_step);
        let theta_d = fixed::<N>(&desired.theta[k]);
        if method == Method::Joints {
            let want = theta_d - prev;
            return prev
                + SVector::<f64, N>::from_fn(|i, _| want[i].clamp(bounds[i][0], bounds[i][1]));
        }
        let (wt, wx) = match method {
            Method::Hand => (SMatrix::<f64, N, N>::identity() * 1e-6, Matrix3::identity()),
            _ => (fixed_matrix(&self.w_theta[k]), desired.w_x[k]),
        };
        let (chain, x_d) = super::HeldPoint::steered(self.held, self.arm, desired, k);
        let problem = StepProblem {
            arm: self.arm,
            chain,
            goal: &self.ctx.goal,
            theta_d,
            x_d,
            wt,
            wx,
            box_: std::array::from_fn(|i| [prev[i] + bounds[i][0], prev[i] + bounds[i][1]]),
            halfspaces: guard
                .as_mut()
                .map_or_else(Vec::new, |g| g.halfspaces(&prev)),
        };
        let next = problem.solve(prev, self.solver);
        match guard.as_mut() {
            Some(g) => g.accept(prev, next),
            None => next,
        }
    }
}

/// Every collision of the arm along `theta` (link poses by `poser`, the context's layout), and
/// the number of steps with one.
fn check_collisions<const N: usize>(
    checker: &CollisionChecker,
    poser: &crate::scene::Poser,
    theta: &[SVector<f64, N>],
) -> (Vec<super::Collision>, usize) {
    let mut collisions = Vec::new();
    let mut collision_steps = 0;
    for (k, q) in theta.iter().enumerate() {
        let poses = poser.link_poses(q.as_slice());
        let c = checker.check(k, &poses);
        collision_steps += usize::from(!c.is_empty());
        collisions.extend(c);
    }
    (collisions, collision_steps)
}

/// How many joints a step from `prev` to `next` leaves at a position limit, and how many (of
/// the others) it moves at their speed limit.
fn held_joints<const N: usize>(
    prev: &SVector<f64, N>,
    next: &SVector<f64, N>,
    limits: &[[f64; 2]],
    max_step: &SVector<f64, N>,
) -> (usize, usize) {
    let (mut at_limit, mut at_speed) = (0, 0);
    for i in 0..N {
        if (next[i] - limits[i][0]).abs() < 1e-12 || (next[i] - limits[i][1]).abs() < 1e-12 {
            at_limit += 1;
        } else if (next[i] - prev[i]).abs() >= max_step[i] * (1.0 - 1e-12) {
            at_speed += 1;
        }
    }
    (at_limit, at_speed)
}

/// The collision-aware method's side of a reproduction: the pairs near the current posture
/// (those a step at the speed limit could bring within the margin), carried from one step to
/// the next, their velocity-damper half-spaces, and the safeguard on each step.
struct ClearanceGuard<'a, const N: usize> {
    /// The link poses of the context's layout.
    poser: &'a crate::scene::Poser<'a>,
    checker: &'a CollisionChecker,
    params: &'a ClearanceParams,
    max_step: SVector<f64, N>,
    /// The near pairs at the posture the next step starts from, once known.
    near: Option<Vec<super::Clearance>>,
}

impl<const N: usize> ClearanceGuard<'_, N> {
    /// The near pairs at posture `q`.
    fn near_at(&self, q: &SVector<f64, N>) -> Vec<super::Clearance> {
        let poses = self.poser.link_poses(q.as_slice());
        self.checker
            .clearances(&poses, self.params.margin_m, self.max_step.as_slice())
    }

    /// The damper on a step from `prev`, on absolute joint angles:
    /// `grad_d^T theta >= grad_d^T prev - DAMPING (d - clearance_m)` for each near pair.
    fn halfspaces(&mut self, prev: &SVector<f64, N>) -> Vec<crate::qp::HalfSpace<N>> {
        if self.near.is_none() {
            self.near = Some(self.near_at(prev));
        }
        let clearance = self.params.clearance_m;
        self.near
            .iter()
            .flatten()
            .map(|c| {
                let normal = fixed::<N>(&c.gradient);
                crate::qp::HalfSpace {
                    normal,
                    offset: normal.dot(prev) - DAMPING * (c.distance - clearance),
                }
            })
            .collect()
    }

    /// The step from `prev` towards `next` that the safeguard accepts ([`clear_step`]); its
    /// near pairs become the next step's.
    fn accept(&mut self, prev: SVector<f64, N>, next: SVector<f64, N>) -> SVector<f64, N> {
        let at_prev = match self.near.take() {
            Some(n) => n,
            None => self.near_at(&prev),
        };
        let (q, at_q) = clear_step(
            prev,
            next,
            at_prev,
            &|q| self.near_at(q),
            self.params.clearance_m,
        );
        self.near = Some(at_q);
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[allow(unused_imports)]
    use nalgebra::{DMatrix, DVector, Matrix3x4, Matrix4, Vector4};

    /// A deterministic number stream in [-0.5, 0.5) (a 64-bit LCG).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    fn random_spd<const N: usize>(seed: u64) -> SMatrix<f64, N, N> {
        let mut r = uniform(seed);
        let m = SMatrix::<f64, N, N>::from_fn(|_, _| r());
        m * m.transpose() + SMatrix::<f64, N, N>::identity() * 0.1
    }

    /// Eq. 5 is the closed-form minimum of eq. 4, the stationary point: perturbing it in any
    /// joint raises the cost.
    fn check_lagrange_step<const N: usize>(seed: u64) {
        let wt = random_spd::<N>(seed);
        let wx = Matrix3::new(2.0, 0.3, 0.0, 0.3, 1.0, 0.1, 0.0, 0.1, 3.0);
        let mut r = uniform(seed + 1);
        let j = SMatrix::<f64, 3, N>::from_fn(|_, _| 0.4 * r());
        let c1 = SVector::<f64, N>::from_fn(|_, _| 0.2 * r());
        let c2 = Vector3::new(0.01, 0.02, -0.03);
        let bounds = [[-10.0, 10.0]; N];
        let (q, fixed) = lagrange_step(&j, &wt, &wx, &c1, &c2, &bounds);
        assert_eq!(fixed, [false; N]);
        let h = |q: &SVector<f64, N>| {
            ((q - c1).transpose() * wt * (q - c1))[0]
                + ((j * q - c2).transpose() * wx * (j * q - c2))[0]
        };
        let want = (wt + j.transpose() * wx * j).try_inverse().unwrap()
            * (wt * c1 + j.transpose() * wx * c2);
        assert!((q - want).norm() < 1e-12, "N = {N}: {q} vs {want}");
        for i in 0..N {
            let mut e = SVector::<f64, N>::zeros();
            e[i] = 1e-4;
            assert!(h(&(q + e)) > h(&q) && h(&(q - e)) > h(&q));
        }
    }

    #[test]
    fn lagrange_step_minimises_the_quadratic() {
        // The HOAP-2's arm size, the Panda's, and the largest a chain may have.
        for seed in 1..20 {
            check_lagrange_step::<4>(seed);
            check_lagrange_step::<7>(seed);
            check_lagrange_step::<{ crate::robot::MAX_DOFS }>(seed);
        }
    }

    #[test]
    fn saturated_joint_is_held_at_its_limit_and_the_rest_re_solved() {
        let wt = Matrix4::identity();
        let wx = Matrix3::zeros();
        let j = nalgebra::Matrix3x4::zeros();
        let c1 = Vector4::new(0.5, 0.1, -0.2, 0.0);
        let bounds = [[-1.0, 0.2], [-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0]];
        let (q, fixed) = lagrange_step(&j, &wt, &wx, &c1, &Vector3::zeros(), &bounds);
        assert_eq!(fixed, [true, false, false, false]);
        assert!((q[0] - 0.2).abs() < 1e-15);
        assert!((q[1] - 0.1).abs() < 1e-12 && (q[2] + 0.2).abs() < 1e-12);
    }

    #[test]
    fn speed_bound_holds_the_step_and_the_rest_re_solved() {
        // Wt = I, Wx = 0: the unconstrained step is c1. Joint 2 may move only 0.05 this step;
        // with a coupled Wt the others re-solve the reduced system exactly.
        let mut wt = Matrix4::identity();
        wt[(0, 1)] = 0.5;
        wt[(1, 0)] = 0.5;
        let j = nalgebra::Matrix3x4::zeros();
        let c1 = Vector4::new(0.1, 0.3, -0.2, 0.0);
        let bounds = step_bounds(
            &Vector4::zeros(),
            &[[-1.0, 1.0]; 4],
            &Vector4::new(1.0, 0.05, 1.0, 1.0),
        );
        assert_eq!(bounds[1], [-0.05, 0.05]);
        let (q, fixed) = lagrange_step(&j, &wt, &Matrix3::zeros(), &c1, &Vector3::zeros(), &bounds);
        assert_eq!(fixed, [false, true, false, false]);
        assert!((q[1] - 0.05).abs() < 1e-15);
        // Row 0 of Wt (q - c1) = 0 with q1 fixed: q0 + 0.5 q1 = c1_0 + 0.5 c1_1.
        assert!((q[0] - (0.1 + 0.5 * 0.3 - 0.5 * 0.05)).abs() < 1e-12);
        assert!((q[2] + 0.2).abs() < 1e-12 && q[3].abs() < 1e-12);
    }

    #[test]
    fn step_bounds_take_the_tighter_of_limit_and_speed() {
        let b = step_bounds(
            &Vector4::new(0.95, -0.95, 0.0, 1.0),
            &[[-1.0, 1.0]; 4],
            &Vector4::repeat(0.1),
        );
        assert!((b[0][0] + 0.1).abs() < 1e-15 && (b[0][1] - 0.05).abs() < 1e-12);
        assert!((b[1][0] + 0.05).abs() < 1e-12 && (b[1][1] - 0.1).abs() < 1e-15);
        assert_eq!(b[2], [-0.1, 0.1]);
        assert_eq!(b[3], [-0.1, 0.0]);
    }

    #[test]
    fn identity_weights_reduce_to_a_known_blend() {
        // Wt = a I, Wx = b I, J = [I3 | 0]: q_i = (a c1_i + b c2_i) / (a + b) for i < 3.
        let (a, b) = (2.0, 6.0);
        let mut j = nalgebra::Matrix3x4::zeros();
        j[(0, 0)] = 1.0;
        j[(1, 1)] = 1.0;
        j[(2, 2)] = 1.0;
        let c1 = Vector4::new(1.0, 2.0, 3.0, 4.0);
        let c2 = Vector3::new(-1.0, 0.0, 1.0);
        let (q, _) = lagrange_step(
            &j,
            &(Matrix4::identity() * a),
            &(Matrix3::identity() * b),
            &c1,
            &c2,
            &[[-9.0, 9.0]; 4],
        );
        for i in 0..3 {
            assert!((q[i] - (a * c1[i] + b * c2[i]) / (a + b)).abs() < 1e-12);
        }
        assert!((q[3] - 4.0).abs() < 1e-12);
    }

    fn hoap2_arm() -> Arm {
        crate::reproduce::chess_scene().0
    }

    #[test]
    fn gauss_newton_reaches_the_constrained_minimum_of_h() {
        // A far target: the single step of eq. 5 is a poor linearisation there. At the
        // Gauss-Newton answer the finite-difference gradient of the true H(t) vanishes along
        // every free joint and points out of the box along every held one (the KKT conditions),
        // and H is below the single step's and below theta_d's.
        let arm = hoap2_arm();
        let chain = &arm.chain;
        let goal = Vector3::new(0.17, -0.10, 0.30);
        let prev = Vector4::new(0.9, -0.4, 0.1, -1.2);
        let wt = random_spd::<4>(3) * 2.0;
        let wx = Matrix3::from_diagonal(&Vector3::new(4000.0, 2500.0, 6000.0));
        for max_step in [0.35f64, 0.05] {
            let problem = StepProblem {
                arm: &arm,
                chain: &arm.chain,
                goal: &goal,
                theta_d: Vector4::new(0.7, -0.3, 0.0, -1.0),
                x_d: Vector3::new(-0.02, 0.03, 0.04),
                wt,
                wx,
                box_: std::array::from_fn(|i| {
                    let [lo, hi] = chain.limits()[i];
                    [(prev[i] - max_step).max(lo), (prev[i] + max_step).min(hi)]
                }),
                halfspaces: Vec::new(),
            };
            let gn = problem.solve(prev, &SolverParams::default());
            let single = problem.solve(
                prev,
                &SolverParams {
                    solver: StepSolver::SingleStep,
                    max_iterations: 1,
                    ..SolverParams::default()
                },
            );
            // With the tight speed limit the answer is a corner of the box for both.
            assert!(problem.cost(&gn) <= problem.cost(&single));
            if max_step > 0.1 {
                assert!(problem.cost(&gn) < problem.cost(&single) - 1e-9);
            }
            let at_theta_d = Vector4::from_fn(|i, _| {
                problem.theta_d[i].clamp(problem.box_[i][0], problem.box_[i][1])
            });
            assert!(problem.cost(&gn) <= problem.cost(&at_theta_d));
            let h = 1e-6;
            for i in 0..4 {
                let mut e = Vector4::zeros();
                e[i] = h;
                let g = (problem.cost(&(gn + e)) - problem.cost(&(gn - e))) / (2.0 * h);
                let [lo, hi] = problem.box_[i];
                if (gn[i] - lo).abs() < 1e-12 {
                    assert!(g >= -1e-5, "joint {i} held low, gradient {g}");
                } else if (gn[i] - hi).abs() < 1e-12 {
                    assert!(g <= 1e-5, "joint {i} held high, gradient {g}");
                } else {
                    assert!(
                        g.abs() < 1e-4 * (1.0 + problem.cost(&gn)),
                        "joint {i}: gradient {g}"
                    );
                }
            }
        }
    }

    /// A still arm whose two models disagree: theta_d's hand `offset` (m) from x_d, held there
    /// for 30 steps over 3 s.
    fn disagreeing(arm: &Arm, layout: &SceneLayout, offset: Vector3<f64>) -> Desired {
        let chain = &arm.chain;
        let q0 = Vector4::new(0.9, -0.3, -0.2, -1.0);
        let hand = arm.to_world(&chain.position(q0.as_slice())) - layout.goal_marker(arm);
        let n = 30;
        Desired {
            times: (0..n).map(|k| k as f64 / (n - 1) as f64).collect(),
            theta: vec![dynamic(&q0); n],
            w_theta: vec![dynamic_matrix(&(random_spd::<4>(3) * 50.0)); n],
            x: vec![hand + offset; n],
            w_x: vec![Matrix3::identity() / 0.005f64.powi(2); n],
            duration_s: Some(3.0),
            grasp_at: None,
            held_offset_m: None,
            optima: None,
        }
    }

    #[test]
    fn the_demonstrated_optimum_minimises_h() {
        let (arm, layout) = crate::reproduce::chess_scene();
        let goal = layout.goal_marker(&arm);
        // Where the models agree, H = 0 at theta_d: the minimum itself.
        let agree = disagreeing(&arm, &layout, Vector3::zeros());
        let optima = demonstrated_optima(&arm, &agree, &goal);
        assert!(
            (&optima[0] - &agree.theta[0]).amax() < 1e-9,
            "{}",
            optima[0]
        );
        // 20 mm apart: H's gradient vanishes at the optimum (central differences), which lies
        // inside the limits, below H at theta_d and with the hand between the two.
        let apart = disagreeing(&arm, &layout, Vector3::new(0.0, 0.02, 0.0));
        let q = fixed::<4>(&demonstrated_optima(&arm, &apart, &goal)[0]);
        let problem =
            StepProblem::over_limits(&arm, &goal, &apart, 0, fixed_matrix(&apart.w_theta[0]));
        let (h, h_d) = (problem.cost(&q), problem.cost(&fixed(&apart.theta[0])));
        assert!(h < 0.5 * h_d, "{h} vs {h_d}");
        for i in 0..4 {
            let e = Vector4::from_fn(|r, _| if r == i { 1e-6 } else { 0.0 });
            let gradient = (problem.cost(&(q + e)) - problem.cost(&(q - e))) / 2e-6;
            assert!(gradient.abs() < 1e-4 * h_d, "joint {i}: {gradient}");
        }
        let miss = (problem.hand(&q).0 - apart.x[0]).norm();
        assert!(miss > 1e-4 && miss < 0.02, "{miss}");
        // Stored for the demonstrated goal, it is used for it alone.
        let stored = apart.clone().with_optima(&arm, goal);
        assert!(matches!(
            stored.optima_at(&arm, &goal),
            std::borrow::Cow::Borrowed(_)
        ));
        let elsewhere = goal + Vector3::x() * 0.01;
        assert!(matches!(
            stored.optima_at(&arm, &elsewhere),
            std::borrow::Cow::Owned(_)
        ));
    }

    #[test]
    fn at_the_left_edge_the_transfer_carries_the_metric_s_posture() {
        // Chess seed 314265's last time step, as `imitate run` learnt it: the hand of theta_d
        // ends 29 mm from x_d (the two models are learnt apart), and in the context `left` (the
        // goal 50 mm to the robot's left) the shoulder's second joint meets its upper limit.
        // Carrying theta_d's hand, the minimum of H' over the whole joint box is 11 mm off the
        // moved x_d; carrying theta*'s, the metric's own posture, it is as near as where the
        // demonstrations were given.
        let (arm, layout) = crate::reproduce::chess_scene();
        let chain = &arm.chain;
        let sym = |u: [f64; 10]| {
            Matrix4::new(
                u[0], u[1], u[2], u[3], u[1], u[4], u[5], u[6], u[2], u[5], u[7], u[8], u[3], u[6],
                u[8], u[9],
            )
        };
        let desired = Desired {
            times: vec![1.0],
            theta: vec![dynamic(&Vector4::new(
                0.71651020,
                -0.23701353,
                -0.18014753,
                -0.75429463,
            ))],
            w_theta: vec![dynamic_matrix(&sym([
                612.63624, 72.784861, -69.355359, 451.99593, 80.650629, 75.324599, 81.548290,
                439.23366, 71.530676, 382.74289,
            ]))],
            x: vec![Vector3::new(-0.0050611247, -0.0010617723, 0.016023617)],
            w_x: vec![Matrix3::new(
                18928.959, -1170.8137, -1510.7393, -1170.8137, 30414.431, -598.62083, -1510.7393,
                -598.62083, 19502.106,
            )],
            duration_s: None,
            grasp_at: None,
            held_offset_m: None,
            optima: None,
        };
        let goal = layout.goal_marker(&arm);
        let left = Context::new("left", layout.with_goal([0.171, -0.05]), &layout, &arm);
        let limits = chain.limits();
        // The smallest H'(T) over the joint box (Gauss-Newton from 200 spread starts), and how
        // far its hand ends from the moved x_d(T).
        let nearest = |optima: &[DVector<f64>]| {
            let w = super::super::transferred_weights(
                &desired,
                chain,
                optima,
                &left.shift,
                &left.object_shift,
            );
            let problem =
                StepProblem::<4>::over_limits(&arm, &left.goal, &desired, 0, fixed_matrix(&w[0]));
            let params = SolverParams {
                max_iterations: 200,
                ..SolverParams::default()
            };
            use rand::RngExt;
            let mut rng = crate::seed::stream(7, "test", 0);
            let best = (0..200)
                .map(|_| {
                    let start =
                        Vector4::from_fn(|i, _| rng.random_range(limits[i][0]..limits[i][1]));
                    problem.solve(start, &params)
                })
                .min_by(|a, b| problem.cost(a).total_cmp(&problem.cost(b)))
                .unwrap();
            (problem.hand(&best).0 - desired.x[0]).norm()
        };
        let theta_d_hand = arm.to_world(&chain.position(desired.theta[0].as_slice())) - goal;
        assert!((theta_d_hand - desired.x[0]).norm() > 0.025);
        let here = demonstrated_optima(&arm, &desired, &goal);
        let miss_here =
            (arm.to_world(&chain.position(here[0].as_slice())) - goal - desired.x[0]).norm();
        let (carried_theta_d, carried_optimum) = (nearest(&desired.theta), nearest(&here));
        assert!(carried_theta_d > 0.01, "{carried_theta_d}");
        assert!(
            carried_optimum < miss_here + 0.001,
            "{carried_optimum} vs {miss_here} in the demonstrated context"
        );
    }

    #[test]
    fn avoid_slides_along_the_board_where_the_metric_goes_through_it() {
        // x_d(t) takes the hand 60 mm straight down from above the board, through it, with
        // W_x far above W_theta: the metric follows it into the board; the collision-aware
        // reproduction stops above it, colliding nowhere, and keeps the damper's clearance.
        let (arm, layout) = crate::reproduce::chess_scene();
        let chain = &arm.chain;
        let ctx = Context::new("test", layout.clone(), &layout, &arm);
        let checker = CollisionChecker::new(&arm, &layout);
        let q0 = Vector4::new(0.9, -0.3, -0.2, -1.0);
        let start = arm.to_world(&chain.position(q0.as_slice())) - ctx.goal;
        let n = 60;
        let desired = Desired {
            times: (0..n).map(|k| k as f64 / (n - 1) as f64).collect(),
            theta: vec![dynamic(&q0); n],
            w_theta: vec![DMatrix::identity(4, 4) * 1e-3; n],
            x: (0..n)
                .map(|k| start - Vector3::z() * (0.06 * k as f64 / (n - 1) as f64))
                .collect(),
            w_x: vec![Matrix3::identity() * 1e4; n],
            duration_s: Some(3.0),
            grasp_at: None,
            held_offset_m: None,
            optima: None,
        };
        let params = SolverParams::default();
        let metric = reproduce(&arm, &desired, &ctx, Method::Metric, &checker, &params);
        let avoid = reproduce(&arm, &desired, &ctx, Method::Avoid, &checker, &params);
        assert!(
            metric.collision_steps > 0,
            "the metric goes through the board"
        );
        assert_eq!(avoid.collision_steps, 0, "{:?}", avoid.collisions);
        let lowest = |r: &Reproduction| r.hand_world.iter().map(|h| h.z).fold(f64::MAX, f64::min);
        assert!(lowest(&avoid) > lowest(&metric) + 0.01);
        for q in &avoid.theta {
            let poses = layout.link_poses(&arm, q.as_slice());
            for c in checker.clearances(&poses, 0.02, &[0.0; 4]) {
                // The safeguard's floor: half the damper's safety distance.
                let floor = 0.5 * params.clearance.clearance_m;
                assert!(
                    c.distance >= floor,
                    "{} / {}: {}",
                    c.link,
                    c.other,
                    c.distance
                );
            }
        }
        // Where nothing is near, the two are the same reproduction.
        assert_eq!(avoid.theta[..5], metric.theta[..5]);
    }

    #[test]
    fn after_the_grasp_avoid_steers_the_held_object_where_the_metric_steers_the_hand() {
        // Desired trajectories that agree (theta_d's hand on x_d, so theta* = theta_d), the goal
        // moved 20 mm and the grasp half-way, the object held 15 mm from the hand point: the
        // paper's metric brings the hand point to the moved x_d(T) and ignores the grip; the
        // collision-aware method brings the object's centre, as the hand link's pose holds it,
        // to x_d(T) plus the offset theta_d's hand gave it, whatever the moved hand's turn.
        let (arm, layout) = crate::reproduce::chess_scene();
        let chain = &arm.chain;
        let q0 = Vector4::new(0.9, -0.3, -0.2, -1.0);
        let goal = layout.goal_marker(&arm);
        let hand = arm.to_world(&chain.position(q0.as_slice())) - goal;
        let n = 40;
        let grip = Vector3::new(0.036, 0.007, -0.010);
        let desired = Desired {
            times: (0..n).map(|k| k as f64 / (n - 1) as f64).collect(),
            theta: vec![dynamic(&q0); n],
            w_theta: vec![DMatrix::identity(4, 4) * 1e-2; n],
            x: vec![hand; n],
            w_x: vec![Matrix3::identity() * 1e4; n],
            duration_s: None,
            grasp_at: Some(0.5),
            held_offset_m: Some(grip),
            optima: None,
        }
        .with_optima(&arm, goal);
        let moved = Context::new("moved", layout.with_goal([0.181, -0.06]), &layout, &arm);
        let checker = CollisionChecker::new(&arm, &moved.layout);
        let params = SolverParams::default();
        let metric = reproduce(&arm, &desired, &moved, Method::Metric, &checker, &params);
        let avoid = reproduce(&arm, &desired, &moved, Method::Avoid, &checker, &params);
        // Where the physics world's gripper holds the object: the hand link's pose times the grip.
        let object = |q: &DVector<f64>| {
            let link = moved.layout.link_poses(&arm, q.as_slice())[arm.hand_link];
            (link * nalgebra::Point3::from(grip)).coords
        };
        let link0 = layout.link_poses(&arm, q0.as_slice())[arm.hand_link];
        let held_from_hand = (link0 * nalgebra::Point3::from(grip)).coords - (hand + goal);
        let want = moved.goal + hand + held_from_hand;
        let last = n - 1;
        let avoid_miss = (object(&avoid.theta[last]) - want).norm();
        let metric_miss = (object(&metric.theta[last]) - want).norm();
        assert!(avoid_miss < 5e-4, "{avoid_miss}");
        assert!((avoid.final_error - avoid_miss).abs() < 1e-9);
        assert!(
            metric_miss > avoid_miss + 1e-3,
            "{metric_miss} vs {avoid_miss}"
        );
        // The metric's hand point ends on x_d(T) and its final error is the hand's.
        assert!(metric.final_error < 5e-4, "{}", metric.final_error);
        // The paper's metric does not read the grip; the collision-aware method reads it from
        // the grasp on (t = 20/39, the first time at or after 0.5), not before.
        let no_grip = Desired {
            held_offset_m: None,
            ..desired.clone()
        };
        let bare = reproduce(&arm, &no_grip, &moved, Method::Metric, &checker, &params);
        assert_eq!(bare.theta, metric.theta);
        let bare = reproduce(&arm, &no_grip, &moved, Method::Avoid, &checker, &params);
        assert_eq!(bare.theta[..20], avoid.theta[..20]);
        assert_ne!(bare.theta[20], avoid.theta[20]);
    }
}
