//! The joint-angle weights carried to a context whose goal moved.
//!
//! The hand path is encoded relative to the goal, so placing x_d(t) at a moved goal carries it
//! over whole. The joint angles are absolute: theta_d(t) and W_theta(t) say how the arm was held
//! at the demonstrated goal, and to put the hand on the same path at a goal moved by `dg` the
//! joints must move by about `v(t)` with `J(theta*(t)) v(t) = dg`, a change the five
//! demonstrations, all given around one goal, could not show. theta*(t) is where the metric
//! holds the arm in the demonstrated context ([`super::Optima`]), not theta_d(t): the two models
//! are learnt apart and the hand of theta_d(t) may end centimetres from x_d(t), so carrying it
//! would relax W_theta along the change of the wrong hand, and the metric would have to make up
//! the difference along directions W_theta' does not relax (at the chess map's left edge, with
//! the shoulder at its limit, the hand then ended 11-14 mm off). [`transferred_weights`] adds that
//! uncertainty to the demonstrated covariance, `Sigma_theta'(t) = Sigma_theta(t) + v v^T` (the
//! goal's displacement propagated through the arm's kinematics), choosing the `v` the
//! demonstrations make likeliest: to first order the Sigma_theta-weighted least-norm solution
//! `v = Sigma J^T (J Sigma J^T)^-1 dg`, iterated to the exact one, then turned about the
//! reached hand point so that the hand keeps the orientation it had at theta* (the grip is
//! carried to the moved goal as a translation, see `keep_orientation`). Its inverse, by
//! Sherman-Morrison, `W' = W - (W v)(W v)^T / (1 + v^T W v)`, relaxes W_theta along `v` only:
//! the metric keeps the demonstrated posture in every other joint direction (the elbow's swivel,
//! say), and eq. 5 then trades the hand's reach against less than one unit of H
//! (`v^T W' v = s / (1 + s)`, `s = v^T W v`) instead of the whole displacement.
//!
//! Not every phase of a task moves with its goal: the sugar is taken off the table where it
//! lies, wherever the head is. The demonstrations tell the phases apart, since their goals
//! varied too: where the hand followed the goal its position relative to the goal is tighter
//! than its position in the world, and where it went to a fixed place the other way round. The
//! joint change is scaled by that share `g(t)` ([`goal_relative_share`]) before it is added,
//! `Sigma_theta' = Sigma_theta + g^2 v v^T`, so that a phase held in the world keeps the
//! paper's weights. Where the demonstrations' goals varied little (the sugar's heads, by about
//! 7 mm at the mouth) they cannot tell the phases apart, but the scene can: before the grasp
//! the hand reaches for the object the task moves, so there the shift is that object's (the
//! queen's, with its square; none for the sugar). With `dg = 0` (the demonstrated context)
//! `W' = W`: the paper's weights.

use super::Desired;
use super::{dynamic_matrix, fixed, fixed_matrix};
use crate::robot::Chain;
use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};

/// How the reproduction weighs the joint angles in a context whose goal moved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointWeights {
    /// The paper's: W_theta(t) as the demonstrations gave it, in every context.
    #[default]
    Demonstrated,
    /// W_theta(t) relaxed along the joint change that carries the hand path to the moved goal
    /// ([`transferred_weights`]).
    Transferred,
}

