//! Damped least-squares inverse kinematics of the hand point inside the joint limits: the
//! teacher's arm control and the cost map's reachability search.

use super::Chain;
use nalgebra::{SMatrix, SVector, Vector3};

/// Settings of [`dls_step`].
#[derive(Debug, Clone)]
pub struct IkParams {
    /// Damping lambda of the least squares (m, default 0.01).
    pub damping: f64,
    /// Gain of the null-space pull towards the rest posture (default 0.2 per call).
    pub posture_gain: f64,
    /// Distance kept from each joint limit (rad, default 0.015).
    pub limit_margin_rad: f64,
    /// The time one step stands for (s): each joint moves at most its URDF velocity limit times
    /// this per step (default infinite: no speed bound, for posture searches).
    pub step_s: f64,
}

impl Default for IkParams {
    fn default() -> Self {
        Self {
            damping: 0.01,
            posture_gain: 0.2,
            limit_margin_rad: 0.015,
            step_s: f64::INFINITY,
        }
    }
}

/// One damped least-squares step towards `target` (chain base frame, m) inside the joint limits
/// (less the margin): the step minimises `|J dq - e|^2 + lambda^2 |dq - p|^2` with
/// `e = target - x(q)` and the posture pull `p = k (q_rest - q)`, each joint kept in its limits
/// ([`crate::qp::box_qp`]). Away from the limits this is exactly the classical
/// `dq = J^T (J J^T + lambda^2 I)^-1 e + (I - J^+ J) p` (the pull in the damped null space);
/// when a joint reaches its limit it is held there and the other joints take over its share of
/// the task, instead of the hand stopping short. With a finite `p.step_s` each joint's step is
/// also bounded by its velocity limit times `step_s`. Returns the new joint positions.
///
/// # Panics
/// When `q` does not have one position per joint of the chain.
pub fn dls_step(
    chain: &Chain,
    q: &[f64],
    target: &Vector3<f64>,
    rest: &[f64],
    p: &IkParams,
) -> Vec<f64> {
    assert_eq!(q.len(), chain.dofs(), "one position per joint of the chain");
    crate::with_dofs!(q.len(), N => {
        dls_step_at::<N>(chain, q, &chain.position_jacobian_fixed(q), target, rest, p, None)
    })
}

/// [`dls_step`] from `q` with its tip position and position Jacobian `at` already known
/// ([`Chain::position_jacobian_fixed`] at `q`): a search that measures each posture's miss from the
/// same pass saves one forward kinematics per step. `extra`, when given, is a second
/// objective's quadratic `(A, b)` added to the hand point's ([`dls_step_keeping`]'s).
///
/// # Panics
/// When the chain does not have N joints.
pub fn dls_step_at<const N: usize>(
    chain: &Chain,
    q: &[f64],
    at: &(Vector3<f64>, SMatrix<f64, 3, N>),
    target: &Vector3<f64>,
    rest: &[f64],
    p: &IkParams,
    extra: Option<(SMatrix<f64, N, N>, SVector<f64, N>)>,
) -> Vec<f64> {
    assert_eq!(q.len(), N, "one position per joint of the chain");
    let (x, j) = at;
    let e = target - x;
    let lambda2 = p.damping * p.damping;
    let pull = SVector::<f64, N>::from_fn(|i, _| p.posture_gain * (rest[i] - q[i]));
    let mut a = j.transpose() * j + SMatrix::<f64, N, N>::identity() * lambda2;
    let mut b = j.transpose() * e + pull * lambda2;
    if let Some((ea, eb)) = extra {
        a += ea;
        b += eb;
    }
    let limits = chain.limits();
    let (lo, hi) = (
        |i: usize| limits[i][0] + p.limit_margin_rad,
        |i: usize| limits[i][1] - p.limit_margin_rad,
    );
    let speed = chain.max_velocity();
    let bounds = std::array::from_fn(|i| {
        let reach = speed[i] * p.step_s;
        [
            (lo(i) - q[i]).min(0.0).max(-reach),
            (hi(i) - q[i]).max(0.0).min(reach),
        ]
    });
    let (dq, _) = crate::qp::box_qp(&a, &b, &bounds);
    (0..N).map(|i| (q[i] + dq[i]).clamp(lo(i), hi(i))).collect()
}

