//! The learning core (paper section III-A): k-means, GMM by EM, BIC model selection, an HMM over
//! the GMM states, recognition by the forward algorithm, and GMR on time.
//!
//! Pure numerics: nothing here touches files, rapier or rerun. [`fit_task`] runs the whole chain
//! on a [`Dataset`](crate::data::Dataset) and returns a [`TaskModel`], the JSON model file of
//! ARCHITECTURE.md.

mod em_pass;
mod error;
mod fit;
mod gaussian;
mod gmm;
mod gmr;
mod hmm;
mod kmeans;
mod model;
mod params;
mod points;
mod predictive;
mod select;

pub use error::LearnError;
pub use fit::{Learned, fit_task};
pub use gaussian::{Gaussian, log_sum_exp};
pub use gmm::{CheckedGmmParams, Gmm, GmmFit, GmmParams, floor_covariance};
pub use gmr::{CovarianceRule, Gmr, GmrComponent, Regression};
pub use hmm::{BaumWelchParams, Hmm, HmmFit, Posteriors};
pub use kmeans::{KMeans, KMeansParams};
pub use model::{
    Candidate, MODEL_FORMAT, MixtureJson, ModelRecord, Recognition, Recognized, TaskModel,
};
pub use params::{
    Checked, CheckedParams, Encoding, KMEANS_RESTARTS, LearnParams, ParamError, RESTARTS, STATES,
};
pub use points::Points;
pub use predictive::{Emissions, Predictive, predictive_emission_table};
pub use select::{Selection, SelectionParams, free_parameters};

#[cfg(test)]
mod proptests;