/// W_theta(t) at every time of `desired`, carried to a goal moved by `shift` (world, m): see the
/// module's documentation. `v(t)` is found by iterating the Sigma-weighted least-norm step from
/// `optima[k]` (theta*(t), [`Desired::optima_at`]) until the hand has moved by `shift`, so that the
/// relaxed direction ends where the arm reaches exactly, not only to first order. Where the
/// moved hand is out of reach, the change that gets nearest would follow the reach boundary by
/// joint swings the demonstrations never showed (near full reach, the upper arm turning about
/// an almost straight elbow, which turns the hand and what it holds, to gain a millimetre), so
/// the last change that reached is kept instead; a path out of reach from its start takes the
/// nearest the limits allow. It is scaled by the share of the
/// hand's position the demonstrations held relative to the goal at that time
/// ([`goal_relative_share`]). Before the grasp (`desired.grasp_at`) the hand reaches for the
/// object the task moves, so the shift there is `object_shift`, how far that object moved with
/// the context: the whole of the goal's for the chess queen, which stands beside its square;
/// none for the sugar, which lies where it lies whatever the head's pose (the demonstrations,
/// whose heads varied by 0.1 rad, cannot tell that phase from the one at the mouth: both are
/// held within a few millimetres of the vision system's resolution in either frame). Where a
/// covariance is not positive definite the weights are left as they are.
pub fn transferred_weights(
    desired: &Desired,
    chain: &Chain,
    optima: &[DVector<f64>],
    shift: &Vector3<f64>,
    object_shift: &Vector3<f64>,
) -> Vec<DMatrix<f64>> {
    if shift.norm() == 0.0 && object_shift.norm() == 0.0 {
        return desired.w_theta.clone();
    }
    crate::with_dofs!(chain.dofs(), N => {
        transferred_fixed::<N>(desired, chain, optima, shift, object_shift)
    })
}

/// [`transferred_weights`] for a chain of N joints, in a context whose goal or object moved.
fn transferred_fixed<const N: usize>(
    desired: &Desired,
    chain: &Chain,
    optima: &[DVector<f64>],
    shift: &Vector3<f64>,
    object_shift: &Vector3<f64>,
) -> Vec<DMatrix<f64>> {
    // An object that moved with the goal (to rounding) moved by the goal's shift.
    let reach_shift = if (object_shift - shift).norm() < 1e-9 {
        shift
    } else {
        object_shift
    };
    let phase_shift = |k: usize| match desired.grasp_at {
        Some(at) if desired.times[k] < at => reach_shift,
        _ => shift,
    };
    // Each time's joint change starts from the previous time's (the path is smooth, so the
    // iterations are few), or from theta*(t) alone when that is nearer.
    let mut previous: Option<SVector<f64, N>> = None;
    // The last joint change that reached its moved hand exactly.
    let mut last_reached: Option<SVector<f64, N>> = None;
    (0..desired.len())
        .map(|k| {
            let theta_d = fixed::<N>(&desired.theta[k]);
            let w = &fixed_matrix::<N>(&desired.w_theta[k]);
            let shift = phase_shift(k);
            if k > 0 && phase_shift(k - 1) != shift {
                // The grasp: the changes so far moved the hand by another shift.
                (previous, last_reached) = (None, None);
            }
            if shift.norm() == 0.0 {
                return desired.w_theta[k].clone();
            }
            // Sigma_theta(t), shared by the share and the joint change.
            let Some(sigma) = w.cholesky().map(|c| c.inverse()) else {
                previous = None;
                return desired.w_theta[k].clone();
            };
            let share = goal_relative_share(chain, &theta_d, &sigma, &desired.w_x[k]);
            let (v, miss) = transfer(chain, &fixed(&optima[k]), &sigma, shift, previous);
            // A change carried on through a time where the moved hand left the arm's reach can
            // end on another posture branch (1 rad a joint away for a 56 mm move): the next
            // time starts afresh from theta*.
            previous = (miss <= REACHED_M).then_some(v);
            // Where the moved hand leaves the arm's reach, the change that gets nearest follows
            // the reach boundary by swings the demonstrations never showed (the upper arm
            // turning about a straight elbow): keep the last one that reached.
            let v = if miss <= REACHED_M {
                last_reached = Some(v);
                v
            } else {
                last_reached.unwrap_or(v)
            };
            share.map_or_else(
                || desired.w_theta[k].clone(),
                |g| dynamic_matrix(&relaxed(w, &(v * g))),
            )
        })
        .collect()
}

