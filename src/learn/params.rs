//! The learning settings, their defaults and their ranges, in one place: the scenario schema
//! (`[learning]`) and `imitate learn` take them from here, and [`LearnParams::check`] turns them
//! into the [`CheckedParams`] that alone can fit (linfa's `ParamGuard` pattern).

use super::{CovarianceRule, Emissions};
use serde::{Deserialize, Serialize};
use std::ops::RangeInclusive;
use thiserror::Error;

/// The state counts the BIC sweep may try: the paper's 1..15.
pub const STATES: RangeInclusive<usize> = 1..=15;
/// EM restarts per K.
pub const RESTARTS: RangeInclusive<usize> = 1..=50;
/// k-means++ seedings behind each EM restart.
pub const KMEANS_RESTARTS: RangeInclusive<usize> = 1..=50;

/// Where the time dimension enters the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Encoding {
    /// The paper's: GMM over the signals, HMM over its states, time moments of each state from
    /// the HMM's forward-backward posteriors (default).
    #[default]
    Hmm,
    /// GMM fitted directly on [t, signals]; its signal marginals are the HMM's emissions.
    Joint,
}

/// Settings of [`fit_task`](super::fit_task); the defaults are `imitate learn`'s and the
/// scenario's `[learning]` defaults.
#[derive(Debug, Clone)]
pub struct LearnParams {
    /// Largest K of the BIC sweep (default 15).
    pub max_states: usize,
    /// Fixed K instead of a sweep (default `None`).
    pub states: Option<usize>,
    /// EM restarts per K (default 5).
    pub restarts: usize,
    /// k-means++ seedings behind each EM restart's initialisation (default 3).
    pub kmeans_restarts: usize,
    /// Seed of every random stream (default 0).
    pub seed: u64,
    /// Encoding (default [`Encoding::Hmm`]).
    pub encoding: Encoding,
    /// GMR covariance rule (default [`CovarianceRule::Linear`]).
    pub covariance: CovarianceRule,
    /// Regularisation as a fraction of the mean per-signal variance (default 1e-4).
    pub regularization_factor: f64,
    /// EM and Baum-Welch tolerance on the mean log-likelihood gain per sample (default 1e-6).
    pub tolerance: f64,
    /// EM iteration cap (default 500).
    pub max_iterations: usize,
    /// Smallest standard deviation of each signal in every state (the covariance floor of
    /// [`floor_covariance`](super::floor_covariance)): one value for every signal, one per
    /// signal, or empty for none (default).
    pub min_std: Vec<f64>,
    /// The emissions recognition scores with (default [`Emissions::Fitted`]).
    pub recognition: Emissions,
}

impl Default for LearnParams {
    fn default() -> Self {
        Self {
            max_states: 15,
            states: None,
            restarts: 5,
            kmeans_restarts: 3,
            seed: 0,
            encoding: Encoding::Hmm,
            covariance: CovarianceRule::Linear,
            regularization_factor: 1e-4,
            tolerance: 1e-6,
            max_iterations: 500,
            min_std: Vec::new(),
            recognition: Emissions::Fitted,
        }
    }
}

impl std::str::FromStr for Encoding {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "hmm" => Ok(Encoding::Hmm),
            "joint" => Ok(Encoding::Joint),
            _ => Err(format!("{s:?}: expected hmm or joint")),
        }
    }
}

/// A learning setting out of its range.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{name} = {value}: expected {expected}")]
pub struct ParamError {
    /// The field of the settings.
    pub name: &'static str,
    /// Its value.
    pub value: String,
    /// What it must be.
    pub expected: String,
}

/// Settings that passed their `check` ([`LearnParams::check`], [`GmmParams::check`]): the
/// only form a fit takes, so that a fit never starts from settings out of range. Made only by
/// the checks; reads as the settings.
///
/// [`GmmParams::check`]: super::GmmParams::check
#[derive(Debug, Clone)]
pub struct Checked<T>(pub(in crate::learn) T);

impl<T> std::ops::Deref for Checked<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

/// [`LearnParams`] that passed [`LearnParams::check`]: what [`fit_task`](super::fit_task) takes.
pub type CheckedParams = Checked<LearnParams>;

