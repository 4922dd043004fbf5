use crate::robot::Chain;
use nalgebra::{DVector, Matrix3, Vector3};

/// Settings of [`dls_step`].
#[derive(Debug, Clone)]
pub struct IkParams {
    /// Damping lambda of the least squares (m, default 0.01).
    pub damping: f64,
    /// Gain of the null-space pull towards the rest posture (default 0.2 per call).
    pub posture_gain: f64,
    /// Distance kept from each joint limit (rad, default 0.015).
    pub limit_margin_rad: f64,
}

impl Default for IkParams {
    fn default() -> Self {
        Self {
            damping: 0.01,
            posture_gain: 0.2,
            limit_margin_rad: 0.015,
        }
    }
}

/// One damped least-squares step towards `target` (chain base frame, m):
/// `dq = J^T (J J^T + lambda^2 I)^-1 e + (I - J^+ J) k (q_rest - q)`, then clamped inside the
/// limits (less the margin). Returns the new joint positions.
pub fn dls_step(
    chain: &Chain,
    q: &[f64],
    target: &Vector3<f64>,
    rest: &[f64],
    p: &IkParams,
) -> Vec<f64> {
    let (x, j) = chain.position_jacobian(q);
    let e = target - x;
    let jjt = &j * j.transpose() + Matrix3::identity() * (p.damping * p.damping);
    let inv = jjt.try_inverse().unwrap_or_else(Matrix3::zeros);
    let pinv = j.transpose() * inv; // n x 3
    let mut dq: DVector<f64> = &pinv * e;
    let n = q.len();
    let pull = DVector::from_fn(n, |i, _| p.posture_gain * (rest[i] - q[i]));
    dq += &pull - &pinv * (&j * &pull);
    q.iter()
        .zip(dq.iter())
        .zip(chain.limits())
        .map(|((qi, d), [lo, hi])| (qi + d).clamp(lo + p.limit_margin_rad, hi - p.limit_margin_rad))
        .collect()
}
