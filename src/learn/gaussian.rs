use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// `ln sum_i exp(a_i)` without overflow or underflow: the largest term is factored out.
///
/// Returns `-inf` for an empty slice or when every term is `-inf`.
pub fn log_sum_exp(a: &[f64]) -> f64 {
    let max = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return f64::NEG_INFINITY;
    }
    max + a.iter().map(|x| (x - max).exp()).sum::<f64>().ln()
}

/// A multivariate normal with its Cholesky factor kept for fast log-densities.
///
/// `ln N(x; mu, Sigma) = -1/2 (D ln 2 pi + ln|Sigma| + |L^-1 (x - mu)|^2)` with `Sigma = L L^T`,
/// `ln|Sigma| = 2 sum ln L_ii`: a triangular solve instead of an inverse.
#[derive(Debug, Clone)]
pub struct Gaussian {
    mean: DVector<f64>,
    covariance: DMatrix<f64>,
    lower: DMatrix<f64>,
    /// L's strict lower triangle, packed row by row (row i holds L[i, 0..i]).
    packed: Vec<f64>,
    /// 1 / L[i, i].
    inv_diag: Vec<f64>,
    log_norm: f64,
}

impl Gaussian {
    /// A Gaussian, or `None` when `covariance` is not symmetric positive definite.
    pub fn new(mean: DVector<f64>, covariance: DMatrix<f64>) -> Option<Self> {
        let d = mean.len();
        if covariance.nrows() != d
            || covariance.ncols() != d
            || covariance.iter().any(|v| !v.is_finite())
        {
            return None;
        }
        let chol = Cholesky::new(covariance.clone())?;
        Some(Self::from_cholesky(mean, covariance, chol))
    }

    /// A Gaussian whose covariance is made positive definite if needed: symmetrised, then
    /// `jitter`, `10 jitter`, `100 jitter`, ... added to the diagonal until Cholesky succeeds.
    /// Returns the Gaussian and the jitter added (0 when none was needed).
    pub fn repaired(mean: DVector<f64>, covariance: DMatrix<f64>, jitter: f64) -> (Self, f64) {
        let sym = (&covariance + covariance.transpose()) * 0.5;
        let sym = sym.map(|v| if v.is_finite() { v } else { 0.0 });
        if let Some(chol) = Cholesky::new(sym.clone()) {
            return (Self::from_cholesky(mean, sym, chol), 0.0);
        }
        let d = mean.len();
        let scale = (sym.trace().abs() / d as f64).max(1.0) * f64::EPSILON;
        let mut add = jitter.max(scale);
        loop {
            let trial = &sym + DMatrix::<f64>::identity(d, d) * add;
            if let Some(chol) = Cholesky::new(trial.clone()) {
                return (Self::from_cholesky(mean, trial, chol), add);
            }
            add *= 10.0;
        }
    }

    fn from_cholesky(
        mean: DVector<f64>,
        covariance: DMatrix<f64>,
        chol: Cholesky<f64, Dyn>,
    ) -> Self {
        let lower = chol.l();
        let d = mean.len() as f64;
        let log_det = 2.0 * lower.diagonal().iter().map(|v| v.ln()).sum::<f64>();
        let n = mean.len();
        let packed = (0..n)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .map(|(i, j)| lower[(i, j)])
            .collect();
        let inv_diag = (0..n).map(|i| 1.0 / lower[(i, i)]).collect();
        Self {
            mean,
            covariance,
            lower,
            packed,
            inv_diag,
            log_norm: -0.5 * (d * LN_2PI + log_det),
        }
    }

    /// Dimension D.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// The mean.
    pub fn mean(&self) -> &DVector<f64> {
        &self.mean
    }

