use super::{CheckedGmmParams, Gmm, GmmFit, GmmParams, LearnError, Points};
use crate::progress::Progress;
use rayon::prelude::*;

/// Free parameters of a K-component, D-dimensional, full-covariance mixture:
/// `n = (K-1) + K (D + D(D+1)/2)` (paper, after eq. 1).
pub fn free_parameters(states: usize, dim: usize) -> usize {
    (states - 1) + states * (dim + dim * (dim + 1) / 2)
}

/// Settings of [`Selection::run`].
#[derive(Debug, Clone)]
pub struct SelectionParams {
    /// Largest K tried when `states` is `None` (default 15).
    pub max_states: usize,
    /// Fit this K only, no sweep (default `None`).
    pub states: Option<usize>,
    /// EM settings shared by every candidate; its `states` field is ignored.
    pub gmm: CheckedGmmParams,
}

impl Default for SelectionParams {
    fn default() -> Self {
        Self {
            max_states: 15,
            states: None,
            gmm: GmmParams::default()
                .check()
                .expect("the default settings are valid"),
        }
    }
}

/// One candidate of the BIC sweep.
#[derive(Debug, Clone)]
pub struct CandidateFit {
    /// K.
    pub states: usize,
    /// Best restart's fit.
    pub fit: GmmFit,
    /// Free parameters n.
    pub parameters: usize,
    /// `S_BIC = -L + n/2 ln N` (paper eq. 1).
    pub bic: f64,
}

/// The BIC sweep: every candidate, the K skipped, and the winner.
#[derive(Debug, Clone)]
pub struct Selection {
    /// Candidates in increasing K.
    pub candidates: Vec<CandidateFit>,
    /// K values not fitted because their n reaches N.
    pub skipped: Vec<usize>,
    /// Index into `candidates` of the lowest BIC.
    pub best: usize,
}

impl Selection {
    /// Fits every K (1..=max, or the one asked for) with its restarts in parallel and keeps the
    /// K with the lowest BIC (paper eq. 1; ties go to the smaller K).
    ///
    /// Each (K, restart) pair is one rayon task with its own random stream and results are
    /// gathered in order, so the outcome is the same whatever the thread count. `progress`
    /// advances once per finished (K, restart) pair.
    pub fn run(
        points: &Points,
        params: &SelectionParams,
        progress: &dyn Progress,
    ) -> Result<Self, LearnError> {
        let (n, d) = (points.len(), points.dim());
        let wanted: Vec<usize> = match params.states {
            Some(0) => {
                return Err(LearnError::BadParameter {
                    name: "states",
                    message: "must be at least 1".into(),
                });
            }
            Some(k) => {
                let p = free_parameters(k, d);
                if p >= n {
                    return Err(LearnError::TooManyStates {
                        states: k,
                        parameters: p,
                        samples: n,
                    });
                }
                vec![k]
            }
            None => (1..=params.max_states).collect(),
        };
        let (fitted, skipped): (Vec<usize>, Vec<usize>) = wanted
            .iter()
            .partition(|&&k| free_parameters(k, d) < n && k <= n);
        if fitted.is_empty() {
            return Err(LearnError::NoCandidate {
                max_states: params.max_states,
                samples: n,
                dim: d,
            });
        }
        let restarts = params.gmm.restarts;
        let jobs: Vec<(usize, usize)> = fitted
            .iter()
            .flat_map(|&k| (0..restarts).map(move |r| (k, r)))
            .collect();
        let runs: Vec<GmmFit> = jobs
            .par_iter()
            .map(|&(k, r)| {
                let fit = Gmm::fit_once(points, &params.gmm.with_states(k)?, r);
                progress.advance();
                Ok(fit)
            })
            .collect::<Result<_, LearnError>>()?;
        let ln_n = (n as f64).ln();
        let candidates: Vec<CandidateFit> = runs
            .chunks(restarts)
            .zip(&fitted)
            .map(|(group, &k)| {
                let fit = group
                    .iter()
                    .fold(None, |best: Option<&GmmFit>, f| match best {
                        Some(b) if b.log_likelihood >= f.log_likelihood => Some(b),
                        _ => Some(f),
                    })
                    .expect("restarts >= 1")
                    .clone();
                let parameters = free_parameters(k, d);
                let bic = -fit.log_likelihood + parameters as f64 / 2.0 * ln_n;
                CandidateFit {
                    states: k,
                    fit,
                    parameters,
                    bic,
                }
            })
            .collect();
        let best = (0..candidates.len()).fold(0, |a, b| {
            if candidates[b].bic < candidates[a].bic {
                b
            } else {
                a
            }
        });
        Ok(Self {
            candidates,
            skipped,
            best,
        })
    }

    /// The winning candidate.
    pub fn chosen(&self) -> &CandidateFit {
        &self.candidates[self.best]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_count_matches_paper_formula() {
        // K = 3, D = 4: 2 + 3 (4 + 10) = 44.
        assert_eq!(free_parameters(3, 4), 44);
        assert_eq!(free_parameters(1, 1), 2);
    }

    #[test]
    fn too_many_states_is_an_error() {
        let pts = Points::new((0..20).map(f64::from).collect(), 2);
        let e = Selection::run(
            &pts,
            &SelectionParams {
                states: Some(3),
                ..Default::default()
            },
            &(),
        )
        .unwrap_err();
        assert!(
            matches!(e, LearnError::TooManyStates { states: 3, .. }),
            "{e}"
        );
    }
}
