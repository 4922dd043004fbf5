use super::hmm::emission_table;
use super::model::{GmrJson, HmmJson, PredictiveJson, Scoring, sequence_scores};
use super::{
    BaumWelchParams, Candidate, CheckedGmmParams, CheckedParams, Emissions, Encoding, GmmParams,
    GmrComponent, Hmm, LearnError, LearnParams, MODEL_FORMAT, MixtureJson, ModelRecord, Points,
    Recognition, Selection, SelectionParams, TaskModel,
};
use crate::data::Dataset;
use crate::progress::Progress;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// What [`fit_task`] returns: the model and what the sweep left out.
#[derive(Debug, Clone)]
pub struct Learned {
    /// The model file's content.
    pub model: TaskModel,
    /// K values skipped because their parameter count reaches N.
    pub skipped: Vec<usize>,
}

/// The whole of paper section III-A on one modality: BIC over GMMs, HMM by Baum-Welch, time
/// moments, GMR mixture, recognition threshold.
///
/// States are renumbered by increasing time mean, so state 0 is the first phase of the task.
pub fn fit_task(
    data: &Dataset,
    params: &CheckedParams,
    progress: &dyn Progress,
) -> Result<Learned, LearnError> {
    let params: &LearnParams = params;
    let min_std = signal_floor(&params.min_std, data.dim())?;
    let pooled = pool(data, params.encoding);
    for (column, v) in data.columns.iter().zip(signal_variances(data)) {
        if v.is_nan() || v <= 0.0 {
            return Err(LearnError::ZeroVariance {
                column: column.clone(),
            });
        }
    }
    let var = pooled.variance();
    let regularization = params.regularization_factor * var.iter().sum::<f64>() / var.len() as f64;
    let gmm_params = em_settings(params, regularization, &min_std)?;
    let selection_params = SelectionParams {
        max_states: params.max_states,
        states: params.states,
        gmm: gmm_params.clone(),
    };
    let selection = Selection::run(&pooled, &selection_params, progress)?;
    let chosen = selection.chosen();
    let k = chosen.states;

    let encoded = encode(data, &chosen.fit.gmm, params, regularization);
    let order = time_order(&encoded.gmr);
    let gmm = encoded.emissions.permuted(&order);
    let hmm = encoded.hmm.permuted(&order);
    let gmr: Vec<GmrComponent> = order.iter().map(|&i| encoded.gmr[i].clone()).collect();

    let recognition = calibrate(
        data,
        params,
        &gmm_params,
        &chosen.fit.gmm,
        &gmm,
        &hmm,
        progress,
    );
    let model = TaskModel::try_from(ModelRecord {
        format: MODEL_FORMAT.into(),
        columns: std::iter::once("t".to_string())
            .chain(data.columns.iter().cloned())
            .collect(),
        states: k,
        encoding: params.encoding,
        time_range: data.time_range(),
        gmm: MixtureJson::from_gmm(&gmm),
        hmm: HmmJson {
            initial: hmm.initial().to_vec(),
            transition: hmm.transition(),
        },
        gmr: GmrJson::from_components(&gmr, params.covariance),
        selection: candidates(&selection),
        regularization,
        min_std,
        recognition,
    })?;
    Ok(Learned {
        model,
        skipped: selection.skipped,
    })
}

/// The EM settings every candidate K shares: the learning settings, the regularisation and
/// the covariance floor (none on the time column of the joint encoding).
fn em_settings(
    params: &LearnParams,
    regularization: f64,
    min_std: &[f64],
) -> Result<CheckedGmmParams, LearnError> {
    Ok(GmmParams {
        restarts: params.restarts,
        kmeans_restarts: params.kmeans_restarts,
        max_iterations: params.max_iterations,
        tolerance: params.tolerance,
        regularization,
        seed: params.seed,
        min_std: match (params.encoding, min_std.is_empty()) {
            (_, true) => Vec::new(),
            (Encoding::Hmm, false) => min_std.to_vec(),
            (Encoding::Joint, false) => std::iter::once(0.0)
                .chain(min_std.iter().copied())
                .collect(),
        },
        ..GmmParams::default()
    }
    .check()?)
}

