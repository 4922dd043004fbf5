use super::{Checked, Gaussian, KMeans, KMeansParams, ParamError, Points, em_pass, log_sum_exp};
use crate::seed;
use nalgebra::{DMatrix, DVector};

/// Settings of [`Gmm::fit`].
#[derive(Debug, Clone)]
pub struct GmmParams {
    /// Components K (default 1).
    pub states: usize,
    /// EM runs from different k-means seedings; the highest final likelihood wins (default 5).
    pub restarts: usize,
    /// EM iterations at most (default 500).
    pub max_iterations: usize,
    /// Stop when the mean log-likelihood gain per sample falls below this (default 1e-6).
    pub tolerance: f64,
    /// Absolute value added to every covariance diagonal at every M step (default 0: the
    /// caller sets it, e.g. 1e-4 times the mean per-signal variance, as [`fit_task`](super::fit_task) does).
    pub regularization: f64,
    /// Restarts of each k-means initialisation (default 3).
    pub kmeans_restarts: usize,
    /// Seed of the `gmm` random streams (default 0).
    pub seed: u64,
    /// Smallest standard deviation of each dimension of the points, or empty for none (default):
    /// every covariance estimate is bounded below by `diag(min_std^2)` (in the Loewner order,
    /// [`floor_covariance`]); a 0 leaves that dimension unbounded.
    pub min_std: Vec<f64>,
}

impl Default for GmmParams {
    fn default() -> Self {
        Self {
            states: 1,
            restarts: 5,
            max_iterations: 500,
            tolerance: 1e-6,
            regularization: 0.0,
            kmeans_restarts: 3,
            seed: 0,
            min_std: Vec::new(),
        }
    }
}

impl GmmParams {
    /// These settings, checked: at least one component, restart, k-means restart and EM
    /// iteration, a positive finite tolerance, a finite non-negative regularisation and floor.
    /// The checked settings alone can fit (linfa's `ParamGuard` pattern).
    pub fn check(self) -> Result<CheckedGmmParams, ParamError> {
        let fail = |name, value: String, expected: &str| {
            Err(ParamError {
                name,
                value,
                expected: expected.into(),
            })
        };
        for (name, v) in [
            ("states", self.states),
            ("restarts", self.restarts),
            ("kmeans_restarts", self.kmeans_restarts),
            ("max_iterations", self.max_iterations),
        ] {
            if v == 0 {
                return fail(name, "0".into(), "at least 1");
            }
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return fail("tolerance", self.tolerance.to_string(), "a positive number");
        }
        let r = self.regularization;
        if !(r.is_finite() && r >= 0.0) {
            return fail("regularization", r.to_string(), "a non-negative number");
        }
        if let Some(v) = self.min_std.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return fail("min_std", v.to_string(), "a non-negative number");
        }
        Ok(Checked(self))
    }
}

/// [`GmmParams`] that passed [`GmmParams::check`]: the only settings [`Gmm::fit`] takes.
pub type CheckedGmmParams = Checked<GmmParams>;

impl Checked<GmmParams> {
    /// The same settings for `states` components.
    pub fn with_states(&self, states: usize) -> Result<Self, ParamError> {
        GmmParams {
            states,
            ..self.0.clone()
        }
        .check()
    }
}

/// `cov` bounded below by `F = diag(min_std^2)` in the Loewner order (`cov - F` positive
/// semi-definite on the bounded dimensions), changing it as little as possible: on the
/// dimensions with a positive floor, whitened by the floor, every eigenvalue below 1 is raised
/// to 1 (`S_bb <- F^1/2 V max(L, 1) V^T F^1/2` with `V L V^T = F^-1/2 S_bb F^-1/2`); the other
/// blocks are kept, and raising a diagonal block in the Loewner order keeps the whole matrix
/// positive definite. Calinon (2009, section 2.9.1) bounds the covariances during EM for the
/// same reason: a few smooth demonstrations otherwise let states shrink below what the sensors
/// can resolve. Empty `min_std` returns `cov` unchanged.
pub fn floor_covariance(mut cov: DMatrix<f64>, min_std: &[f64]) -> DMatrix<f64> {
    let bounded: Vec<usize> = (0..min_std.len().min(cov.nrows()))
        .filter(|&i| min_std[i] > 0.0)
        .collect();
    if bounded.is_empty() {
        return cov;
    }
    let m = bounded.len();
    let sd = |r: usize| min_std[bounded[r]];
    let white = DMatrix::from_fn(m, m, |r, c| cov[(bounded[r], bounded[c])] / (sd(r) * sd(c)));
    let eig = nalgebra::SymmetricEigen::new(white);
    if eig.eigenvalues.iter().all(|&l| l >= 1.0) {
        return cov;
    }
    let lifted = DMatrix::from_diagonal(&eig.eigenvalues.map(|l| l.max(1.0)));
    let white = &eig.eigenvectors * lifted * eig.eigenvectors.transpose();
    for r in 0..m {
        for c in 0..m {
            cov[(bounded[r], bounded[c])] = white[(r, c)] * sd(r) * sd(c);
        }
    }
    cov
}