/// How much of the hand's position at this time the demonstrations held relative to the goal
/// rather than to the world: `g = r / (1 + r)`, `r` the largest ratio over directions u of
/// `u^T P u / u^T Sigma_x u` (the largest generalised eigenvalue of the pair), with
/// `P = J Sigma_theta J^T` the hand's spread in the world that the joint angles imply and
/// `Sigma_x` its spread relative to the goal. The phase is judged as a whole, by the direction
/// the demonstrations' own goals varied along most (five demonstrations seldom spread along the
/// direction the goal is moved to now): near 1 where the hand followed the goal (the chess push,
/// the sugar at the mouth), near 0 where it went to the same place in the world whatever the
/// goal (the sugar taken off the table while the head varied). `None` when `W_x` is not
/// positive definite.
fn goal_relative_share<const N: usize>(
    chain: &Chain,
    theta_d: &SVector<f64, N>,
    sigma_theta: &SMatrix<f64, N, N>,
    w_x: &Matrix3<f64>,
) -> Option<f64> {
    let q = chain.clamp_to_limits(theta_d);
    let (_, j) = chain.position_jacobian_fixed::<N>(q.as_slice());
    let p = j * sigma_theta * j.transpose();
    // The largest generalised eigenvalue of (P, Sigma_x): max over u of u^T P u / u^T Sigma_x u.
    let l = w_x.cholesky()?.inverse().cholesky()?.l();
    let l_inv = l.try_inverse()?;
    let ratio = (l_inv * p * l_inv.transpose())
        .symmetric_eigenvalues()
        .max();
    Some(ratio / (1.0 + ratio))
}

/// The share of the linear model's promised gain a step of the transfer must achieve to be
/// taken (the trust-region ratio test, Nocedal & Wright, Numerical Optimization, Alg. 4.1, its
/// 1/4): where the hand is out of reach the model promises the whole residual along joint
/// directions that barely move the hand, and without the test the iterations creep along the
/// reach boundary by large joint swings for fractions of a millimetre.
const SUFFICIENT: f64 = 0.25;

/// A moved hand the transfer's joint change puts within this distance (m) counts as reached.
const REACHED_M: f64 = 1e-6;

/// How far the hand point may move off (m) while [`keep_orientation`] turns the hand about it;
/// the transfer polishes it back afterwards.
const TURN_SLACK_M: f64 = 1e-4;

/// [`keep_orientation`] stops once a step gains (or promises) less than this (rad): a hundredth
/// of a milliradian, 0.4 um at the held object 40 mm from the hand point.
const TURN_GAIN_RAD: f64 = 1e-5;

/// Gauss-Newton iterations of the transfer's joint change.
const TRANSFER_ITERATIONS: usize = 30;

/// The damping of each iteration, relative to the mean eigenvalue of `J S J^T`: small enough
/// that a reachable target is met to 1e-9 m within the iterations, large enough to keep a
/// rank-deficient step finite.
const DAMPING: f64 = 1e-6;

/// The joint change `v` that moves the hand of `from` (theta*(t), inside the joint limits) by
/// `shift`: damped Gauss-Newton steps `S J^T (J S J^T + mu I)^-1 (target - f(q))` from
/// `q = from`, `S` Sigma restricted to the joints not held at a limit (a joint whose step would
/// cross its limit is held there and the step re-solved without it, so that the others make up
/// its share), each step halved until the hand comes nearer the target; `v = q - from`. Where
/// the moved hand is out of reach it ends as near as the limits allow; then the hand's
/// orientation is brought back towards `from`'s about the reached point ([`keep_orientation`])
/// and the hand point polished back onto the target. Starts from `guess` (a joint change from
/// `from`, the previous time's where it reached) when that puts the hand nearer. `sigma` is
/// Sigma_theta(t).
fn transfer<const N: usize>(
    chain: &Chain,
    from: &SVector<f64, N>,
    sigma: &SMatrix<f64, N, N>,
    shift: &Vector3<f64>,
    guess: Option<SVector<f64, N>>,
) -> (SVector<f64, N>, f64) {
    let clamp = |q: SVector<f64, N>| chain.clamp_to_limits(&q);
    let start = clamp(*from);
    let target = chain.position(start.as_slice()) + shift;
    let miss = |q: &SVector<f64, N>| (target - chain.position(q.as_slice())).norm();
    let from_guess = match guess.map(|v| clamp(start + v)) {
        Some(g) if miss(&g) < miss(&start) => g,
        _ => start,
    };
    let chosen = descend(chain, from_guess, &target, sigma);
    let held = chain.tip_pose(start.as_slice()).rotation;
    let turned = keep_orientation(chain, chosen, &target, &held, sigma);
    // The turn leaves the hand up to a tenth of a millimetre off: polished back.
    let q = descend(chain, turned, &target, sigma);
    (q - start, miss(&q))
}