    /// The covariance.
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.covariance
    }

    /// The lower Cholesky factor L of the covariance.
    pub fn lower(&self) -> &DMatrix<f64> {
        &self.lower
    }

    /// L's strict lower triangle, packed row by row (row i holds `L[i, 0..i]`).
    pub(super) fn packed(&self) -> &[f64] {
        &self.packed
    }

    /// `1 / L[i, i]`.
    pub(super) fn inv_diag(&self) -> &[f64] {
        &self.inv_diag
    }

    /// `-1/2 (D ln 2 pi + ln|Sigma|)`.
    pub(super) fn log_norm(&self) -> f64 {
        self.log_norm
    }

    /// `ln|Sigma|`.
    pub fn log_determinant(&self) -> f64 {
        -2.0 * self.log_norm - self.dim() as f64 * LN_2PI
    }

    /// `ln N(x; mu, Sigma)`; `scratch` must hold D values (no allocation here: this is the E
    /// step's inner loop).
    #[inline]
    pub fn log_density_with(&self, x: &[f64], scratch: &mut [f64]) -> f64 {
        self.log_norm - 0.5 * self.mahalanobis_sq_with(x, scratch)
    }

    /// `(x - mu)^T Sigma^-1 (x - mu)` by forward substitution with L.
    ///
    /// Dimensions up to 8 run a version with the size known at compile time (fully unrolled);
    /// the result is the same to the last bit.
    #[inline]
    pub fn mahalanobis_sq_with(&self, x: &[f64], scratch: &mut [f64]) -> f64 {
        match self.mean.len() {
            1 => self.mahalanobis_fixed::<1>(x),
            2 => self.mahalanobis_fixed::<2>(x),
            3 => self.mahalanobis_fixed::<3>(x),
            4 => self.mahalanobis_fixed::<4>(x),
            5 => self.mahalanobis_fixed::<5>(x),
            6 => self.mahalanobis_fixed::<6>(x),
            7 => self.mahalanobis_fixed::<7>(x),
            8 => self.mahalanobis_fixed::<8>(x),
            _ => self.mahalanobis_any(x, scratch),
        }
    }

    #[inline]
    fn mahalanobis_fixed<const D: usize>(&self, x: &[f64]) -> f64 {
        let (x, mu) = (&x[..D], &self.mean.as_slice()[..D]);
        let packed = &self.packed[..D * (D - 1) / 2];
        let inv = &self.inv_diag[..D];
        let mut y = [0.0; D];
        let mut sum = 0.0;
        let mut row = 0;
        for i in 0..D {
            let mut dot = 0.0;
            for j in 0..i {
                dot += packed[row + j] * y[j];
            }
            let v = (x[i] - mu[i] - dot) * inv[i];
            y[i] = v;
            sum += v * v;
            row += i;
        }
        sum
    }

    fn mahalanobis_any(&self, x: &[f64], scratch: &mut [f64]) -> f64 {
        let d = self.mean.len();
        let (x, mu, y) = (&x[..d], self.mean.as_slice(), &mut scratch[..d]);
        let mut sum = 0.0;
        let mut row = 0;
        for i in 0..d {
            let l = &self.packed[row..row + i];
            let dot: f64 = l.iter().zip(&y[..i]).map(|(a, b)| a * b).sum();
            let v = (x[i] - mu[i] - dot) * self.inv_diag[i];
            y[i] = v;
            sum += v * v;
            row += i;
        }
        sum
    }

    /// `ln N(x; mu, Sigma)` (allocates its scratch; use [`Self::log_density_with`] in loops).
    pub fn log_density(&self, x: &[f64]) -> f64 {
        let mut scratch = vec![0.0; self.dim()];
        self.log_density_with(x, &mut scratch)
    }

    /// The marginal over the coordinates `keep` (in that order).
    pub fn marginal(&self, keep: &[usize]) -> Option<Self> {
        let mean = DVector::from_iterator(keep.len(), keep.iter().map(|&i| self.mean[i]));
        let cov = DMatrix::from_fn(keep.len(), keep.len(), |r, c| {
            self.covariance[(keep[r], keep[c])]
        });
        Self::new(mean, cov)
    }
}

/// `ln 2 pi`, for tests elsewhere in the module.
#[cfg(test)]
pub(crate) fn tests_ln_2pi() -> f64 {
    LN_2PI
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_sum_exp_handles_extremes() {
        assert!((log_sum_exp(&[1000.0, 1000.0]) - (1000.0 + 2f64.ln())).abs() < 1e-12);
        assert!((log_sum_exp(&[-1000.0, -1000.0]) - (-1000.0 + 2f64.ln())).abs() < 1e-12);
        assert_eq!(log_sum_exp(&[f64::NEG_INFINITY; 3]), f64::NEG_INFINITY);
        assert_eq!(log_sum_exp(&[]), f64::NEG_INFINITY);
    }

    #[test]
    fn standard_normal_density_matches_closed_form() {
        let g = Gaussian::new(DVector::zeros(1), DMatrix::identity(1, 1)).unwrap();
        // ln(1/sqrt(2 pi)) - 1/2 at x = 1
        assert!((g.log_density(&[1.0]) - (-0.918_938_533_204_672_7 - 0.5)).abs() < 1e-14);
    }

    #[test]
    fn bivariate_density_matches_explicit_inverse() {
        let cov = DMatrix::from_row_slice(2, 2, &[2.0, 0.6, 0.6, 1.0]);
        let mean = DVector::from_vec(vec![0.5, -1.0]);
        let g = Gaussian::new(mean.clone(), cov.clone()).unwrap();
        let x = DVector::from_vec(vec![1.5, 0.25]);
        let d = &x - &mean;
        let det = 2.0 * 1.0 - 0.36;
        let q = (d.transpose() * cov.try_inverse().unwrap() * &d)[0];
        let want = -0.5 * (2.0 * LN_2PI + f64::ln(det) + q);
        assert!((g.log_density(x.as_slice()) - want).abs() < 1e-13);
        assert!((g.log_determinant() - det.ln()).abs() < 1e-13);
    }

    #[test]
    fn repair_makes_a_singular_matrix_usable() {
        let cov = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        assert!(Gaussian::new(DVector::zeros(2), cov.clone()).is_none());
        let (g, added) = Gaussian::repaired(DVector::zeros(2), cov, 1e-8);
        assert!(added >= 1e-8);
        assert!(g.log_density(&[0.1, -0.1]).is_finite());
    }
}
