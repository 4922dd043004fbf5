use crate::data::Modality;
use crate::learn::TaskModel;
use crate::robot::Arm;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::borrow::Cow;
use thiserror::Error;

/// Why a reproduction could not be set up.
#[derive(Debug, Error)]
pub enum ReproduceError {
    /// A model has the wrong signals.
    #[error("model {which}: expected the signals [{expected}], found [{found}]")]
    Signals {
        /// The model's modality.
        which: Modality,
        /// What was expected.
        expected: String,
        /// What the model has.
        found: String,
    },
    /// Too few steps asked for.
    #[error("a reproduction needs at least 2 time steps")]
    Steps,
}

/// The desired trajectories and their weight matrices at evenly spaced times (paper III-A.4,
/// III-B): theta_d(t), W_theta(t) = Sigma_theta(t)^-1 (n x n, n the arm's joints) from the joint
/// model, and x_d(t),
/// W_x(t) (3 x 3) from the hand-path model, x relative to the goal.
#[derive(Debug, Clone)]
pub struct Desired {
    /// Times, evenly spaced over the models' common time range.
    pub times: Vec<f64>,
    /// theta_d(t) (rad, or m for a prismatic joint).
    pub theta: Vec<DVector<f64>>,
    /// W_theta(t).
    pub w_theta: Vec<DMatrix<f64>>,
    /// x_d(t) (m, relative to the goal marker).
    pub x: Vec<Vector3<f64>>,
    /// W_x(t).
    pub w_x: Vec<Matrix3<f64>>,
    /// How long the reproduction lasts on the robot (s), if known: the demonstrations' mean
    /// duration. With it every step is bounded by the joints' speed limits.
    pub duration_s: Option<f64>,
    /// When the gripper closes, on the times' scale (the demonstrations' mean), if known:
    /// before it the hand reaches for the object, after it carries the object to the goal.
    pub grasp_at: Option<f64>,
    /// Where the gripper holds the object's centre in the hand link's frame after the grasp
    /// (m), if known: the demonstrations' mean, as the physics replay holds it. With it and
    /// `grasp_at`, the collision-aware method steers the held object after the grasp
    /// ([`super::HeldPoint`]).
    pub held_offset_m: Option<Vector3<f64>>,
    /// theta*(t) in the demonstrated context, once computed ([`Self::with_optima`]): made from
    /// the fields above, so it is stale if they change afterwards.
    pub optima: Option<Optima>,
}

/// theta*(t): the posture minimising H(t) (eq. 2) at every time in the demonstrated context,
/// inside the joint limits, where the paper's metric holds the arm when nothing moved. The two
/// models are learnt apart, so the hand of theta_d(t) is not at x_d(t) (at the end of the chess
/// task up to 30 mm off on some seeds, the demonstrations' goals having varied by 25 mm);
/// theta*(t) is the metric's reconciliation of the two, and the posture whose hand the transfer
/// carries to a moved goal ([`super::transferred_weights`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Optima {
    /// The demonstrated context's goal marker (world, m).
    pub goal: Vector3<f64>,
    /// theta*(t) at every time (rad).
    pub theta: Vec<DVector<f64>>,
}

/// Inverse of a covariance by Cholesky, with diagonal jitter if it is not quite positive definite.
fn precision(cov: &DMatrix<f64>) -> DMatrix<f64> {
    let (g, _) =
        crate::learn::Gaussian::repaired(nalgebra::DVector::zeros(cov.nrows()), cov.clone(), 1e-12);
    let chol = nalgebra::Cholesky::new(g.covariance().clone())
        .expect("repaired covariance is positive definite");
    chol.inverse()
}

impl Desired {
    /// Conditions both models on `steps` times over their time range; the joint-angle model's
    /// signals must be the arm's joints, `joints`.
    pub fn from_models(
        theta: &TaskModel,
        x: &TaskModel,
        joints: &[String],
        steps: usize,
    ) -> Result<Self, ReproduceError> {
        let check = |m: &TaskModel, which: Modality| {
            let expected = which.columns(joints);
            if m.signals() != expected {
                return Err(ReproduceError::Signals {
                    which,
                    expected: expected.join(","),
                    found: m.signals().join(","),
                });
            }
            Ok(())
        };
        check(theta, Modality::Theta)?;
        check(x, Modality::X)?;
        if steps < 2 {
            return Err(ReproduceError::Steps);
        }
        let t0 = theta.time_range[0].max(x.time_range[0]);
        let t1 = theta.time_range[1].min(x.time_range[1]);
        let times: Vec<f64> = (0..steps)
            .map(|i| t0 + (t1 - t0) * i as f64 / (steps - 1) as f64)
            .collect();
        let rt = theta.regress(&times);
        let rx = x.regress(&times);
        Ok(Self {
            theta: rt.iter().map(|r| r.mean.clone()).collect(),
            w_theta: rt.iter().map(|r| precision(&r.covariance)).collect(),
            x: rx
                .iter()
                .map(|r| Vector3::from_iterator(r.mean.iter().copied()))
                .collect(),
            w_x: rx
                .iter()
                .map(|r| Matrix3::from_iterator(precision(&r.covariance).iter().copied()))
                .collect(),
            times,
            duration_s: None,
            grasp_at: None,
            held_offset_m: None,
            optima: None,
        })
    }

    /// The same trajectories with theta*(t) computed for the demonstrated context whose goal
    /// marker is `goal` (world, m), so that every context reproduced from them shares it.
    pub fn with_optima(mut self, arm: &Arm, goal: Vector3<f64>) -> Self {
        let theta = super::solver::demonstrated_optima(arm, &self, &goal);
        self.optima = Some(Optima { goal, theta });
        self
    }

    /// theta*(t) for the demonstrated context whose goal marker is `goal`: the stored one when
    /// it was computed for that goal (to a nanometre), else computed now.
    pub fn optima_at(&self, arm: &Arm, goal: &Vector3<f64>) -> Cow<'_, [DVector<f64>]> {
        match &self.optima {
            Some(o) if (o.goal - goal).amax() <= 1e-9 => Cow::Borrowed(&o.theta),
            _ => Cow::Owned(super::solver::demonstrated_optima(arm, self, goal)),
        }
    }

    /// The same trajectories played over `duration_s` seconds.
    pub fn with_duration(mut self, duration_s: f64) -> Self {
        self.duration_s = Some(duration_s);
        self
    }

    /// The same trajectories with the grasp at `at` (normalised time, as `times`).
    pub fn with_grasp_at(mut self, at: f64) -> Self {
        self.grasp_at = Some(at);
        self
    }

    /// The same trajectories with the object held at `offset_m` in the hand link's frame after
    /// the grasp.
    pub fn with_held_offset(mut self, offset_m: Vector3<f64>) -> Self {
        self.held_offset_m = Some(offset_m);
        self
    }

    /// Seconds between two time steps, if the duration is known.
    pub fn step_s(&self) -> Option<f64> {
        self.duration_s
            .map(|d| d / (self.times.len().max(2) - 1) as f64)
    }

    /// Number of time steps.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
}
