use super::{
    CovarianceRule, Emissions, Encoding, Gaussian, Gmm, Gmr, GmrComponent, Hmm, LearnError, Points,
    Regression,
};
use crate::data::Sequence;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// The `format` tag of model files this version reads and writes.
pub const MODEL_FORMAT: &str = "imitate-model/1";

/// A mixture as stored in JSON: priors, means (K x D), covariances (K x D x D).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MixtureJson {
    /// pi_k.
    pub priors: Vec<f64>,
    /// mu_k.
    pub means: Vec<Vec<f64>>,
    /// Sigma_k, rows.
    pub covariances: Vec<Vec<Vec<f64>>>,
}

/// The HMM as stored in JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HmmJson {
    /// Pi.
    pub initial: Vec<f64>,
    /// A, rows.
    pub transition: Vec<Vec<f64>>,
}

/// The GMR mixture over [t, signals] and its covariance rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GmrJson {
    /// pi_k used in beta_k(t).
    pub priors: Vec<f64>,
    /// Means over [t, signals].
    pub means: Vec<Vec<f64>>,
    /// Covariances over [t, signals].
    pub covariances: Vec<Vec<Vec<f64>>>,
    /// How Sigma(t) combines the components.
    pub covariance: CovarianceRule,
}

/// One BIC candidate (ARCHITECTURE.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// K.
    pub states: usize,
    /// Total natural-log likelihood of all N samples under the candidate's parameters.
    pub log_likelihood: f64,
    /// (K-1) + K(D + D(D+1)/2).
    pub parameters: usize,
    /// -L + parameters/2 ln N (paper eq. 1).
    pub bic: f64,
}

/// How `recognize` decides acceptance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recognition {
    /// Accept when log_likelihood / rows >= this.
    pub threshold_per_sample: f64,
    /// How the threshold was calibrated, in words.
    pub rule: String,
    /// The calibration scores (per-sample log-likelihoods) it was computed from.
    pub calibration: Vec<f64>,
    /// Scored with each state's posterior predictive given this many demonstrations
    /// ([`Emissions::Predictive`]); absent: with the fitted Gaussians.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predictive: Option<PredictiveJson>,
    /// Each calibration score split by the thirds of its sequence's time span
    /// (`calibration[i]` is the sum of `calibration_thirds[i]`); empty where not computed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub calibration_thirds: Vec<[f64; 3]>,
    /// Accept only when each third of a sequence's score (its terms over the samples in that
    /// third of its time span, per sample of the whole sequence) is at least this; absent:
    /// the whole-sequence threshold alone decides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thresholds_by_third: Option<[f64; 3]>,
}

/// The `recognition.predictive` record: how many demonstrations the states were estimated from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PredictiveJson {
    /// The training demonstrations (n of the Student-t's `nu = n - D + 1`).
    pub demonstrations: usize,
}

impl Recognition {
    /// How the forward algorithm scores sequences for this threshold.
    pub fn scoring(&self) -> Scoring {
        match self.predictive {
            None => Scoring::Fitted,
            Some(p) => Scoring::Predictive {
                demonstrations: p.demonstrations,
            },
        }
    }
}

/// The emissions of one recognition score.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scoring {
    /// The fitted Gaussians.
    Fitted,
    /// Each state's posterior predictive given `demonstrations`.
    Predictive {
        /// The demonstrations the states were estimated from.
        demonstrations: usize,
    },
}

impl Scoring {
    /// The scoring `emissions` gives a model estimated from `demonstrations`.
    pub fn new(emissions: Emissions, demonstrations: usize) -> Self {
        match emissions {
            Emissions::Fitted => Scoring::Fitted,
            Emissions::Predictive => Scoring::Predictive { demonstrations },
        }
    }
}

/// The answer of [`TaskModel::recognize`] for one sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recognized {
    /// Forward-algorithm `ln p(signals | HMM)` of the whole sequence.
    pub log_likelihood: f64,
    /// `log_likelihood / rows`.
    pub per_sample: f64,
    /// `per_sample` split by the thirds of the sequence's time span (they add up to it); all
    /// `-inf` for an impossible sequence.
    pub thirds: [f64; 3],
    /// `per_sample >= threshold_per_sample`, and each third at least its threshold where the
    /// model has [`Recognition::thresholds_by_third`].
    pub accepted: bool,
}

