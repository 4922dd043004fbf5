//! Recognition's emissions: each state's Gaussian as fitted, or its posterior predictive given
//! the few demonstrations it was estimated from (a multivariate Student-t).
//!
//! A state's mean and covariance come from a handful of demonstrations: the samples of one
//! demonstration are dependent (a smooth curve, densely sampled), so a state has about as many
//! independent observations of its spread as there are demonstrations. Scoring a new
//! demonstration with the fitted Gaussian treats those estimates as exact, and a new
//! demonstration that starts where none of the five did (the loose approach of the paper's Fig.
//! 2) then scores hundreds of nats per sample below the others. The posterior predictive of a
//! Gaussian whose mean and covariance are unknown, under the non-informative limit of the
//! normal-inverse-Wishart prior, given n observations with sample covariance S (Murphy 2007,
//! "Conjugate Bayesian analysis of the Gaussian distribution", eq. 258; Gelman et al., *Bayesian
//! Data Analysis*, 3rd ed., section 3.6) is
//!
//! `p(x | data) = t_nu(x; mu, S (n + 1) / nu)`,  `nu = n - D + 1`,
//!
//! a Student-t whose tails fall as a power of the Mahalanobis distance instead of its square.
//! Here n is the number of demonstrations and S the state's fitted covariance.

use super::{Gaussian, Gmm, Points};
use serde::{Deserialize, Serialize};

/// How the forward algorithm scores a sequence for recognition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Emissions {
    /// Each state's Gaussian as EM fitted it (default; the paper's HMM as it stands).
    #[default]
    Fitted,
    /// Each state's posterior predictive given the number of demonstrations (module docs).
    Predictive,
}

impl Emissions {
    /// `fitted` or `predictive`, as the scenario and `imitate learn --recognition` spell it.
    pub fn name(self) -> &'static str {
        match self {
            Emissions::Fitted => "fitted",
            Emissions::Predictive => "predictive",
        }
    }
}

impl std::str::FromStr for Emissions {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "fitted" => Ok(Emissions::Fitted),
            "predictive" => Ok(Emissions::Predictive),
            _ => Err(format!("{s:?}: expected fitted or predictive")),
        }
    }
}

/// The Student-t posterior predictive of a D-dimensional Gaussian estimated from
/// `demonstrations` independent observations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Predictive {
    dim: usize,
    /// Degrees of freedom, `max(n - D + 1, 1)`.
    nu: usize,
    /// The scale matrix over the fitted covariance, `(n + 1) / nu`.
    scale: f64,
    /// `ln Gamma((nu + D)/2) - ln Gamma(nu/2) - D/2 ln(nu pi) - D/2 ln scale`.
    head: f64,
}

impl Predictive {
    /// The predictive for `dim` signals and `demonstrations` observations. With fewer
    /// demonstrations than signals the degrees of freedom are held at 1 (a Cauchy), the
    /// heaviest tail with a proper density.
    pub fn new(dim: usize, demonstrations: usize) -> Self {
        let nu = (demonstrations + 1).saturating_sub(dim).max(1);
        let scale = (demonstrations as f64 + 1.0) / nu as f64;
        let d = dim as f64;
        let head = ln_gamma_half(nu + dim)
            - ln_gamma_half(nu)
            - 0.5 * d * (nu as f64 * std::f64::consts::PI).ln()
            - 0.5 * d * scale.ln();
        Self {
            dim,
            nu,
            scale,
            head,
        }
    }

    /// Degrees of freedom.
    pub fn degrees_of_freedom(&self) -> usize {
        self.nu
    }

    /// `ln t_nu(x; mu, Sigma (n + 1) / nu)` for the state `g` (mean mu, covariance Sigma);
    /// `scratch` holds D values.
    pub fn log_density_with(&self, g: &Gaussian, x: &[f64], scratch: &mut [f64]) -> f64 {
        debug_assert_eq!(g.dim(), self.dim);
        let nu = self.nu as f64;
        let r2 = g.mahalanobis_sq_with(x, scratch) / self.scale;
        self.head - 0.5 * g.log_determinant() - 0.5 * (nu + self.dim as f64) * (r2 / nu).ln_1p()
    }
}

/// `ln Gamma(m / 2)` for `m >= 1`, exactly from `Gamma(1/2) = sqrt(pi)`, `Gamma(1) = 1` and
/// `Gamma(x + 1) = x Gamma(x)` (the degrees of freedom and dimensions here are whole numbers).
fn ln_gamma_half(m: usize) -> f64 {
    assert!(m >= 1, "ln Gamma(m/2) needs m >= 1");
    let (mut x, mut acc) = if m.is_multiple_of(2) {
        (1.0, 0.0)
    } else {
        (0.5, 0.5 * std::f64::consts::PI.ln())
    };
    while 2.0 * x < m as f64 {
        acc += f64::ln(x);
        x += 1.0;
    }
    acc
}