/// A Gaussian mixture `p(x) = sum_k pi_k N(x; mu_k, Sigma_k)` (paper section III-A.1).
#[derive(Debug, Clone)]
pub struct Gmm {
    priors: Vec<f64>,
    components: Vec<Gaussian>,
}

/// The outcome of one [`Gmm::fit`]: the model and how EM went.
#[derive(Debug, Clone)]
pub struct GmmFit {
    /// The fitted mixture.
    pub gmm: Gmm,
    /// Total natural-log likelihood of all samples under `gmm` (recomputed after the last M step).
    pub log_likelihood: f64,
    /// EM iterations of the winning restart.
    pub iterations: usize,
    /// Whether the winning restart met the tolerance before the iteration cap.
    pub converged: bool,
    /// Log-likelihood before each M step of the winning restart, then the final value.
    pub trace: Vec<f64>,
    /// Components re-seeded or covariances repaired during the winning restart.
    pub repairs: usize,
}

impl Gmm {
    /// A mixture from priors and components (priors are renormalised to sum to 1).
    pub fn new(priors: Vec<f64>, components: Vec<Gaussian>) -> Self {
        assert_eq!(priors.len(), components.len());
        let s: f64 = priors.iter().sum();
        Self {
            priors: priors.iter().map(|p| p / s).collect(),
            components,
        }
    }

    /// K.
    pub fn states(&self) -> usize {
        self.priors.len()
    }

    /// D.
    pub fn dim(&self) -> usize {
        self.components[0].dim()
    }

    /// The priors pi_k.
    pub fn priors(&self) -> &[f64] {
        &self.priors
    }

    /// The components N(mu_k, Sigma_k).
    pub fn components(&self) -> &[Gaussian] {
        &self.components
    }

    /// Fits K components by EM, initialised from k-means, `restarts` times; keeps the best.
    ///
    /// E step in the log domain (`ln pi_k + ln N_k`, log-sum-exp over k); M step with
    /// `regularization` added to each covariance diagonal. A component whose responsibility
    /// mass vanishes is re-seeded at the worst-explained sample; a covariance that is not
    /// positive definite is repaired by diagonal jitter. k-means runs on z-scored columns so
    /// that signals of different units weigh alike. Restart r uses the random stream
    /// (`seed`, "gmm", K * 1000 + r), so the result does not depend on threads.
    pub fn fit(points: &Points, params: &CheckedGmmParams) -> GmmFit {
        let mut best: Option<GmmFit> = None;
        for r in 0..params.restarts {
            let fit = Self::fit_once(points, params, r);
            if best
                .as_ref()
                .is_none_or(|b| fit.log_likelihood > b.log_likelihood)
            {
                best = Some(fit);
            }
        }
        best.expect("at least one restart")
    }

    /// One EM run from the k-means initialisation of restart `restart`.
    pub fn fit_once(points: &Points, params: &CheckedGmmParams, restart: usize) -> GmmFit {
        let k = params.states;
        let mut rng = seed::stream(params.seed, "gmm", (k * 1000 + restart) as u64);
        let km = KMeans::fit(
            &standardized(points),
            &KMeansParams {
                clusters: k,
                restarts: params.kmeans_restarts,
                ..Default::default()
            },
            &mut rng,
        );
        let init = Self::from_labels(
            points,
            &km.labels,
            k,
            params.regularization,
            &params.min_std,
        );
        Self::em(points, init, params)
    }