/// The JSON model file of ARCHITECTURE.md, `"format": "imitate-model/1"`, as a record: what
/// a [`TaskModel`] is read from and written as. A record may be invalid; a model may not.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelRecord {
    /// Always [`MODEL_FORMAT`].
    pub format: String,
    /// `t` then the signal names.
    pub columns: Vec<String>,
    /// K.
    pub states: usize,
    /// Which encoding produced the GMR mixture.
    pub encoding: Encoding,
    /// [t_min, t_max] of the training data.
    pub time_range: [f64; 2],
    /// The GMM over the signals: the HMM's emissions.
    pub gmm: MixtureJson,
    /// Pi and A.
    pub hmm: HmmJson,
    /// The regression mixture over [t, signals].
    pub gmr: GmrJson,
    /// The BIC curve.
    pub selection: Vec<Candidate>,
    /// Absolute scalar added to every covariance diagonal at every M step.
    pub regularization: f64,
    /// The covariance floor per signal (smallest standard deviation of each signal in every
    /// state, bounded in the Loewner order at every M step); empty when there was none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub min_std: Vec<f64>,
    /// The acceptance rule of `recognize`.
    pub recognition: Recognition,
}

fn bad(field: impl Into<String>, message: impl Into<String>) -> LearnError {
    LearnError::BadModel {
        field: field.into(),
        message: message.into(),
    }
}

fn matrix(rows: &[Vec<f64>], d: usize, field: &str) -> Result<DMatrix<f64>, LearnError> {
    if rows.len() != d || rows.iter().any(|r| r.len() != d) {
        return Err(bad(field, format!("expected a {d} x {d} matrix")));
    }
    Ok(DMatrix::from_fn(d, d, |r, c| rows[r][c]))
}

fn check_mixture(
    m: &MixtureJson,
    k: usize,
    d: usize,
    name: &str,
) -> Result<Vec<Gaussian>, LearnError> {
    if m.priors.len() != k || m.means.len() != k || m.covariances.len() != k {
        return Err(bad(
            name,
            format!("expected {k} priors, means and covariances"),
        ));
    }
    if m.priors.iter().any(|p| !p.is_finite() || *p < 0.0)
        || (m.priors.iter().sum::<f64>() - 1.0).abs() > 1e-6
    {
        return Err(bad(
            format!("{name}.priors"),
            "must be non-negative and sum to 1",
        ));
    }
    (0..k)
        .map(|i| {
            if m.means[i].len() != d || m.means[i].iter().any(|v| !v.is_finite()) {
                return Err(bad(
                    format!("{name}.means[{i}]"),
                    format!("expected {d} finite numbers"),
                ));
            }
            let field = format!("{name}.covariances[{i}]");
            let cov = matrix(&m.covariances[i], d, &field)?;
            if (&cov - cov.transpose()).amax() > 1e-9 * cov.amax().max(1e-300) {
                return Err(bad(field, "not symmetric"));
            }
            Gaussian::new(DVector::from_column_slice(&m.means[i]), cov)
                .ok_or_else(|| bad(field, "not positive definite"))
        })
        .collect()
}

/// Priors, means and covariance rows, as stored in JSON.
type MixtureRows = (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<Vec<f64>>>);

fn to_json(
    priors: &[f64],
    comps: impl Iterator<Item = (DVector<f64>, DMatrix<f64>)>,
) -> MixtureRows {
    let (means, covs) = comps
        .map(|(m, c)| {
            (
                m.iter().copied().collect(),
                c.row_iter().map(|r| r.iter().copied().collect()).collect(),
            )
        })
        .unzip();
    (priors.to_vec(), means, covs)
}

impl MixtureJson {
    /// From a fitted mixture.
    pub fn from_gmm(gmm: &Gmm) -> Self {
        let (priors, means, covariances) = to_json(
            gmm.priors(),
            gmm.components()
                .iter()
                .map(|c| (c.mean().clone(), c.covariance().clone())),
        );
        Self {
            priors,
            means,
            covariances,
        }
    }
}

impl GmrJson {
    /// From GMR components.
    pub fn from_components(comps: &[GmrComponent], rule: CovarianceRule) -> Self {
        let priors: Vec<f64> = comps.iter().map(|c| c.prior).collect();
        let (priors, means, covariances) = to_json(
            &priors,
            comps.iter().map(|c| (c.mean.clone(), c.covariance.clone())),
        );
        Self {
            priors,
            means,
            covariances,
            covariance: rule,
        }
    }
}