/// A tip axis the IK keeps pointing one way, as a weighted second objective beside the hand
/// point ([`dls_step_keeping`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeepAxis {
    /// The unit axis in the tip frame.
    pub local: Vector3<f64>,
    /// The unit direction in the chain's base frame it is kept along.
    pub towards: Vector3<f64>,
    /// How much a radian of misalignment counts against a metre of hand-point error (m/rad).
    pub weight_m: f64,
}

/// [`dls_step`] with a second objective: the tip axis `keep.local` turned towards
/// `keep.towards`. The step minimises `|J dq - e|^2 + w^2 |P (J_w dq - e_w)|^2 +
/// lambda^2 |dq - p|^2`, with `a` the axis in the base frame, `e_w = a x towards` (the rotation
/// that takes `a` onto `towards`, of length the sine of the angle), `P = I - a a^T` (a turn
/// about `a` itself does not move it) and `w = keep.weight_m`; inside the joint and speed
/// limits as [`dls_step`].
///
/// # Panics
/// When `q` does not have one position per joint of the chain.
pub fn dls_step_keeping(
    chain: &Chain,
    q: &[f64],
    target: &Vector3<f64>,
    rest: &[f64],
    p: &IkParams,
    keep: &KeepAxis,
) -> Vec<f64> {
    assert_eq!(q.len(), chain.dofs(), "one position per joint of the chain");
    let (pose, jp, jw) = chain.pose_jacobians(q);
    let a = pose.rotation * keep.local;
    let e_w = a.cross(&keep.towards);
    let project = nalgebra::Matrix3::identity() - a * a.transpose();
    let jw = project * jw;
    crate::with_dofs!(q.len(), N => {
        let j = SMatrix::<f64, 3, N>::from_iterator(jp.iter().copied());
        let jw = SMatrix::<f64, 3, N>::from_iterator(jw.iter().copied());
        let w2 = keep.weight_m * keep.weight_m;
        let extra = (jw.transpose() * jw * w2, jw.transpose() * e_w * w2);
        dls_step_at::<N>(chain, q, &(pose.translation.vector, j), target, rest, p, Some(extra))
    })
}