    /// Mixture from hard labels: cluster fractions, means and covariances (+ `reg` I).
    fn from_labels(points: &Points, labels: &[usize], k: usize, reg: f64, min_std: &[f64]) -> Self {
        let d = points.dim();
        let var = points.variance();
        let mut priors = vec![0.0; k];
        let mut components = Vec::with_capacity(k);
        for (j, prior) in priors.iter_mut().enumerate() {
            let members: Vec<&[f64]> = points
                .rows()
                .zip(labels)
                .filter(|(_, l)| **l == j)
                .map(|(r, _)| r)
                .collect();
            *prior = members.len().max(1) as f64;
            let mean = if members.is_empty() {
                DVector::from_column_slice(&points.mean())
            } else {
                DVector::from_fn(d, |i, _| {
                    members.iter().map(|r| r[i]).sum::<f64>() / members.len() as f64
                })
            };
            let cov = if members.len() < 2 {
                DMatrix::from_diagonal(&DVector::from_column_slice(&var))
            } else {
                let mut c = DMatrix::zeros(d, d);
                for r in &members {
                    let dv = DVector::from_fn(d, |i, _| r[i] - mean[i]);
                    c += &dv * dv.transpose();
                }
                c / members.len() as f64
            } + DMatrix::identity(d, d) * reg;
            let cov = floor_covariance(cov, min_std);
            components.push(Gaussian::repaired(mean, cov, reg.max(1e-12)).0);
        }
        Self::new(priors, components)
    }

    /// EM from `init` until the per-sample gain is below `tolerance` or `max_iterations`.
    ///
    /// Each iteration is one fused pass over the samples (the E step's log-likelihood and the
    /// M step's sums together, `em_pass::pass`); the inner loops allocate nothing.
    pub fn em(points: &Points, init: Self, params: &CheckedGmmParams) -> GmmFit {
        let (n, d, k) = (points.len(), points.dim(), init.states());
        let mut gmm = init;
        let blocks = em_pass::Blocks::new(points);
        let mut ws = em_pass::Workspace::new(k, d);
        let mut sums = em_pass::Sums::new(k, d);
        let mut scores = em_pass::SampleScores::new(n);
        let mut trace = Vec::new();
        let mut converged = false;
        let mut repairs = 0;
        let mut iterations = 0;
        while iterations < params.max_iterations {
            let ll = gmm.pass(&blocks, &mut ws, Some(&mut sums), &mut scores);
            if let Some(&prev) = trace.last()
                && (ll - prev) / (n as f64) < params.tolerance
            {
                trace.push(ll);
                converged = true;
                break;
            }
            trace.push(ll);
            repairs += gmm.m_step(
                points,
                &sums,
                &scores,
                params.regularization,
                &params.min_std,
            );
            iterations += 1;
        }
        // Converged: the last pass scored the final mixture already.
        let log_likelihood = match trace.last() {
            Some(&ll) if converged => ll,
            _ => {
                let ll = gmm.pass(&blocks, &mut ws, None, &mut scores);
                trace.push(ll);
                ll
            }
        };
        GmmFit {
            gmm,
            log_likelihood,
            iterations,
            converged,
            trace,
            repairs,
        }
    }

    /// One fused E and M pass ([`em_pass::pass`]) under this mixture.
    fn pass(
        &self,
        blocks: &em_pass::Blocks,
        ws: &mut em_pass::Workspace,
        sums: Option<&mut em_pass::Sums>,
        scores: &mut em_pass::SampleScores,
    ) -> f64 {
        let log_priors: Vec<f64> = self.priors.iter().map(|p| p.ln()).collect();
        em_pass::pass(&self.components, &log_priors, blocks, ws, sums, scores)
    }

    /// Maximisation from a pass's sums, with regularisation; returns the number of repairs
    /// made.
    fn m_step(
        &mut self,
        points: &Points,
        sums: &em_pass::Sums,
        scores: &em_pass::SampleScores,
        reg: f64,
        min_std: &[f64],
    ) -> usize {
        let (n, d, k) = (points.len(), points.dim(), self.states());
        let mut repairs = 0;
        let mut taken = vec![false; n];
        // Every sample's ln p, taken once and only if a component is empty.
        let mut sample_ll: Option<Vec<f64>> = None;
        for j in 0..k {
            if sums.weight[j] < 1e-10 * n as f64 + f64::MIN_POSITIVE {
                // Empty component: re-seed at the sample the mixture explains worst.
                let sample_ll =
                    sample_ll.get_or_insert_with(|| (0..n).map(|i| scores.ln_p(i)).collect());
                let worst = (0..n)
                    .filter(|i| !taken[*i])
                    .fold(None, |a: Option<usize>, b| match a {
                        Some(a) if sample_ll[a] <= sample_ll[b] => Some(a),
                        _ => Some(b),
                    })
                    .unwrap_or(0);
                taken[worst] = true;
                let mean = DVector::from_column_slice(points.row(worst));
                let cov = DMatrix::from_diagonal(&DVector::from_column_slice(&points.variance()))
                    + DMatrix::identity(d, d) * reg;
                let cov = floor_covariance(cov, min_std);
                self.components[j] = Gaussian::repaired(mean, cov, reg.max(1e-12)).0;
                self.priors[j] = 1.0 / n as f64;
                repairs += 1;
                continue;
            }
            let (weight, mean, cov) = sums.moments(j);
            let cov = DMatrix::from_fn(d, d, |a, b| {
                let v = cov[a * d + b];
                if a == b { v + reg } else { v }
            });
            let cov = floor_covariance(cov, min_std);
            let (g, added) = Gaussian::repaired(DVector::from_vec(mean), cov, reg.max(1e-12));
            repairs += usize::from(added > 0.0);
            self.components[j] = g;
            self.priors[j] = weight / n as f64;
        }
        let s: f64 = self.priors.iter().sum();
        self.priors.iter_mut().for_each(|p| *p /= s);
        repairs
    }