/// A learned task model, valid by construction: made from a [`ModelRecord`] that passed every
/// check (shapes, probabilities, positive definite covariances), with its emission mixture, HMM
/// and regression built once. Built by [`fit_task`](super::fit_task) or loaded with
/// [`TaskModel::from_json`]; reads as its record.
#[derive(Debug, Clone, Deserialize)]
#[serde(try_from = "ModelRecord")]
pub struct TaskModel {
    record: ModelRecord,
    emissions: Gmm,
    hmm: Hmm,
    regression: Gmr,
}

impl TryFrom<ModelRecord> for TaskModel {
    type Error = LearnError;
    fn try_from(record: ModelRecord) -> Result<Self, LearnError> {
        let (emissions, hmm, regression) = record.build()?;
        Ok(Self {
            record,
            emissions,
            hmm,
            regression,
        })
    }
}

impl std::ops::Deref for TaskModel {
    type Target = ModelRecord;
    fn deref(&self) -> &ModelRecord {
        &self.record
    }
}

impl PartialEq for TaskModel {
    fn eq(&self, other: &Self) -> bool {
        self.record == other.record
    }
}

impl Serialize for TaskModel {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.record.serialize(s)
    }
}

impl ModelRecord {
    /// Checks shapes, probabilities and positive definiteness, and builds the emission
    /// mixture, the HMM and the regression the checked record describes.
    fn build(&self) -> Result<(Gmm, Hmm, Gmr), LearnError> {
        let k = self.states;
        if k == 0 {
            return Err(bad("states", "must be at least 1"));
        }
        if self.columns.first().map(String::as_str) != Some("t") || self.columns.len() < 2 {
            return Err(bad(
                "columns",
                "must be `t` followed by at least one signal",
            ));
        }
        let d = self.columns.len() - 1;
        let emissions = check_mixture(&self.gmm, k, d, "gmm")?;
        let gmr = MixtureJson {
            priors: self.gmr.priors.clone(),
            means: self.gmr.means.clone(),
            covariances: self.gmr.covariances.clone(),
        };
        check_mixture(&gmr, k, d + 1, "gmr")?;
        if self.hmm.initial.len() != k
            || self.hmm.transition.len() != k
            || self.hmm.transition.iter().any(|r| r.len() != k)
        {
            return Err(bad(
                "hmm",
                format!("expected {k} initial probabilities and a {k} x {k} transition matrix"),
            ));
        }
        let stochastic = |v: &[f64]| {
            v.iter().all(|p| p.is_finite() && *p >= 0.0)
                && (v.iter().sum::<f64>() - 1.0).abs() < 1e-6
        };
        if !stochastic(&self.hmm.initial) {
            return Err(bad("hmm.initial", "must be non-negative and sum to 1"));
        }
        if let Some(i) = self.hmm.transition.iter().position(|r| !stochastic(r)) {
            return Err(bad(
                format!("hmm.transition[{i}]"),
                "must be non-negative and sum to 1",
            ));
        }
        if !(self.time_range[0].is_finite()
            && self.time_range[1].is_finite()
            && self.time_range[0] <= self.time_range[1])
        {
            return Err(bad(
                "time_range",
                "must be [t_min, t_max] with t_min <= t_max",
            ));
        }
        if !self.regularization.is_finite() || self.regularization < 0.0 {
            return Err(bad("regularization", "must be a non-negative number"));
        }
        if !(self.min_std.is_empty() || self.min_std.len() == self.columns.len() - 1)
            || self.min_std.iter().any(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err(bad(
                "min_std",
                "must be empty or one non-negative number per signal",
            ));
        }
        if self.recognition.threshold_per_sample.is_nan() {
            return Err(bad("recognition.threshold_per_sample", "must be a number"));
        }
        if self
            .recognition
            .thresholds_by_third
            .is_some_and(|t| t.iter().any(|v| v.is_nan()))
        {
            return Err(bad(
                "recognition.thresholds_by_third",
                "must be three numbers",
            ));
        }
        if self
            .recognition
            .predictive
            .is_some_and(|p| p.demonstrations == 0)
        {
            return Err(bad(
                "recognition.predictive.demonstrations",
                "must be at least 1",
            ));
        }
        let joint = (0..k)
            .map(|c| GmrComponent {
                prior: self.gmr.priors[c],
                mean: DVector::from_column_slice(&self.gmr.means[c]),
                covariance: DMatrix::from_fn(d + 1, d + 1, |r, q| self.gmr.covariances[c][r][q]),
            })
            .collect();
        let regression = Gmr::new(joint, 0, self.gmr.covariance).map_err(|e| bad("gmr", e))?;
        Ok((
            Gmm::new(self.gmm.priors.clone(), emissions),
            Hmm::new(self.hmm.initial.clone(), self.hmm.transition.clone()),
            regression,
        ))
    }
}