/// The BIC sweep's candidates as the model file records them.
fn candidates(selection: &Selection) -> Vec<Candidate> {
    selection
        .candidates
        .iter()
        .map(|c| Candidate {
            states: c.states,
            log_likelihood: c.fit.log_likelihood,
            parameters: c.parameters,
            bic: c.bic,
        })
        .collect()
}

/// The floor per signal: `min_std` broadcast from one value, or checked to have one per signal.
fn signal_floor(min_std: &[f64], d: usize) -> Result<Vec<f64>, LearnError> {
    let bad = |message: String| LearnError::BadParameter {
        name: "min_std",
        message,
    };
    match min_std.len() {
        0 => Ok(Vec::new()),
        1 => Ok(vec![min_std[0]; d]),
        n if n == d => Ok(min_std.to_vec()),
        n => Err(bad(format!(
            "{n} values for {d} signals; give one value for all or one per signal"
        ))),
    }
}

/// Per-signal variance over all samples of all sequences.
fn signal_variances(data: &Dataset) -> Vec<f64> {
    Points::new(
        data.sequences
            .iter()
            .flat_map(|s| s.values.iter().copied())
            .collect(),
        data.dim(),
    )
    .variance()
}

/// All samples stacked: signals only (`Hmm`) or [t, signals] (`Joint`).
fn pool(data: &Dataset, encoding: Encoding) -> Points {
    match encoding {
        Encoding::Hmm => Points::new(
            data.sequences
                .iter()
                .flat_map(|s| s.values.iter().copied())
                .collect(),
            data.dim(),
        ),
        Encoding::Joint => Points::new(
            data.sequences
                .iter()
                .flat_map(|s| {
                    (0..s.len()).flat_map(move |n| {
                        std::iter::once(s.times[n]).chain(s.row(n).iter().copied())
                    })
                })
                .collect(),
            data.dim() + 1,
        ),
    }
}

struct Encoded {
    emissions: super::Gmm,
    hmm: Hmm,
    gmr: Vec<GmrComponent>,
}

/// HMM over the GMM's states and the mixture over [t, signals] for regression.
fn encode(data: &Dataset, fitted: &super::Gmm, params: &LearnParams, reg: f64) -> Encoded {
    let d = data.dim();
    let emissions = match params.encoding {
        Encoding::Hmm => fitted.clone(),
        Encoding::Joint => {
            let keep: Vec<usize> = (1..=d).collect();
            fitted
                .marginal(&keep)
                .expect("a marginal of a positive definite covariance is positive definite")
        }
    };
    let tables: Vec<Vec<f64>> = data
        .sequences
        .iter()
        .map(|s| emission_table(&emissions, &Points::new(s.values.clone(), s.dim)))
        .collect();
    let bw = BaumWelchParams {
        tolerance: params.tolerance,
        ..Default::default()
    };
    let hmm = Hmm::baum_welch(Hmm::uniform(emissions.states()), &tables, &bw).hmm;
    let gmr = match params.encoding {
        Encoding::Joint => fitted
            .priors()
            .iter()
            .zip(fitted.components())
            .map(|(p, c)| GmrComponent {
                prior: *p,
                mean: c.mean().clone(),
                covariance: c.covariance().clone(),
            })
            .collect(),
        Encoding::Hmm => time_moments(data, &emissions, &hmm, &tables, reg),
    };
    Encoded {
        emissions,
        hmm,
        gmr,
    }
}