    /// Total natural-log likelihood `sum_n ln p(x_n)`.
    pub fn log_likelihood(&self, points: &Points) -> f64 {
        let mut scratch = vec![0.0; points.dim()];
        let mut row = vec![0.0; self.states()];
        points
            .rows()
            .map(|x| {
                for (j, c) in self.components.iter().enumerate() {
                    row[j] = self.priors[j].ln() + c.log_density_with(x, &mut scratch);
                }
                log_sum_exp(&row)
            })
            .sum()
    }

    /// `ln N(x; mu_k, Sigma_k)` for every component, into `out` (K values).
    pub fn component_log_densities(&self, x: &[f64], scratch: &mut [f64], out: &mut [f64]) {
        for (o, c) in out.iter_mut().zip(&self.components) {
            *o = c.log_density_with(x, scratch);
        }
    }

    /// Responsibilities `p(k | x)` of every component for one sample.
    pub fn responsibilities(&self, x: &[f64]) -> Vec<f64> {
        let mut scratch = vec![0.0; self.dim()];
        let mut row: Vec<f64> = self
            .components
            .iter()
            .zip(&self.priors)
            .map(|(c, p)| p.ln() + c.log_density_with(x, &mut scratch))
            .collect();
        let lse = log_sum_exp(&row);
        row.iter_mut().for_each(|v| *v = (*v - lse).exp());
        row
    }

    /// The same mixture with components reordered: new component i is old `order[i]`.
    pub fn permuted(&self, order: &[usize]) -> Self {
        Self::new(
            order.iter().map(|&i| self.priors[i]).collect(),
            order.iter().map(|&i| self.components[i].clone()).collect(),
        )
    }

    /// The marginal mixture over the coordinates `keep`.
    pub fn marginal(&self, keep: &[usize]) -> Option<Self> {
        let comps = self
            .components
            .iter()
            .map(|c| c.marginal(keep))
            .collect::<Option<Vec<_>>>()?;
        Some(Self::new(self.priors.clone(), comps))
    }
}