/// Damped Gauss-Newton steps of the transfer from `q` towards the moved hand `target` (see
/// [`transfer`]), each taken when it gains at least [`SUFFICIENT`] of its linear promise.
fn descend<const N: usize>(
    chain: &Chain,
    mut q: SVector<f64, N>,
    target: &Vector3<f64>,
    sigma: &SMatrix<f64, N, N>,
) -> SVector<f64, N> {
    let limits = chain.limits();
    let clamp = |q: SVector<f64, N>| chain.clamp_to_limits(&q);
    let miss = |q: &SVector<f64, N>| (target - chain.position(q.as_slice())).norm();
    for _ in 0..TRANSFER_ITERATIONS {
        let (p, j) = chain.position_jacobian_fixed(q.as_slice());
        let residual = target - p;
        if residual.norm() < 1e-9 {
            break;
        }
        let step = limited_step(&j, sigma, &q, &residual, limits);
        let js = j * step;
        let r2 = residual.norm_squared();
        let mut alpha = 1.0;
        let better = loop {
            let candidate = clamp(q + step * alpha);
            let m = miss(&candidate);
            // Taken when it gains at least a quarter of what the linear model promises.
            let promised = r2 - (residual - js * alpha).norm_squared();
            if r2 - m * m >= SUFFICIENT * promised && m < residual.norm() {
                break Some((candidate, m));
            }
            alpha *= 0.5;
            if alpha < 1e-6 {
                break None;
            }
        };
        match better {
            Some((next, m)) => {
                q = next;
                // Out of reach the hand creeps along the boundary: stop once it gains less
                // than a tenth of a micrometre.
                if residual.norm() - m < 1e-7 {
                    break;
                }
            }
            None => break,
        }
    }
    q
}