/// Time mean, time variance and time/signal covariances of each state, weighted by the HMM's
/// state posteriors gamma_t(k) on the training sequences; the signal block stays the GMM's.
///
/// The assembled (1+D) matrix must be positive definite: its Schur complement
/// `S_tt - S_tx S_xx^-1 S_xt` must stay positive. Where it would not (posterior weights differ
/// from the GMM's responsibilities, so nothing guarantees it), S_tx is shrunk towards 0 so that
/// the complement keeps 1e-3 of S_tt.
fn time_moments(
    data: &Dataset,
    gmm: &super::Gmm,
    hmm: &Hmm,
    tables: &[Vec<f64>],
    reg: f64,
) -> Vec<GmrComponent> {
    let (k, d) = (gmm.states(), data.dim());
    let posteriors: Vec<Vec<f64>> = tables.iter().map(|t| hmm.posteriors(t).gamma).collect();
    let total: f64 = data.samples() as f64;
    let all_t: Vec<f64> = data
        .sequences
        .iter()
        .flat_map(|s| s.times.iter().copied())
        .collect();
    let t_mean = all_t.iter().sum::<f64>() / total;
    let t_var = all_t.iter().map(|t| (t - t_mean).powi(2)).sum::<f64>() / total;
    (0..k)
        .map(|j| {
            let comp = &gmm.components()[j];
            let mu_x = comp.mean();
            let weight = |s: usize, n: usize| {
                let g = posteriors[s][n * k + j];
                if g.is_finite() { g } else { 0.0 }
            };
            let mut w_sum = 0.0;
            let mut t_sum = 0.0;
            for (s, seq) in data.sequences.iter().enumerate() {
                for (n, t) in seq.times.iter().enumerate() {
                    w_sum += weight(s, n);
                    t_sum += weight(s, n) * t;
                }
            }
            let (mu_t, mut s_tt, mut s_tx) = if w_sum > 1e-12 {
                let mu_t = t_sum / w_sum;
                let mut s_tt = 0.0;
                let mut s_tx = DVector::zeros(d);
                for (s, seq) in data.sequences.iter().enumerate() {
                    for (n, t) in seq.times.iter().enumerate() {
                        let w = weight(s, n);
                        let dt = t - mu_t;
                        s_tt += w * dt * dt;
                        for (i, x) in seq.row(n).iter().enumerate() {
                            s_tx[i] += w * dt * (x - mu_x[i]);
                        }
                    }
                }
                (mu_t, s_tt / w_sum, s_tx / w_sum)
            } else {
                (t_mean, t_var, DVector::zeros(d))
            };
            s_tt += reg;
            let s_xx = comp.covariance();
            let chol = nalgebra::Cholesky::new(s_xx.clone())
                .expect("GMM covariances are positive definite");
            let q = s_tx.dot(&chol.solve(&s_tx));
            if q > (1.0 - 1e-3) * s_tt {
                s_tx *= ((1.0 - 1e-3) * s_tt / q).sqrt();
            }
            if s_tt.is_nan() || s_tt <= 0.0 {
                s_tt = t_var.max(reg).max(f64::MIN_POSITIVE);
            }
            let mut mean = DVector::zeros(d + 1);
            mean[0] = mu_t;
            mean.rows_mut(1, d).copy_from(mu_x);
            let mut cov = DMatrix::zeros(d + 1, d + 1);
            cov[(0, 0)] = s_tt;
            for i in 0..d {
                cov[(0, i + 1)] = s_tx[i];
                cov[(i + 1, 0)] = s_tx[i];
            }
            cov.view_mut((1, 1), (d, d)).copy_from(s_xx);
            GmrComponent {
                prior: w_sum / total,
                mean,
                covariance: cov,
            }
        })
        .collect()
}

/// The recognition threshold from calibration scores (finite, per-sample log-likelihoods):
/// `min - max(3 s, 1)` nats per sample, where `s = 1.4826 median |score - median|` is the
/// scores' spread by the median absolute deviation, the standard deviation's robust estimate
/// for normal scores (Rousseeuw & Croux 1993). The least typical score already sets the
/// minimum: a standard deviation would let that one score widen the margin too (five
/// leave-one-out scores 8.7, 6.5, 8.7, 7.7, 8.4 give sd 0.84, a margin of 2.5 nats that let
/// the other task in, where s is 0.37). `f64::MIN` (accept everything) for no scores.
pub fn threshold_from(scores: &[f64]) -> f64 {
    let (Some(min), Some(mid)) = (scores.iter().copied().reduce(f64::min), median(scores)) else {
        return f64::MIN;
    };
    let deviations: Vec<f64> = scores.iter().map(|v| (v - mid).abs()).collect();
    let s = 1.4826 * median(&deviations).unwrap_or(0.0);
    (min - (3.0 * s).max(1.0)).max(f64::MIN)
}