/// Columns scaled to zero mean and unit variance (constant columns left centred).
fn standardized(points: &Points) -> Points {
    let (m, v) = (points.mean(), points.variance());
    let s: Vec<f64> = v
        .iter()
        .map(|v| if *v > 0.0 { v.sqrt() } else { 1.0 })
        .collect();
    let values = points
        .rows()
        .flat_map(|r| r.iter().zip(&m).zip(&s).map(|((x, m), s)| (x - m) / s))
        .collect();
    Points::new(values, points.dim())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;
    use rand_distr::{Distribution, StandardNormal};

    fn blobs(n: usize, seed: u64) -> Points {
        let mut rng = crate::seed::stream(seed, "test", 0);
        let mut v = Vec::new();
        for i in 0..n {
            let c = if i % 2 == 0 { [0.0, 0.0] } else { [5.0, 3.0] };
            let a: f64 = StandardNormal.sample(&mut rng);
            let b: f64 = StandardNormal.sample(&mut rng);
            v.extend([
                c[0] + a,
                c[1] + 0.5 * a + 0.3 * b + 0.0 * rng.random::<f64>(),
            ]);
        }
        Points::new(v, 2)
    }

    #[test]
    fn each_gmm_setting_out_of_range_is_named() {
        let bad = |p: GmmParams| p.check().unwrap_err().name;
        let d = GmmParams::default;
        assert!(d().check().is_ok());
        assert_eq!(bad(GmmParams { states: 0, ..d() }), "states");
        assert_eq!(bad(GmmParams { restarts: 0, ..d() }), "restarts");
        assert_eq!(
            bad(GmmParams {
                kmeans_restarts: 0,
                ..d()
            }),
            "kmeans_restarts"
        );
        assert_eq!(
            bad(GmmParams {
                max_iterations: 0,
                ..d()
            }),
            "max_iterations"
        );
        for t in [0.0, -1.0, f64::NAN] {
            assert_eq!(
                bad(GmmParams {
                    tolerance: t,
                    ..d()
                }),
                "tolerance"
            );
        }
        assert_eq!(
            bad(GmmParams {
                regularization: f64::INFINITY,
                ..d()
            }),
            "regularization"
        );
        assert_eq!(
            bad(GmmParams {
                min_std: vec![0.1, -0.1],
                ..d()
            }),
            "min_std"
        );
        let ok = d().check().unwrap();
        assert_eq!(ok.with_states(4).unwrap().states, 4);
        assert_eq!(ok.with_states(0).unwrap_err().name, "states");
    }

    #[test]
    fn one_component_log_likelihood_is_the_closed_form() {
        // K = 1, no regularisation: L = -N/2 (D ln 2 pi + ln|Sigma_ML| + D).
        let pts = blobs(200, 3);
        let fit = Gmm::fit(
            &pts,
            &GmmParams {
                states: 1,
                ..Default::default()
            }
            .check()
            .unwrap(),
        );
        let (n, d) = (pts.len() as f64, 2.0);
        let m = pts.mean();
        let mut s = [[0.0; 2]; 2];
        for r in pts.rows() {
            for a in 0..2 {
                for b in 0..2 {
                    s[a][b] += (r[a] - m[a]) * (r[b] - m[b]) / n;
                }
            }
        }
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        let want = -n / 2.0 * (d * super::super::gaussian::tests_ln_2pi() + det.ln() + d);
        assert!(
            (fit.log_likelihood - want).abs() < 1e-8 * want.abs(),
            "{} vs {want}",
            fit.log_likelihood
        );
    }

    #[test]
    fn finds_two_separated_components() {
        let fit = Gmm::fit(
            &blobs(400, 5),
            &GmmParams {
                states: 2,
                regularization: 1e-6,
                ..Default::default()
            }
            .check()
            .unwrap(),
        );
        let mut means: Vec<f64> = fit.gmm.components().iter().map(|c| c.mean()[0]).collect();
        means.sort_by(f64::total_cmp);
        assert!(
            (means[0] - 0.0).abs() < 0.3 && (means[1] - 5.0).abs() < 0.3,
            "{means:?}"
        );
        assert!((fit.gmm.priors()[0] - 0.5).abs() < 0.05);
    }

    #[test]
    fn more_states_than_structure_never_gives_nan() {
        let pts = Points::new(vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.5, 0.5], 2);
        let fit = Gmm::fit(
            &pts,
            &GmmParams {
                states: 4,
                regularization: 1e-6,
                ..Default::default()
            }
            .check()
            .unwrap(),
        );
        assert!(fit.log_likelihood.is_finite());
        assert!(fit.gmm.priors().iter().all(|p| p.is_finite() && *p >= 0.0));
    }

    #[test]
    fn covariance_floor_bounds_below_and_keeps_what_is_above() {
        // Above the floor: unchanged.
        let wide = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 3.0]);
        assert_eq!(floor_covariance(wide.clone(), &[1.0, 1.0]), wide);
        // A thin, tilted ellipse: after the floor, S - F is positive semi-definite, the large
        // axis is kept, and the small one lifted exactly to the floor (whitened eigenvalue 1).
        let thin = DMatrix::from_row_slice(2, 2, &[2.0, 1.99, 1.99, 2.0]);
        let f = [0.5, 0.5];
        let out = floor_covariance(thin, &f);
        let diff = &out - DMatrix::from_diagonal(&DVector::from_vec(vec![0.25, 0.25]));
        let e = nalgebra::SymmetricEigen::new(diff).eigenvalues;
        assert!(e.iter().all(|&l| l > -1e-12), "{e}");
        let w = nalgebra::SymmetricEigen::new(&out / 0.25).eigenvalues;
        let (lo, hi) = (w.min(), w.max());
        assert!(
            (lo - 1.0).abs() < 1e-12 && (hi - 3.99 / 0.25).abs() < 1e-9,
            "{w}"
        );
        // A zero floor leaves its dimension (and its cross terms) alone: the time column of
        // the joint encoding.
        let tc = DMatrix::from_row_slice(2, 2, &[1e-4, 1e-5, 1e-5, 1e-6]);
        let out = floor_covariance(tc.clone(), &[0.0, 0.01]);
        assert_eq!(out[(0, 0)], tc[(0, 0)]);
        assert_eq!(out[(0, 1)], tc[(0, 1)]);
        assert!((out[(1, 1)] - 1e-4).abs() < 1e-15);
        assert!(out.clone().cholesky().is_some());
        assert_eq!(floor_covariance(tc.clone(), &[]), tc);
    }
}
