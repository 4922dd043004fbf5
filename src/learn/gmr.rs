use super::log_sum_exp;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// How the per-component conditional covariances are combined into Sigma(t).
///
/// With `SigmaHat_k = S_xx - S_xt S_tt^-1 S_tx` the conditional covariance of component k:
/// - `Linear`: `sum_k beta_k SigmaHat_k`, the paper's W(t) = (sum_k beta_k Sigma_k)^-1 read
///   with the conditional blocks (default);
/// - `Squared`: `sum_k beta_k^2 SigmaHat_k`, the covariance of a beta-weighted sum of
///   independent component estimates (Calinon's later papers);
/// - `Total`: the law of total covariance, `sum_k beta_k (SigmaHat_k + x_k x_k^T) - x x^T`,
///   the exact covariance of the conditional mixture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CovarianceRule {
    /// `sum_k beta_k SigmaHat_k`.
    #[default]
    Linear,
    /// `sum_k beta_k^2 SigmaHat_k`.
    Squared,
    /// Law of total covariance.
    Total,
}

impl CovarianceRule {
    /// The name used in model files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Squared => "squared",
            Self::Total => "total",
        }
    }
}

impl std::str::FromStr for CovarianceRule {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        [Self::Linear, Self::Squared, Self::Total]
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| format!("{s:?}: expected linear, squared or total"))
    }
}

/// One component of the joint mixture over [input, outputs].
#[derive(Debug, Clone)]
pub struct GmrComponent {
    /// pi_k.
    pub prior: f64,
    /// Mean over all coordinates (input included).
    pub mean: DVector<f64>,
    /// Covariance over all coordinates.
    pub covariance: DMatrix<f64>,
}

/// Per-component quantities precomputed once for fast conditioning.
#[derive(Debug, Clone)]
struct Prepared {
    log_prior: f64,
    mu_in: f64,
    var_in: f64,
    mu_out: DVector<f64>,
    gain: DVector<f64>,
    cond_cov: DMatrix<f64>,
}

/// The result of conditioning on one input value.
#[derive(Debug, Clone)]
pub struct Regression {
    /// `x^d = sum_k beta_k x_k^d` (paper section III-A.4).
    pub mean: DVector<f64>,
    /// Sigma(t), combined by the [`CovarianceRule`]; W(t) is its inverse.
    pub covariance: DMatrix<f64>,
    /// beta_k(t), summing to one.
    pub weights: Vec<f64>,
}

/// Gaussian Mixture Regression on one scalar input coordinate (paper section III-A.4).
#[derive(Debug, Clone)]
pub struct Gmr {
    input: usize,
    rule: CovarianceRule,
    components: Vec<GmrComponent>,
    prepared: Vec<Prepared>,
}

impl Gmr {
    /// Prepares regression of all other coordinates on coordinate `input`.
    ///
    /// Errors (as text) when a component's input variance is not positive.
    pub fn new(
        components: Vec<GmrComponent>,
        input: usize,
        rule: CovarianceRule,
    ) -> Result<Self, String> {
        let dim = components.first().ok_or("no components")?.mean.len();
        let outputs: Vec<usize> = (0..dim).filter(|&i| i != input).collect();
        let mut prepared = Vec::with_capacity(components.len());
        for (k, c) in components.iter().enumerate() {
            let var_in = c.covariance[(input, input)];
            if var_in.is_nan() || var_in <= 0.0 || !c.prior.is_finite() || c.prior < 0.0 {
                return Err(format!(
                    "component {k}: input variance {var_in} or prior {} is not usable",
                    c.prior
                ));
            }
            let mu_out = DVector::from_iterator(outputs.len(), outputs.iter().map(|&i| c.mean[i]));
            let s_oi = DVector::from_iterator(
                outputs.len(),
                outputs.iter().map(|&i| c.covariance[(i, input)]),
            );
            let s_oo = DMatrix::from_fn(outputs.len(), outputs.len(), |r, q| {
                c.covariance[(outputs[r], outputs[q])]
            });
            let gain = &s_oi / var_in;
            let cond_cov = &s_oo - &gain * s_oi.transpose();
            prepared.push(Prepared {
                log_prior: c.prior.ln(),
                mu_in: c.mean[input],
                var_in,
                mu_out,
                gain,
                cond_cov,
            });
        }
        Ok(Self {
            input,
            rule,
            components,
            prepared,
        })
    }

    /// The input coordinate.
    pub fn input(&self) -> usize {
        self.input
    }

    /// The covariance combination rule.
    pub fn rule(&self) -> CovarianceRule {
        self.rule
    }

    /// The joint components.
    pub fn components(&self) -> &[GmrComponent] {
        &self.components
    }

    /// Output dimension.
    pub fn output_dim(&self) -> usize {
        self.prepared[0].mu_out.len()
    }