/// [`threshold_from`] each third of the calibration scores (rows with a non-finite part left
/// out), `None` without scores.
pub fn thresholds_by_third(thirds: &[[f64; 3]]) -> Option<[f64; 3]> {
    let finite: Vec<&[f64; 3]> = thirds
        .iter()
        .filter(|t| t.iter().all(|v| v.is_finite()))
        .collect();
    (!finite.is_empty()).then(|| {
        [0, 1, 2].map(|j| threshold_from(&finite.iter().map(|t| t[j]).collect::<Vec<_>>()))
    })
}

/// The median (the mean of the middle two for an even count), `None` for no values.
fn median(values: &[f64]) -> Option<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

/// State order by increasing time mean (ties by index).
fn time_order(gmr: &[GmrComponent]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..gmr.len()).collect();
    order.sort_by(|&a, &b| gmr[a].mean[0].total_cmp(&gmr[b].mean[0]).then(a.cmp(&b)));
    order
}

/// A calibration score (per sample) and its thirds (`None` for an impossible sequence).
type Scored = (f64, Option<[f64; 3]>);

/// The recognition threshold, by leave-one-out when there are at least 3 sequences.
///
/// Each training sequence is scored (per-sample forward log-likelihood) by a model with the same
/// K fitted on the other sequences (EM from `fitted`, the full model's mixture over the pooled
/// samples); the threshold is [`threshold_from`] those scores, so a new demonstration as
/// typical as the least typical training one is accepted with margin. With fewer sequences the
/// in-sample scores are used the same way.
///
/// Each score is also split by the thirds of its sequence's time span, and each third gets its
/// own threshold by the same rule ([`thresholds_by_third`]): the paper's loose approach and
/// tight grasp (Fig. 2) vary the scores unequally, and a margin set by the whole score's spread,
/// which the loose phase dominates, would let a sequence that fits the loose phase well make up
/// for one that leaves the tight phases (docs/findings.md, "Recognition by thirds").
fn calibrate(
    data: &Dataset,
    params: &LearnParams,
    gmm_params: &CheckedGmmParams,
    fitted: &super::Gmm,
    gmm: &super::Gmm,
    hmm: &Hmm,
    progress: &dyn Progress,
) -> Recognition {
    let s = data.sequences.len();
    let (scored, how): (Vec<Scored>, &str) = if s >= 3 {
        // Each fold's EM starts from the full model's mixture: the fold's data are all but one
        // of the sequences the full model was fitted on, so its optimum is near, and a few
        // iterations reach it where k-means restarts would search the whole space again.
        let scored = (0..s)
            .into_par_iter()
            .map(|i| {
                let rest = data.without(i);
                let pooled = pool(&rest, params.encoding);
                let fold = super::Gmm::em(&pooled, fitted.clone(), gmm_params);
                let enc = encode(&rest, &fold.gmm, params, gmm_params.regularization);
                let seq = &data.sequences[i];
                let scoring = Scoring::new(params.recognition, s - 1);
                let (ll, thirds) = sequence_scores(&enc.emissions, &enc.hmm, seq, scoring);
                progress.advance();
                (ll / seq.len() as f64, thirds)
            })
            .collect();
        (
            scored,
            "leave-one-out: each training demonstration scored by a model of the same K fitted on the others (EM from the full model's mixture)",
        )
    } else {
        let scoring = Scoring::new(params.recognition, s);
        let scored = data
            .sequences
            .iter()
            .map(|seq| {
                let (ll, thirds) = sequence_scores(gmm, hmm, seq, scoring);
                (ll / seq.len() as f64, thirds)
            })
            .collect();
        (
            scored,
            "in-sample (fewer than 3 demonstrations): each training demonstration scored by the model",
        )
    };
    let scores: Vec<f64> = scored.iter().map(|(v, _)| *v).collect();
    let possible: Vec<[f64; 3]> = scored.iter().filter_map(|(_, t)| *t).collect();
    // JSON has no infinities: an impossible sequence's thirds are stored as the most negative f64.
    let thirds: Vec<[f64; 3]> = scored
        .iter()
        .map(|(_, t)| t.unwrap_or([f64::MIN; 3]))
        .collect();
    let finite: Vec<f64> = scores.iter().copied().filter(|v| v.is_finite()).collect();
    // JSON has no infinities: an impossible score is stored as the most negative f64.
    let scores: Vec<f64> = scores.iter().map(|v| v.max(f64::MIN)).collect();
    let threshold = threshold_from(&finite);
    let (predictive, scored) = match params.recognition {
        Emissions::Fitted => (None, ""),
        Emissions::Predictive => (
            Some(PredictiveJson { demonstrations: s }),
            "; scored with each state's posterior predictive (Student-t) given the demonstrations",
        ),
    };
    Recognition {
        threshold_per_sample: threshold,
        rule: format!(
            "{how}; threshold = min - max(3 s, 1) nats per sample, s = 1.4826 median |score - median|; each third of the score (its terms over that third of the time span, per sample of the whole sequence) at least the same rule of the calibration scores' thirds{scored}"
        ),
        calibration: scores,
        predictive,
        thresholds_by_third: thresholds_by_third(&possible),
        calibration_thirds: thirds,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_even_and_no_values() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }

    #[test]
    fn threshold_is_min_less_three_robust_spreads_at_least_one_nat() {
        // Sugar seed 77178's leave-one-out scores: median 8.435, absolute deviations
        // 0.260, 1.961, 0.226, 0.699, 0 with median 0.260, s = 1.4826 * 0.260 = 0.385.
        let scores = [8.6948, 6.4741, 8.6614, 7.7362, 8.4350];
        let s = 1.4826 * (8.6948 - 8.4350);
        assert!((threshold_from(&scores) - (6.4741 - 3.0 * s)).abs() < 1e-12);
        // Closely spaced scores: the margin is the one-nat floor.
        assert_eq!(threshold_from(&[5.0, 5.1, 5.2, 5.3, 5.4]), 4.0);
        assert_eq!(threshold_from(&[]), f64::MIN);
    }

    #[test]
    fn one_outlying_score_lowers_the_threshold_by_its_own_fall_only() {
        // Four scores 0.5 apart (s = 1.4826 * 0.5, margin 3 s = 2.22 nats) and a fifth: as it
        // falls from 7 to 3, the median deviation stays 0.5, so the threshold falls with the
        // minimum and no faster (three standard deviations would widen it to 7.1 nats at 3).
        let with = |x: f64| threshold_from(&[8.0, 8.5, 9.0, 9.5, x]);
        let margin = 3.0 * 1.4826 * 0.5;
        assert!((with(7.0) - (7.0 - margin)).abs() < 1e-12);
        assert!((with(3.0) - (3.0 - margin)).abs() < 1e-12);
    }

    #[test]
    fn each_third_gets_the_rule_of_its_own_column() {
        let thirds = [
            [1.0, 2.0, 3.0],
            [1.5, 2.1, 3.0],
            [0.5, 2.2, 3.1],
            [f64::NEG_INFINITY, 0.0, 0.0],
            [1.2, 2.3, 2.9],
        ];
        let finite = [&thirds[..3], &thirds[4..]].concat();
        let got = thresholds_by_third(&thirds).unwrap();
        for (j, g) in got.iter().enumerate() {
            let column: Vec<f64> = finite.iter().map(|t| t[j]).collect();
            assert_eq!(*g, threshold_from(&column));
        }
        // The first column (the impossible row left out): median 1.1, median deviation 0.25,
        // margin 3 s = 3 * 1.4826 * 0.25 = 1.11 nats below its minimum 0.5.
        assert!((got[0] - (0.5 - 3.0 * 1.4826 * 0.25)).abs() < 1e-12);
        assert_eq!(thresholds_by_third(&[]), None);
    }
}