/// A posture that puts the chain's tip at `target` (base frame, m): [`dls_step`] iterated from
/// `start` until the tip is within 1e-6 m or `iterations` are spent. Returns the posture and
/// the distance left.
pub fn solve_position(
    chain: &Chain,
    start: &[f64],
    target: &Vector3<f64>,
    rest: &[f64],
    p: &IkParams,
    iterations: usize,
) -> (Vec<f64>, f64) {
    let mut q = start.to_vec();
    let mut left = (chain.position(&q) - target).norm();
    for _ in 0..iterations {
        if left < 1e-6 {
            break;
        }
        q = dls_step(chain, &q, target, rest, p);
        left = (chain.position(&q) - target).norm();
    }
    (q, left)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Robot;
    use nalgebra::{DVector, Matrix3};

    /// The HOAP-2's right arm, as robots/hoap2_right_arm.toml makes it.
    fn arm() -> Chain {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/hoap2.urdf");
        let robot = Robot::from_file(std::path::Path::new(path)).unwrap();
        Chain::between(&robot, "waist", "rarm_hand_point", |n| {
            ["body_joint_1", "rarm_joint_5"].contains(&n).then_some(0.0)
        })
        .unwrap()
    }

    #[test]
    fn away_from_the_limits_it_is_the_classical_damped_step() {
        let chain = arm();
        let q = [0.8, -0.5, 0.2, -1.2];
        let rest = [0.7, -0.4, 0.0, -1.3];
        let (x, j) = chain.position_jacobian(&q);
        let target = x + Vector3::new(0.004, -0.003, 0.002);
        let p = IkParams::default();
        let got = dls_step(&chain, &q, &target, &rest, &p);
        let jjt = &j * j.transpose() + Matrix3::identity() * (p.damping * p.damping);
        let pinv = j.transpose() * jjt.try_inverse().unwrap();
        let pull = DVector::from_fn(4, |i, _| p.posture_gain * (rest[i] - q[i]));
        let dq = &pinv * (target - x) + &pull - &pinv * (&j * &pull);
        for i in 0..4 {
            assert!((got[i] - (q[i] + dq[i])).abs() < 1e-12, "joint {i}");
        }
    }

    #[test]
    fn a_finite_step_time_bounds_every_joint_by_its_velocity_limit() {
        // A target 5 cm away asks for far more than 6 rad/s x 0.5 ms of any joint; the bounded
        // step moves each joint by at most that, and still towards the target.
        let chain = arm();
        let q = [0.8, -0.5, 0.2, -1.2];
        let rest = [0.7, -0.4, 0.0, -1.3];
        let target = chain.position(&q) + Vector3::new(0.05, 0.0, -0.03);
        let p = IkParams {
            step_s: 0.0005,
            ..IkParams::default()
        };
        let got = dls_step(&chain, &q, &target, &rest, &p);
        let mut moved = 0.0f64;
        for i in 0..4 {
            let reach = chain.max_velocity()[i] * p.step_s;
            assert!((got[i] - q[i]).abs() <= reach + 1e-15, "joint {i}");
            moved = moved.max((got[i] - q[i]).abs());
        }
        assert!(moved > 0.5 * chain.max_velocity()[0] * p.step_s);
        let before = (chain.position(&q) - target).norm();
        assert!((chain.position(&got) - target).norm() < before);
    }

    #[test]
    fn a_joint_at_its_limit_leaves_the_task_to_the_others() {
        // Joint 2 (shoulder, upper limit 0.0175) held at its limit less the margin; a target
        // that the classical step would reach by pushing it further is still approached by the
        // other joints, and the hand gets closer than when the step is merely clamped (where the
        // null-space pull towards the rest posture holds it back).
        let chain = arm();
        let p = IkParams::default();
        let top = chain.limits()[1][1] - p.limit_margin_rad;
        let q0 = [0.4, top, -0.3, -0.9];
        // The teacher's rest posture (40, -25, -10, -80 degrees), which the null space pulls to.
        let rest = [40f64, -25.0, -10.0, -80.0].map(f64::to_radians);
        let (x0, j) = chain.position_jacobian(&q0);
        // Along the direction joint 2 would move the hand, pushing it past its limit.
        let push: Vector3<f64> = j.column(1).into_owned().normalize() * 0.01;
        let target = x0 + push;
        let mut q = q0.to_vec();
        for _ in 0..200 {
            q = dls_step(&chain, &q, &target, &rest, &p);
        }
        assert!(q[1] <= top + 1e-12);
        let bounded = (chain.position(&q) - target).norm();
        // The merely clamped classical step.
        let mut c = q0.to_vec();
        for _ in 0..200 {
            let (x, j) = chain.position_jacobian(&c);
            let jjt = &j * j.transpose() + Matrix3::identity() * (p.damping * p.damping);
            let pinv = j.transpose() * jjt.try_inverse().unwrap();
            let pull = DVector::from_fn(4, |i, _| p.posture_gain * (rest[i] - c[i]));
            let dq = &pinv * (target - x) + &pull - &pinv * (&j * &pull);
            for i in 0..4 {
                let [lo, hi] = chain.limits()[i];
                c[i] = (c[i] + dq[i]).clamp(lo + p.limit_margin_rad, hi - p.limit_margin_rad);
            }
        }
        let clamped = (chain.position(&c) - target).norm();
        assert!(
            bounded < 5e-4 && clamped > 5.0 * bounded,
            "bounded {bounded} vs clamped {clamped}"
        );
    }
}