    /// `beta_k(t) = pi_k N(t; mu_kt, S_kt) / sum_i pi_i N(t; mu_it, S_it)`, in the log domain.
    pub fn weights(&self, t: f64) -> Vec<f64> {
        let logs: Vec<f64> = self
            .prepared
            .iter()
            .map(|p| {
                p.log_prior
                    - 0.5
                        * ((2.0 * std::f64::consts::PI * p.var_in).ln()
                            + (t - p.mu_in).powi(2) / p.var_in)
            })
            .collect();
        let lse = log_sum_exp(&logs);
        logs.iter().map(|l| (l - lse).exp()).collect()
    }

    /// Conditions on input = `t`: `x_k = mu_kx + S_kxt S_kt^-1 (t - mu_kt)`, mixed by beta_k.
    pub fn condition(&self, t: f64) -> Regression {
        let weights = self.weights(t);
        let d = self.output_dim();
        let mut mean = DVector::zeros(d);
        let mut covariance = DMatrix::zeros(d, d);
        let mut second = DMatrix::zeros(d, d);
        for (p, &b) in self.prepared.iter().zip(&weights) {
            let xk = &p.mu_out + &p.gain * (t - p.mu_in);
            mean += &xk * b;
            match self.rule {
                CovarianceRule::Linear => covariance += &p.cond_cov * b,
                CovarianceRule::Squared => covariance += &p.cond_cov * (b * b),
                CovarianceRule::Total => {
                    covariance += &p.cond_cov * b;
                    second += &xk * xk.transpose() * b;
                }
            }
        }
        if self.rule == CovarianceRule::Total {
            covariance += second - &mean * mean.transpose();
        }
        Regression {
            mean,
            covariance,
            weights,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gmr_library_published_weights() {
        // gmr (Fabisch) test case: condition the second coordinate on 1.
        let comps = vec![
            GmrComponent {
                prior: 0.5,
                mean: DVector::from_vec(vec![0.0, 1.0]),
                covariance: DMatrix::from_row_slice(2, 2, &[0.5, -1.0, -1.0, 5.0]),
            },
            GmrComponent {
                prior: 0.5,
                mean: DVector::from_vec(vec![2.0, -1.0]),
                covariance: DMatrix::from_row_slice(2, 2, &[5.0, 1.0, 1.0, 0.5]),
            },
        ];
        let gmr = Gmr::new(comps, 1, CovarianceRule::Linear).unwrap();
        let w = gmr.weights(1.0);
        assert!(
            (w[0] - 0.945_251_830_9).abs() < 1e-9 && (w[1] - 0.054_748_169_1).abs() < 1e-9,
            "{w:?}"
        );
    }

    #[test]
    fn one_component_is_textbook_conditioning() {
        // x | t ~ N(mu_x + S_xt/S_tt (t - mu_t), S_xx - S_xt S_tx / S_tt)
        let cov = DMatrix::from_row_slice(3, 3, &[2.0, 0.8, -0.4, 0.8, 1.5, 0.3, -0.4, 0.3, 1.0]);
        let mean = DVector::from_vec(vec![1.0, -2.0, 0.5]);
        let gmr = Gmr::new(
            vec![GmrComponent {
                prior: 1.0,
                mean,
                covariance: cov,
            }],
            0,
            CovarianceRule::Linear,
        )
        .unwrap();
        let r = gmr.condition(2.0);
        assert!((r.mean[0] - (-2.0 + 0.4 * 1.0)).abs() < 1e-14);
        assert!((r.mean[1] - (0.5 - 0.2 * 1.0)).abs() < 1e-14);
        assert!((r.covariance[(0, 0)] - (1.5 - 0.32)).abs() < 1e-14);
        assert!((r.covariance[(0, 1)] - (0.3 + 0.16)).abs() < 1e-14);
        assert!((r.covariance[(1, 1)] - (1.0 - 0.08)).abs() < 1e-14);
        assert_eq!(r.weights, vec![1.0]);
    }

    #[test]
    fn total_covariance_adds_spread_of_component_means() {
        let mk = |m: f64| GmrComponent {
            prior: 0.5,
            mean: DVector::from_vec(vec![0.0, m]),
            covariance: DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.1]),
        };
        let lin = Gmr::new(vec![mk(-1.0), mk(1.0)], 0, CovarianceRule::Linear)
            .unwrap()
            .condition(0.0);
        let tot = Gmr::new(vec![mk(-1.0), mk(1.0)], 0, CovarianceRule::Total)
            .unwrap()
            .condition(0.0);
        let sq = Gmr::new(vec![mk(-1.0), mk(1.0)], 0, CovarianceRule::Squared)
            .unwrap()
            .condition(0.0);
        assert!((lin.covariance[(0, 0)] - 0.1).abs() < 1e-14);
        assert!((tot.covariance[(0, 0)] - 1.1).abs() < 1e-14); // 0.1 + variance of {-1, 1}
        assert!((sq.covariance[(0, 0)] - 0.05).abs() < 1e-14);
    }
}