/// Log emissions `ln p(x_n | state k)` (row-major, N x K) under each state's posterior
/// predictive given `demonstrations`: the table the forward algorithm takes in place of
/// [`emission_table`](super::hmm::emission_table)'s.
pub fn predictive_emission_table(gmm: &Gmm, points: &Points, demonstrations: usize) -> Vec<f64> {
    let k = gmm.states();
    let t = Predictive::new(gmm.dim(), demonstrations);
    let mut out = vec![0.0; points.len() * k];
    let mut scratch = vec![0.0; gmm.dim()];
    for (n, x) in points.rows().enumerate() {
        for (o, c) in out[n * k..(n + 1) * k].iter_mut().zip(gmm.components()) {
            *o = t.log_density_with(c, x, &mut scratch);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn ln_gamma_half_matches_known_values() {
        let pi = std::f64::consts::PI;
        let cases = [
            (1, 0.5 * pi.ln()),
            (2, 0.0),
            (3, (pi.sqrt() / 2.0).ln()),
            (4, 0.0),
            (5, (3.0 * pi.sqrt() / 4.0).ln()),
            (6, 2f64.ln()),
            (10, 24f64.ln()),
        ];
        for (m, want) in cases {
            assert!((ln_gamma_half(m) - want).abs() < 1e-14, "m = {m}");
        }
    }

    #[test]
    fn one_dimension_matches_the_student_t_density() {
        // D = 1, n = 5: nu = 5, scale^2 = sigma^2 (n + 1) / nu = 4 * 6 / 5. scipy 1.x:
        // stats.t.pdf(1.3, df=5, loc=0.5, scale=sqrt(4.8)) = 0.16011235795803838.
        let g = Gaussian::new(
            DVector::from_vec(vec![0.5]),
            DMatrix::from_element(1, 1, 4.0),
        )
        .unwrap();
        let t = Predictive::new(1, 5);
        assert_eq!(t.degrees_of_freedom(), 5);
        let mut s = [0.0];
        let got = t.log_density_with(&g, &[1.3], &mut s).exp();
        // The closed form, written out: Gamma(3) / (Gamma(5/2) sqrt(5 pi) s) (1 + z^2/5)^-3.
        let sc = 4.8f64.sqrt();
        let z = 0.8 / sc;
        let gamma_5_2 = 0.75 * std::f64::consts::PI.sqrt();
        let want = 2.0 / (gamma_5_2 * (5.0 * std::f64::consts::PI).sqrt() * sc)
            * (1.0 + z * z / 5.0).powi(-3);
        assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        assert!((got - 0.160_112_357_958_038_38).abs() < 1e-14, "{got}");
    }

    #[test]
    fn integrates_to_one_and_has_heavier_tails_than_the_fit() {
        let g = Gaussian::new(
            DVector::from_vec(vec![0.0]),
            DMatrix::from_element(1, 1, 1.0),
        )
        .unwrap();
        let mut s = [0.0];
        for n in [1, 2, 5, 20] {
            let t = Predictive::new(1, n);
            // Trapezoid over [-L, L] with the tail beyond L bounded: for nu = 1 (Cauchy, scale
            // sqrt 2) the mass beyond 2000 is under 5e-4.
            let (lo, hi, steps) = (-2000.0f64, 2000.0f64, 2_000_000);
            let h = (hi - lo) / steps as f64;
            let mass: f64 = (0..=steps)
                .map(|i| {
                    let w = if i == 0 || i == steps { 0.5 } else { 1.0 };
                    w * t.log_density_with(&g, &[lo + i as f64 * h], &mut s).exp()
                })
                .sum::<f64>()
                * h;
            assert!((mass - 1.0).abs() < 1e-3, "n = {n}: mass {mass}");
            // Five standard deviations out the predictive gives more room than the fit.
            assert!(t.log_density_with(&g, &[5.0], &mut s) > g.log_density(&[5.0]) + 1.0);
        }
    }

    #[test]
    fn several_dimensions_match_scipy_multivariate_t() {
        // scipy.stats.multivariate_t(loc, shape = Sigma (n + 1) / nu, df = nu).logpdf(x), n = 5.
        let cov3 = DMatrix::from_row_slice(3, 3, &[2.0, 0.3, 0.1, 0.3, 1.0, -0.2, 0.1, -0.2, 0.5]);
        let g3 = Gaussian::new(DVector::from_vec(vec![1.0, -1.0, 0.2]), cov3).unwrap();
        let mut s = [0.0; 4];
        let got = Predictive::new(3, 5).log_density_with(&g3, &[1.7, -0.2, 0.9], &mut s);
        assert!((got - -4.470_949_229_700_049).abs() < 1e-12, "{got}");
        #[rustfmt::skip]
        let cov4 = DMatrix::from_row_slice(4, 4, &[
            2.0, 0.3, 0.1, 0.0,
            0.3, 1.0, -0.2, 0.1,
            0.1, -0.2, 0.5, 0.05,
            0.0, 0.1, 0.05, 0.8,
        ]);
        let g4 = Gaussian::new(DVector::zeros(4), cov4).unwrap();
        let got = Predictive::new(4, 5).log_density_with(&g4, &[0.4, -1.1, 0.3, 2.0], &mut s);
        assert!((got - -7.353_593_132_712_409).abs() < 1e-12, "{got}");
    }

    #[test]
    fn more_demonstrations_approach_the_fitted_gaussian() {
        let cov = DMatrix::from_row_slice(2, 2, &[2.0, 0.3, 0.3, 1.0]);
        let g = Gaussian::new(DVector::from_vec(vec![1.0, -1.0]), cov).unwrap();
        let x = [1.7, -0.2];
        let mut s = [0.0; 2];
        let far = Predictive::new(2, 100_000).log_density_with(&g, &x, &mut s);
        assert!((far - g.log_density(&x)).abs() < 1e-4, "{far}");
    }

    #[test]
    fn fewer_demonstrations_than_signals_keep_one_degree_of_freedom() {
        assert_eq!(Predictive::new(4, 2).degrees_of_freedom(), 1);
        assert_eq!(Predictive::new(4, 5).degrees_of_freedom(), 2);
        assert_eq!(Predictive::new(3, 5).degrees_of_freedom(), 3);
    }

    #[test]
    fn emissions_parse_and_name_each_other() {
        for e in [Emissions::Fitted, Emissions::Predictive] {
            assert_eq!(e.name().parse::<Emissions>(), Ok(e));
        }
        assert!("student".parse::<Emissions>().is_err());
    }
}