impl LearnParams {
    /// The settings, checked against their ranges: K in [`STATES`] (the sweep's largest and a
    /// fixed one), restarts in [`RESTARTS`] and [`KMEANS_RESTARTS`], a positive tolerance and
    /// iteration cap, a non-negative regularisation and covariance floor.
    pub fn check(self) -> Result<CheckedParams, ParamError> {
        let out_of = |name, value: String, expected: String| {
            Err(ParamError {
                name,
                value,
                expected,
            })
        };
        let range = |r: &RangeInclusive<usize>| format!("between {} and {}", r.start(), r.end());
        for (name, v, r) in [
            ("max_states", self.max_states, &STATES),
            ("states", self.states.unwrap_or(1), &STATES),
            ("restarts", self.restarts, &RESTARTS),
            ("kmeans_restarts", self.kmeans_restarts, &KMEANS_RESTARTS),
        ] {
            if !r.contains(&v) {
                return out_of(name, v.to_string(), range(r));
            }
        }
        if self.max_iterations == 0 {
            return out_of("max_iterations", "0".into(), "at least 1".into());
        }
        let f = self.regularization_factor;
        if !(f.is_finite() && f >= 0.0) {
            return out_of(
                "regularization_factor",
                f.to_string(),
                "a non-negative number".into(),
            );
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return out_of(
                "tolerance",
                self.tolerance.to_string(),
                "a positive number, the mean log-likelihood gain per sample at which EM stops"
                    .into(),
            );
        }
        if let Some(v) = self.min_std.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return out_of("min_std", v.to_string(), "a non-negative number".into());
        }
        Ok(Checked(self))
    }

    /// The units of progress [`fit_task`](super::fit_task) reports on `sequences`
    /// demonstrations: one per (K, restart) fit of the sweep, one per leave-one-out fold.
    pub fn work_units(&self, sequences: usize) -> u64 {
        let candidates = self.states.map_or(self.max_states, |_| 1);
        let folds = if sequences >= 3 { sequences } else { 0 };
        (candidates * self.restarts.max(1) + folds) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_pass_their_own_check() {
        let p = LearnParams::default().check().unwrap();
        assert_eq!((p.max_states, p.restarts, p.kmeans_restarts), (15, 5, 3));
    }

    #[test]
    fn each_setting_out_of_range_is_named() {
        let bad = |p: LearnParams| p.check().unwrap_err().name;
        let d = LearnParams::default;
        assert_eq!(
            bad(LearnParams {
                max_states: 0,
                ..d()
            }),
            "max_states"
        );
        assert_eq!(
            bad(LearnParams {
                max_states: 16,
                ..d()
            }),
            "max_states"
        );
        assert_eq!(
            bad(LearnParams {
                states: Some(0),
                ..d()
            }),
            "states"
        );
        assert_eq!(bad(LearnParams { restarts: 0, ..d() }), "restarts");
        assert_eq!(
            bad(LearnParams {
                kmeans_restarts: 0,
                ..d()
            }),
            "kmeans_restarts"
        );
        assert_eq!(
            bad(LearnParams {
                max_iterations: 0,
                ..d()
            }),
            "max_iterations"
        );
        assert_eq!(
            bad(LearnParams {
                regularization_factor: -1.0,
                ..d()
            }),
            "regularization_factor"
        );
        for t in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
            assert_eq!(
                bad(LearnParams {
                    tolerance: t,
                    ..d()
                }),
                "tolerance"
            );
        }
        assert_eq!(
            bad(LearnParams {
                min_std: vec![0.1, -0.1],
                ..d()
            }),
            "min_std"
        );
        let e = LearnParams {
            kmeans_restarts: 0,
            ..d()
        }
        .check()
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "kmeans_restarts = 0: expected between 1 and 50"
        );
    }

    #[test]
    fn encodings_parse_by_their_file_names() {
        assert_eq!("hmm".parse::<Encoding>(), Ok(Encoding::Hmm));
        assert_eq!("joint".parse::<Encoding>(), Ok(Encoding::Joint));
        assert!("HMM".parse::<Encoding>().is_err());
    }
}