impl TaskModel {
    /// Parses and validates a model file's text.
    pub fn from_json(text: &str) -> Result<Self, LearnError> {
        let value: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| bad("(file)", format!("not valid JSON: {e}")))?;
        match value.get("format").and_then(|f| f.as_str()) {
            Some(MODEL_FORMAT) => {}
            Some(other) => return Err(bad("format", format!("`{other}` is not `{MODEL_FORMAT}`"))),
            None => return Err(bad("format", format!("missing; expected `{MODEL_FORMAT}`"))),
        }
        let record: ModelRecord =
            serde_json::from_value(value).map_err(|e| bad("(file)", e.to_string()))?;
        Self::try_from(record)
    }

    /// The model as pretty JSON (numbers in shortest round-trip form).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.record).expect("a model always serialises") + "\n"
    }

    /// True when the BIC sweep tried more than one K and chose the largest: its curve has no
    /// minimum inside the sweep, so a larger `max_states` might score better still.
    pub fn bic_at_sweep_edge(&self) -> bool {
        self.selection.len() > 1
            && self.selection.iter().map(|c| c.states).max() == Some(self.states)
    }

    /// Signal names (without `t`).
    pub fn signals(&self) -> &[String] {
        &self.columns[1..]
    }

    /// The emission mixture.
    pub fn emissions(&self) -> &Gmm {
        &self.emissions
    }

    /// The HMM.
    pub fn hmm_model(&self) -> &Hmm {
        &self.hmm
    }

    /// The regression on time.
    pub fn regression(&self) -> &Gmr {
        &self.regression
    }

    /// Scores sequences by the forward algorithm and applies the acceptance threshold.
    ///
    /// `columns` is the file's header (with `t`); it must equal the model's.
    pub fn recognize(
        &self,
        file: &str,
        columns: &[String],
        seq: &Sequence,
    ) -> Result<Recognized, LearnError> {
        if columns != self.columns.as_slice() {
            return Err(LearnError::ColumnMismatch {
                file: file.into(),
                found: columns.to_vec(),
                expected: self.columns.clone(),
            });
        }
        let (ll, thirds) =
            sequence_scores(&self.emissions, &self.hmm, seq, self.recognition.scoring());
        let per_sample = ll / seq.len() as f64;
        let thirds = thirds.unwrap_or([f64::NEG_INFINITY; 3]);
        let by_third = self
            .recognition
            .thresholds_by_third
            .is_none_or(|t| thirds.iter().zip(t).all(|(v, t)| *v >= t));
        Ok(Recognized {
            log_likelihood: ll,
            per_sample,
            thirds,
            accepted: per_sample >= self.recognition.threshold_per_sample && by_third,
        })
    }

    /// `steps` times evenly spaced over the model's time range, both ends included (its start
    /// alone for one step): what `imitate regress --steps` regresses at.
    pub fn even_times(&self, steps: usize) -> Vec<f64> {
        let [t0, t1] = self.time_range;
        (0..steps)
            .map(|i| {
                if steps == 1 {
                    t0
                } else {
                    t0 + (t1 - t0) * i as f64 / (steps - 1) as f64
                }
            })
            .collect()
    }

    /// GMR at each time: desired signals and Sigma(t).
    pub fn regress(&self, times: &[f64]) -> Vec<Regression> {
        times
            .iter()
            .map(|&t| self.regression.condition(t))
            .collect()
    }

    /// How much looser the task is at its start than at its end: the mean of trace Sigma(t)
    /// from GMR over the first third of the time range divided by its mean over the last third
    /// (at 300 evenly spaced times). Above 1 when the states read as the paper's phases, a
    /// loose approach and a tight grasp and placing (paper Fig. 2 and 7).
    pub fn spread_ratio(&self) -> f64 {
        let [t0, t1] = self.time_range;
        let n = 300;
        let times: Vec<f64> = (0..n)
            .map(|i| t0 + (t1 - t0) * (i as f64 + 0.5) / n as f64)
            .collect();
        let traces: Vec<f64> = self
            .regress(&times)
            .iter()
            .map(|r| r.covariance.trace())
            .collect();
        let third = n / 3;
        let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
        mean(&traces[..third]) / mean(&traces[n - third..])
    }
}