/// The posture `q` (whose hand reaches `target`, or the nearest the transfer got) turned, in
/// the joint directions that leave the hand point where it is, so that the hand's orientation
/// comes as near `held` as those allow: the second task of a task-priority scheme (Nakamura,
/// Hanafusa & Yoshikawa, "Task-priority based redundancy control of robot manipulators", IJRR
/// 6(2), 1987), the hand point first. The goal moved, not the way the hand holds what it moves:
/// the grip is carried over as a translation. Without it the Sigma-weighted least-norm change
/// spends the arm's one redundant direction (the elbow's swivel about the shoulder-hand line)
/// as freely as the demonstrations varied it, which turns the hand and the object it holds
/// rigidly (chess: the queen, 40 mm below and beside the hand point, put 15-18 mm off its
/// square with the hand point within 3 mm). Each damped Gauss-Newton step joins the
/// Sigma-weighted least-norm correction of the hand point to the least-squares turn in the
/// Sigma-weighted null space of its Jacobian, and is halved until the orientation error falls
/// with the hand point at most [`TURN_SLACK_M`] farther off than before; joints stay inside
/// their limits.
fn keep_orientation<const N: usize>(
    chain: &Chain,
    mut q: SVector<f64, N>,
    target: &Vector3<f64>,
    held: &nalgebra::UnitQuaternion<f64>,
    sigma: &SMatrix<f64, N, N>,
) -> SVector<f64, N> {
    let limits = chain.limits();
    let clamp = |q: SVector<f64, N>| chain.clamp_to_limits(&q);
    // The orientation error left and the hand point's miss, from one forward kinematics.
    let errors = |q: &SVector<f64, N>| {
        let pose = chain.tip_pose(q.as_slice());
        (
            (held * pose.rotation.inverse()).scaled_axis().norm(),
            (target - pose.translation.vector).norm(),
        )
    };
    for _ in 0..TRANSFER_ITERATIONS {
        let (pose, jp, jw) = chain.pose_jacobians(q.as_slice());
        let p = pose.translation.vector;
        let j = SMatrix::<f64, 3, N>::from_iterator(jp.iter().copied());
        let jw = SMatrix::<f64, 3, N>::from_iterator(jw.iter().copied());
        let turn = (held * pose.rotation.inverse()).scaled_axis();
        let (e, m0) = (turn.norm(), (target - p).norm());
        // The joints at a limit do not move (their rows and columns of Sigma cleared).
        let free = SVector::<f64, N>::from_fn(|i, _| {
            f64::from(u8::from(q[i] > limits[i][0] && q[i] < limits[i][1]))
        });
        let d = SMatrix::<f64, N, N>::from_diagonal(&free);
        let s = d * sigma * d;
        let m = j * s * j.transpose();
        let Some(chol) = damped_cholesky(m) else {
            break;
        };
        // K = S J^T (J S J^T)^-1 and the S-weighted projector onto J's null space.
        let k = s * j.transpose() * chol.inverse();
        let null = (SMatrix::<f64, N, N>::identity() - k * j) * d;
        let reach = k * (target - p);
        let a = jw * null;
        let aat = a * a.transpose();
        let Some(c2) = damped_cholesky(aat) else {
            break;
        };
        let step = reach + null * a.transpose() * c2.solve(&(turn - jw * reach));
        // What the linear model promises; below the stopping gain, done.
        if e - (turn - jw * step).norm() < TURN_GAIN_RAD {
            break;
        }
        let mut alpha = 1.0;
        let better = loop {
            let candidate = clamp(q + step * alpha);
            let (left, off) = errors(&candidate);
            if left < e && off <= m0 + TURN_SLACK_M {
                break Some((candidate, left));
            }
            alpha *= 0.5;
            if alpha < 1.0 / 256.0 {
                break None;
            }
        };
        match better {
            Some((next, left)) => {
                let gain = e - left;
                q = next;
                if gain < TURN_GAIN_RAD {
                    break;
                }
            }
            None => break,
        }
    }
    q
}

/// One damped Gauss-Newton step of the transfer from `q` towards `residual`, with every joint
/// whose step would cross its limit held still (Levenberg-Marquardt damping, so that with the
/// elbow held the three shoulder joints, which turn the hand about one point, still move it as
/// near the target as they can).
fn limited_step<const N: usize>(
    j: &SMatrix<f64, 3, N>,
    sigma: &SMatrix<f64, N, N>,
    q: &SVector<f64, N>,
    residual: &Vector3<f64>,
    limits: &[[f64; 2]],
) -> SVector<f64, N> {
    let mut free = [true; N];
    loop {
        let d = SMatrix::<f64, N, N>::from_diagonal(&SVector::<f64, N>::from_fn(|i, _| {
            f64::from(u8::from(free[i]))
        }));
        let s = d * sigma * d;
        let m = j * s * j.transpose();
        let Some(chol) = damped_cholesky(m) else {
            return SVector::zeros();
        };
        let step = s * j.transpose() * chol.solve(residual);
        let next = q + step;
        let crossing: Vec<usize> = (0..N)
            .filter(|&i| free[i] && (next[i] < limits[i][0] || next[i] > limits[i][1]))
            .collect();
        if crossing.is_empty() || free.iter().filter(|f| **f).count() <= crossing.len() {
            return step;
        }
        for i in crossing {
            free[i] = false;
        }
    }
}

/// The Cholesky factor of `m + mu I`, `mu` [`DAMPING`] times the mean eigenvalue of `m`
/// (Levenberg-Marquardt damping), `None` where it is still not positive definite.
fn damped_cholesky(m: Matrix3<f64>) -> Option<nalgebra::Cholesky<f64, nalgebra::U3>> {
    (m + Matrix3::identity() * (DAMPING * m.trace() / 3.0).max(1e-300)).cholesky()
}