/// `ln p(X | HMM)` of a sequence with the GMM's states as emissions, and the per-sample score
/// split by the thirds of its time span: entry j of the second is the sum of the forward
/// algorithm's terms `ln p(x_t | x_1..x_{t-1})` over the samples whose time lies in the j-th
/// third of [t_first, t_last], divided by the sequence's length, so the three add up to the
/// first divided by the length. `None` for the thirds of an impossible sequence.
pub(crate) fn sequence_scores(
    gmm: &Gmm,
    hmm: &Hmm,
    seq: &Sequence,
    scoring: Scoring,
) -> (f64, Option<[f64; 3]>) {
    let (ll, steps) = hmm.log_likelihood_and_steps(&emission_table(gmm, seq, scoring));
    if !ll.is_finite() {
        return (ll, None);
    }
    let (t0, t1) = (seq.times[0], seq.times[seq.times.len() - 1]);
    let mut thirds = [0.0; 3];
    for (t, v) in seq.times.iter().zip(&steps) {
        let j = if t1 > t0 {
            ((3.0 * (t - t0) / (t1 - t0)) as usize).min(2)
        } else {
            0
        };
        thirds[j] += v;
    }
    (ll, Some(thirds.map(|v| v / seq.len() as f64)))
}

/// The log-emission table of a sequence under `scoring`.
fn emission_table(gmm: &Gmm, seq: &Sequence, scoring: Scoring) -> Vec<f64> {
    let pts = Points::new(seq.values.clone(), seq.dim);
    match scoring {
        Scoring::Fitted => super::hmm::emission_table(gmm, &pts),
        Scoring::Predictive { demonstrations } => {
            super::predictive_emission_table(gmm, &pts, demonstrations)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{Dataset, Sequence};
    use crate::learn::{Encoding, Gaussian, LearnParams, fit_task};
    use nalgebra::{DMatrix, DVector};

    /// Five demonstrations of one signal on [0, 1]: the mean path `t` plus an offset per
    /// demonstration of `loose` before t = 1/2 and of `tight` after.
    fn two_phases(loose: f64, tight: f64) -> Dataset {
        let offsets = [-2.0, -1.0, 0.0, 1.0, 2.0];
        let sequences = offsets
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let times: Vec<f64> = (0..60).map(|n| n as f64 / 59.0).collect();
                let values = times
                    .iter()
                    .map(|t| t + o * if *t < 0.5 { loose } else { tight })
                    .collect();
                Sequence::new(format!("d{i}"), times, values, 1)
            })
            .collect();
        Dataset {
            columns: vec!["x1".into()],
            sequences,
        }
    }

    fn fitted(data: &Dataset, states: usize) -> TaskModel {
        let params = LearnParams {
            states: Some(states),
            encoding: Encoding::Joint,
            ..LearnParams::default()
        }
        .check()
        .unwrap();
        fit_task(data, &params, &()).unwrap().model
    }

    #[test]
    fn one_state_has_the_same_spread_everywhere() {
        // A single Gaussian on [t, x] conditions to one covariance at every t: ratio 1.
        let m = fitted(&two_phases(0.05, 0.005), 1);
        assert!(
            (m.spread_ratio() - 1.0).abs() < 1e-12,
            "{}",
            m.spread_ratio()
        );
    }

    #[test]
    fn a_loose_start_and_a_tight_end_read_as_phases() {
        // Across demonstrations the sd is 0.071 before the middle and a tenth of it after: the
        // variances differ 100-fold, and two states show most of it; with the same spread in
        // both halves they show none.
        let m = fitted(&two_phases(0.05, 0.005), 2);
        let r = m.spread_ratio();
        assert!(r > 10.0, "{r}");
        let flat = fitted(&two_phases(0.02, 0.02), 2).spread_ratio();
        assert!((0.5..2.0).contains(&flat), "{flat}");
    }

    /// Two states (the signals' encoding), scored by each state's posterior predictive.
    fn predictive_with_two_states(data: &Dataset) -> TaskModel {
        let params = LearnParams {
            states: Some(2),
            recognition: Emissions::Predictive,
            ..LearnParams::default()
        }
        .check()
        .unwrap();
        fit_task(data, &params, &()).unwrap().model
    }

    #[test]
    fn a_predictive_model_round_trips_and_scores_its_own_training_data_as_calibrated() {
        let data = two_phases(0.05, 0.005);
        let m = predictive_with_two_states(&data);
        assert_eq!(
            m.recognition.scoring(),
            Scoring::Predictive { demonstrations: 5 }
        );
        let text = serde_json::to_string(&*m).unwrap();
        let back: TaskModel = serde_json::from_str(&text).unwrap();
        assert_eq!(serde_json::to_string(&*back).unwrap(), text);
        // The full model scores each training sequence at least as well as the fold that left
        // it out, under the same emissions.
        let columns = vec!["t".to_string(), "x1".to_string()];
        for (seq, loo) in data.sequences.iter().zip(&m.recognition.calibration) {
            let r = back.recognize("d", &columns, seq).unwrap();
            assert!(r.per_sample >= loo - 1e-9, "{} < {loo}", r.per_sample);
        }
        let bad = text.replace("\"demonstrations\":5", "\"demonstrations\":0");
        assert_ne!(bad, text);
        let e = serde_json::from_str::<TaskModel>(&bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("recognition.predictive.demonstrations"), "{e}");
    }

    #[test]
    fn score_thirds_are_the_closed_form_terms_of_a_one_state_model() {
        // With one state every forward term is ln N(x_t; 0, 1): nine samples at t = 0..8 fall
        // in the thirds {0, 1, 2}, {3, 4, 5}, {6, 7, 8} of [0, 8].
        let gmm = Gmm::new(
            vec![1.0],
            vec![Gaussian::new(DVector::from_element(1, 0.0), DMatrix::identity(1, 1)).unwrap()],
        );
        let hmm = Hmm::new(vec![1.0], vec![vec![1.0]]);
        let values: Vec<f64> = (0..9).map(|i| 0.3 * i as f64 - 1.0).collect();
        let times: Vec<f64> = (0..9).map(f64::from).collect();
        let seq = Sequence::new("s", times, values.clone(), 1);
        let ln_n = |x: f64| -0.5 * (2.0 * std::f64::consts::PI).ln() - 0.5 * x * x;
        let third =
            |r: std::ops::Range<usize>| values[r].iter().map(|x| ln_n(*x)).sum::<f64>() / 9.0;
        let (ll, thirds) = sequence_scores(&gmm, &hmm, &seq, Scoring::Fitted);
        let thirds = thirds.unwrap();
        for (got, want) in thirds.iter().zip([third(0..3), third(3..6), third(6..9)]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        let whole: f64 = values.iter().map(|x| ln_n(*x)).sum();
        assert!((ll - whole).abs() < 1e-12);
        assert!((thirds.iter().sum::<f64>() - whole / 9.0).abs() < 1e-12);
    }

    #[test]
    fn a_sequence_that_leaves_the_tight_phase_is_rejected_by_its_thirds() {
        // Five demonstrations hold one level before the middle, 0.5 apart per unit of offset,
        // and another after, 0.005 apart: the leave-one-out scores spread widely with the loose
        // level, and so the whole score's margin. The probe holds the loose level's mean, then
        // runs 0.05 off the tight one, where every demonstration stayed within 0.01: its whole
        // score passes, its last third does not.
        let level = |o: f64, t: f64| if t < 0.5 { 0.5 * o } else { 1.0 + 0.005 * o };
        let times: Vec<f64> = (0..60).map(|n| n as f64 / 59.0).collect();
        let sequences = [-2.0, -1.0, 0.0, 1.0, 2.0]
            .iter()
            .map(|o| {
                let values = times.iter().map(|t| level(*o, *t)).collect();
                Sequence::new(format!("d{o}"), times.clone(), values, 1)
            })
            .collect();
        let data = Dataset {
            columns: vec!["x1".into()],
            sequences,
        };
        let m = predictive_with_two_states(&data);
        let by_third = m
            .recognition
            .thresholds_by_third
            .expect("thresholds by third");
        let values = times
            .iter()
            .map(|t| if *t < 0.5 { 0.0 } else { 1.05 })
            .collect();
        let probe = Sequence::new("probe", times.clone(), values, 1);
        let columns = vec!["t".to_string(), "x1".to_string()];
        let r = m.recognize("probe", &columns, &probe).unwrap();
        assert!(r.per_sample >= m.recognition.threshold_per_sample, "{r:?}");
        assert!(r.thirds[2] < by_third[2], "{r:?} {by_third:?}");
        assert!(!r.accepted);
        // 0.01 off, the demonstrations' own range, it is accepted.
        let near = times
            .iter()
            .map(|t| if *t < 0.5 { 0.0 } else { 1.01 })
            .collect();
        let near = Sequence::new("near", times, near, 1);
        assert!(m.recognize("near", &columns, &near).unwrap().accepted);
    }
}