/// `(W^-1 + v v^T)^-1 = W - (W v)(W v)^T / (1 + v^T W v)` (Sherman-Morrison).
fn relaxed<const N: usize>(w: &SMatrix<f64, N, N>, v: &SVector<f64, N>) -> SMatrix<f64, N, N> {
    let wv = w * v;
    w - wv * wv.transpose() / (1.0 + v.dot(&wv))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::dynamic;
    #[allow(unused_imports)]
    use nalgebra::{DMatrix, DVector, Matrix3x4, Matrix4, Vector4};

    fn spd(seed: u64) -> Matrix4<f64> {
        let a = Matrix4::from_fn(|i, k| {
            ((seed as f64 + 1.0) * (i as f64 + 0.3) * (k as f64 + 1.7)).sin()
        });
        a * a.transpose() + Matrix4::identity() * 0.5
    }

    #[test]
    fn relaxed_is_the_inverse_of_the_covariance_plus_the_transfer() {
        let (w, v) = (spd(3) * 40.0, Vector4::new(0.05, -0.1, 0.02, 0.07));
        let want = (w.try_inverse().unwrap() + v * v.transpose())
            .try_inverse()
            .unwrap();
        let got = relaxed(&w, &v);
        assert!((got - want).amax() < 1e-9 * want.amax(), "{got} vs {want}");
        // Moving along v now costs s / (1 + s) < 1, s its demonstrated cost.
        let s = (v.transpose() * w * v)[0];
        let cost = (v.transpose() * got * v)[0];
        assert!((cost - s / (1.0 + s)).abs() < 1e-9, "{cost} vs {s}");
        // A direction W-orthogonal to v keeps its weight exactly.
        let probe = Vector4::new(1.0, -2.0, 0.5, 0.3);
        let wv = w * v;
        let orth = probe - v * (wv.dot(&probe) / wv.dot(&v));
        let (before, after) = (
            (orth.transpose() * w * orth)[0],
            (orth.transpose() * got * orth)[0],
        );
        assert!(
            (before - after).abs() < 1e-9 * before,
            "{before} vs {after}"
        );
        assert!(got.cholesky().is_some());
    }

    #[test]
    fn the_transfer_moves_the_hoap2_hand_by_the_shift() {
        let (arm, _) = crate::reproduce::chess_scene();
        let chain = &arm.chain;
        let theta_d = Vector4::new(0.6, -0.5, -0.1, -1.2);
        let w = spd(2) * 100.0;
        for shift in [
            Vector3::new(0.025, 0.0, 0.0),
            Vector3::new(0.0, 0.05, 0.0),
            Vector3::new(-0.03, -0.04, 0.01),
        ] {
            let (v, _) = transfer(chain, &theta_d, &w.try_inverse().unwrap(), &shift, None);
            let moved =
                chain.position((theta_d + v).as_slice()) - chain.position(theta_d.as_slice());
            assert!((moved - shift).norm() < 1e-8, "{moved} vs {shift}");
        }
        // For a small shift it solves J v = dg with the hand's orientation changed least: the
        // turn J_w v is orthogonal to the turn J_w n of the null direction n of J.
        let shift = Vector3::new(0.0005, -0.0003, 0.0002);
        let (v, _) = transfer(chain, &theta_d, &w.try_inverse().unwrap(), &shift, None);
        let (_, j) = chain.position_jacobian_fixed::<4>(theta_d.as_slice());
        let (_, _, jw) = chain.pose_jacobians(theta_d.as_slice());
        let jw = Matrix3x4::from_iterator(jw.iter().copied());
        assert!((j * v - shift).norm() < 0.01 * shift.norm(), "{}", j * v);
        let eig = (j.transpose() * j).symmetric_eigen();
        let n = eig.eigenvectors.column(eig.eigenvalues.imin()).into_owned();
        assert!((j * n).norm() < 1e-9);
        let (turn, null_turn) = (jw * v, jw * n);
        assert!(
            turn.dot(&null_turn).abs() < 0.02 * turn.norm() * null_turn.norm(),
            "{turn} vs {null_turn}"
        );
        // The Sigma-weighted least-norm change turns the hand more.
        let sigma = w.try_inverse().unwrap();
        let first =
            sigma * j.transpose() * (j * sigma * j.transpose()).try_inverse().unwrap() * shift;
        assert!((jw * first).norm() > turn.norm());
    }

    #[test]
    fn out_of_reach_the_last_change_that_reached_is_kept() {
        let (arm, _) = crate::reproduce::chess_scene();
        let chain = &arm.chain;
        // The elbow straightens along the path, so a hand moved 4 cm outwards is reached early
        // and out of reach late.
        let n = 30;
        let theta: Vec<Vector4<f64>> = (0..n)
            .map(|k| Vector4::new(0.6, -0.5, -0.1, -1.4 + 1.3 * k as f64 / (n - 1) as f64))
            .collect();
        let w = spd(2) * 100.0;
        let sigma = w.try_inverse().unwrap();
        let w_x = Matrix3::identity() / 0.005f64.powi(2);
        let desired = Desired {
            times: (0..n).map(|k| k as f64 / (n - 1) as f64).collect(),
            theta: theta.iter().map(dynamic).collect(),
            w_theta: vec![dynamic_matrix(&w); n],
            x: vec![Vector3::zeros(); n],
            w_x: vec![w_x; n],
            duration_s: None,
            grasp_at: None,
            held_offset_m: None,
            optima: None,
        };
        let q = chain.position(theta[0].as_slice());
        let shift = (q - chain.position(&[0.6, -0.5, -0.1, 0.0])).normalize() * -0.04;
        let got = transferred_weights(&desired, chain, &desired.theta, &shift, &shift);
        // The same steps one by one: each time's change from the previous one's where that
        // reached (afresh otherwise), and whether it reached.
        let (mut previous, mut reached, mut kept) = (None, None, 0);
        for k in 0..n {
            let (v, miss) = transfer(chain, &theta[k], &sigma, &shift, previous);
            previous = (miss <= REACHED_M).then_some(v);
            let used = if miss <= REACHED_M {
                reached = Some(v);
                v
            } else {
                kept += 1;
                reached.expect("the start is in reach")
            };
            let g = goal_relative_share(chain, &theta[k], &sigma, &w_x).unwrap();
            let want = relaxed(&w, &(used * g));
            assert!(
                (&got[k] - dynamic_matrix(&want)).amax() < 1e-9 * want.amax(),
                "time {k}"
            );
        }
        assert!(kept > 0 && kept < n, "{kept} of {n} times out of reach");
    }

    #[test]
    fn the_share_follows_which_frame_held_the_hand_still() {
        let (arm, _) = crate::reproduce::chess_scene();
        let chain = &arm.chain;
        let theta_d = Vector4::new(0.6, -0.5, -0.1, -1.2);
        let (_, j) = chain.position_jacobian_fixed::<4>(theta_d.as_slice());
        let w_theta = Matrix4::identity() / 0.05f64.powi(2);
        let p = j * w_theta.try_inverse().unwrap() * j.transpose();
        let share = |sigma_x: Matrix3<f64>| {
            goal_relative_share(
                chain,
                &theta_d,
                &w_theta.try_inverse().unwrap(),
                &sigma_x.try_inverse().unwrap(),
            )
            .unwrap()
        };
        // Sigma_x = c P: the ratio is 1 / c in every direction, the share 1 / (1 + c).
        for (c, want) in [(1.0, 0.5), (0.01, 100.0 / 101.0), (100.0, 1.0 / 101.0)] {
            let got = share(p * c);
            assert!((got - want).abs() < 1e-9, "{c}: {got} vs {want}");
        }
        // The phase is judged by its best-evidenced direction: one direction held 10 times
        // tighter relative to the goal than in the world is enough.
        let e = p.symmetric_eigen();
        let mut loose = e.eigenvalues.map(|v| v * 100.0);
        loose[0] = e.eigenvalues[0] / 10.0;
        let sigma_x = e.eigenvectors * Matrix3::from_diagonal(&loose) * e.eigenvectors.transpose();
        let got = share(sigma_x);
        assert!((got - 10.0 / 11.0).abs() < 1e-6, "{got}");
    }

    #[test]
    fn no_shift_leaves_the_paper_s_weights() {
        let (arm, _) = crate::reproduce::chess_scene();
        let chain = &arm.chain;
        let desired = Desired {
            times: vec![0.0, 1.0],
            theta: vec![dynamic(&Vector4::new(0.6, -0.5, -0.1, -1.2)); 2],
            w_theta: vec![dynamic_matrix(&spd(1)), dynamic_matrix(&spd(4))],
            x: vec![Vector3::zeros(); 2],
            w_x: vec![nalgebra::Matrix3::identity(); 2],
            duration_s: None,
            grasp_at: None,
            held_offset_m: None,
            optima: None,
        };
        assert_eq!(
            transferred_weights(
                &desired,
                chain,
                &desired.theta,
                &Vector3::zeros(),
                &Vector3::zeros()
            ),
            desired.w_theta
        );
        let shift = Vector3::new(0.02, 0.0, 0.0);
        let moved = transferred_weights(&desired, chain, &desired.theta, &shift, &shift);
        assert!(
            moved
                .iter()
                .zip(&desired.w_theta)
                .all(|(a, b)| (a - b).amax() > 1e-6)
        );
    }

    #[test]
    fn before_the_grasp_the_object_s_shift_counts() {
        let (arm, _) = crate::reproduce::chess_scene();
        let chain = &arm.chain;
        let n = 8;
        let theta: Vec<Vector4<f64>> = (0..n)
            .map(|k| Vector4::new(0.6, -0.5 + 0.02 * k as f64, -0.1, -1.2))
            .collect();
        let w = spd(3) * 50.0;
        let desired = Desired {
            times: (0..n).map(|k| k as f64 / (n - 1) as f64).collect(),
            theta: theta.iter().map(dynamic).collect(),
            w_theta: vec![dynamic_matrix(&w); n],
            x: vec![Vector3::zeros(); n],
            w_x: vec![Matrix3::identity() / 0.005f64.powi(2); n],
            duration_s: None,
            grasp_at: Some(0.5),
            held_offset_m: None,
            optima: None,
        };
        let shift = Vector3::new(0.0, 0.03, 0.0);
        // The sugar's case: the object stays, the goal moves. Before the grasp (times 0 to
        // 3/7) the paper's weights; from it on, what the goal's shift alone gives the times
        // from the grasp on, started afresh there.
        let got = transferred_weights(&desired, chain, &desired.theta, &shift, &Vector3::zeros());
        let first = desired.times.iter().position(|&t| t >= 0.5).unwrap();
        assert_eq!(first, 4);
        assert_eq!(&got[..first], &desired.w_theta[..first]);
        let after = Desired {
            times: desired.times[first..].to_vec(),
            theta: desired.theta[first..].to_vec(),
            w_theta: desired.w_theta[first..].to_vec(),
            x: desired.x[first..].to_vec(),
            w_x: desired.w_x[first..].to_vec(),
            grasp_at: None,
            held_offset_m: None,
            ..desired.clone()
        };
        assert_eq!(
            &got[first..],
            &transferred_weights(&after, chain, &after.theta, &shift, &shift)[..]
        );
        assert!(got[first..].iter().all(|g| (g - w).amax() > 1e-6));
        // The chess case: the object moved with the goal (to rounding), the grasp changes
        // nothing.
        let along = shift + Vector3::repeat(1e-12);
        let without = Desired {
            grasp_at: None,
            held_offset_m: None,
            ..desired.clone()
        };
        assert_eq!(
            transferred_weights(&desired, chain, &desired.theta, &shift, &along),
            transferred_weights(&without, chain, &without.theta, &shift, &shift)
        );
    }
}
