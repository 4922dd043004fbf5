use super::{Gmm, Points};

/// A discrete-state HMM `{Pi, A}` whose emissions B are given from outside as log-likelihood
/// tables (paper section III-A.3: B is the GMM's states, only Pi and A are learned).
///
/// Emission tables are row-major `T x K`: entry `(t, k)` is `ln b_k(x_t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Hmm {
    initial: Vec<f64>,
    transition: Vec<f64>,
}

/// Settings of [`Hmm::baum_welch`].
#[derive(Debug, Clone)]
pub struct BaumWelchParams {
    /// Iterations at most (default 200).
    pub max_iterations: usize,
    /// Stop when the mean log-likelihood gain per sample is below this (default 1e-6).
    pub tolerance: f64,
}

impl Default for BaumWelchParams {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            tolerance: 1e-6,
        }
    }
}

/// Result of [`Hmm::baum_welch`].
#[derive(Debug, Clone)]
pub struct HmmFit {
    /// The learned HMM.
    pub hmm: Hmm,
    /// Total log-likelihood of all training sequences under `hmm`.
    pub log_likelihood: f64,
    /// Iterations run.
    pub iterations: usize,
    /// Log-likelihood before each re-estimation, then the final value.
    pub trace: Vec<f64>,
}

/// State posteriors of one sequence from the scaled forward-backward pass.
#[derive(Debug, Clone)]
pub struct Posteriors {
    /// `gamma_t(k) = p(q_t = k | X)`, row-major `T x K`.
    pub gamma: Vec<f64>,
    /// `sum_t xi_t(i, j) = sum_t p(q_t = i, q_t+1 = j | X)`, row-major `K x K`.
    pub xi_sum: Vec<f64>,
    /// `ln p(X | model)`.
    pub log_likelihood: f64,
}

impl Hmm {
    /// An HMM from an initial distribution and row-major transition rows.
    pub fn new(initial: Vec<f64>, transition: Vec<Vec<f64>>) -> Self {
        let k = initial.len();
        assert!(
            transition.len() == k && transition.iter().all(|r| r.len() == k),
            "transition must be K x K"
        );
        Self {
            initial,
            transition: transition.concat(),
        }
    }

    /// Uniform Pi and A: the unbiased start of Baum-Welch.
    pub fn uniform(states: usize) -> Self {
        let p = 1.0 / states as f64;
        Self {
            initial: vec![p; states],
            transition: vec![p; states * states],
        }
    }

    /// K.
    pub fn states(&self) -> usize {
        self.initial.len()
    }

    /// Pi.
    pub fn initial(&self) -> &[f64] {
        &self.initial
    }

    /// A as rows.
    pub fn transition(&self) -> Vec<Vec<f64>> {
        self.transition
            .chunks(self.states())
            .map(<[f64]>::to_vec)
            .collect()
    }

    /// The same HMM with states reordered: new state i is old `order[i]`.
    pub fn permuted(&self, order: &[usize]) -> Self {
        let k = self.states();
        let initial = order.iter().map(|&i| self.initial[i]).collect();
        let transition = order
            .iter()
            .map(|&i| order.iter().map(|&j| self.transition[i * k + j]).collect())
            .collect();
        Self::new(initial, transition)
    }

    /// `ln p(X | model)` by the forward algorithm (Rabiner 1989, eq. 19-21), scaled.
    ///
    /// Each step's emissions are shifted by their maximum `m_t` before exponentiating and the
    /// forward variables renormalised by `c_t`, so `ln p = sum_t (ln c_t + m_t)` never
    /// underflows, however long or unlikely the sequence. `-inf` if the sequence is impossible.
    pub fn log_likelihood(&self, log_b: &[f64]) -> f64 {
        self.forward_steps(log_b, |_| {})
    }

    /// [`log_likelihood`](Self::log_likelihood) (the same number) and the forward algorithm's
    /// per-sample terms `ln p(x_t | x_1..x_{t-1}) = ln c_t + m_t` it is the sum of, one per row
    /// of `log_b`; for an impossible sequence `-inf` and the terms before the impossible row.
    pub fn log_likelihood_and_steps(&self, log_b: &[f64]) -> (f64, Vec<f64>) {
        let mut steps = Vec::with_capacity(log_b.len() / self.states().max(1));
        let total = self.forward_steps(log_b, |v| steps.push(v));
        (total, steps)
    }

    /// The scaled forward pass: calls `step(ln c_t + m_t)` at each row and returns the running
    /// sum, `-inf` (with no call for that row) once a row is impossible.
    fn forward_steps(&self, log_b: &[f64], mut step: impl FnMut(f64)) -> f64 {
        let k = self.states();
        let mut alpha = vec![0.0; k];
        let mut next = vec![0.0; k];
        let mut b = vec![0.0; k];
        let mut total = 0.0;
        for (t, row) in log_b.chunks_exact(k).enumerate() {
            let m = shifted(row, &mut b);
            if t == 0 {
                for j in 0..k {
                    next[j] = self.initial[j] * b[j];
                }
            } else {
                self.propagate(&alpha, &b, &mut next);
            }
            let c: f64 = next.iter().sum();
            if c <= 0.0 || !m.is_finite() {
                return f64::NEG_INFINITY;
            }
            next.iter_mut().for_each(|v| *v /= c);
            std::mem::swap(&mut alpha, &mut next);
            let term = c.ln() + m;
            step(term);
            total += term;
        }
        total
    }

    fn propagate(&self, alpha: &[f64], b: &[f64], out: &mut [f64]) {
        let k = self.states();
        out.iter_mut().for_each(|v| *v = 0.0);
        for (i, a) in alpha.iter().enumerate() {
            if *a == 0.0 {
                continue;
            }
            for (o, t) in out.iter_mut().zip(&self.transition[i * k..(i + 1) * k]) {
                *o += a * t;
            }
        }
        for (o, bj) in out.iter_mut().zip(b) {
            *o *= bj;
        }
    }

    /// Scaled forward-backward: state posteriors and summed pair posteriors (Rabiner eq. 37-38).
    pub fn posteriors(&self, log_b: &[f64]) -> Posteriors {
        let k = self.states();
        let table = Shifted::new(log_b, k);
        let mut ws = ForwardBackward::default();
        let mut gamma = vec![0.0; table.m.len() * k];
        let (log_likelihood, xi_sum) = self.forward_backward(&table, &mut ws, &mut gamma);
        if !log_likelihood.is_finite() {
            gamma.iter_mut().for_each(|g| *g = f64::NAN);
        }
        Posteriors {
            gamma,
            xi_sum,
            log_likelihood,
        }
    }

    /// The forward-backward pass over a shifted emission table, reusing `ws`: returns
    /// `ln p(X)` (`-inf` for an impossible sequence, the rest then unset) and the summed pair
    /// posteriors; fills `gamma` with the state posteriors at the steps it holds (all of them,
    /// or only the first when it holds K values, as Baum-Welch needs).
    fn forward_backward(
        &self,
        table: &Shifted,
        ws: &mut ForwardBackward,
        gamma: &mut [f64],
    ) -> (f64, Vec<f64>) {
        let k = self.states();
        let (b, t_len) = (&table.b, table.m.len());
        ws.alpha.resize(t_len * k, 0.0);
        ws.scale.resize(t_len, 0.0);
        let (alpha, scale) = (&mut ws.alpha, &mut ws.scale);
        let mut log_likelihood = 0.0;
        for t in 0..t_len {
            let m = table.m[t];
            let (prev, cur) = alpha.split_at_mut(t * k);
            let cur = &mut cur[..k];
            if t == 0 {
                for j in 0..k {
                    cur[j] = self.initial[j] * b[j];
                }
            } else {
                self.propagate(&prev[(t - 1) * k..], &b[t * k..(t + 1) * k], cur);
            }
            let c: f64 = cur.iter().sum();
            if c <= 0.0 || !m.is_finite() {
                return (f64::NEG_INFINITY, vec![0.0; k * k]);
            }
            cur.iter_mut().for_each(|v| *v /= c);
            scale[t] = c;
            log_likelihood += c.ln() + m;
        }
        let all = gamma.len() == t_len * k;
        let mut beta = vec![1.0; k];
        let mut xi_sum = vec![0.0; k * k];
        let mut tmp = vec![0.0; k];
        for t in (0..t_len).rev() {
            if all || t == 0 {
                let g = &mut gamma[if all { t * k } else { 0 }..][..k];
                for j in 0..k {
                    g[j] = alpha[t * k + j] * beta[j];
                }
                let sum: f64 = g.iter().sum();
                g.iter_mut().for_each(|v| *v /= sum);
            }
            if t == 0 {
                break;
            }
            // tmp_j = b_t(j) beta_t(j) / c_t; xi_{t-1}(i, j) = alpha_{t-1}(i) A_ij tmp_j.
            for j in 0..k {
                tmp[j] = b[t * k + j] * beta[j] / scale[t];
            }
            for i in 0..k {
                let a = alpha[(t - 1) * k + i];
                let row = &self.transition[i * k..(i + 1) * k];
                let mut s = 0.0;
                for j in 0..k {
                    let v = row[j] * tmp[j];
                    xi_sum[i * k + j] += a * v;
                    s += v;
                }
                beta[i] = s;
            }
        }
        (log_likelihood, xi_sum)
    }

    /// Baum-Welch over several sequences with the emissions held fixed: re-estimates Pi (mean
    /// first-step posterior) and A (expected transitions over expected departures) until the
    /// gain per sample is below the tolerance. Zeros in `init` stay zero (left-right structures
    /// are kept), other entries stay at least 1e-12; a state never left keeps its previous row.
    pub fn baum_welch(init: Self, sequences: &[Vec<f64>], params: &BaumWelchParams) -> HmmFit {
        let k = init.states();
        // Entries allowed by the initial structure never fall below this floor: a transition the
        // training sequences happen not to use stays possible (a new demonstration is scored, not
        // declared impossible), while structural zeros stay zero.
        const FLOOR: f64 = 1e-12;
        let allowed: Vec<bool> = init.transition.iter().map(|v| *v > 0.0).collect();
        let allowed_initial: Vec<bool> = init.initial.iter().map(|v| *v > 0.0).collect();
        let samples: usize = sequences.iter().map(|s| s.len() / k).sum();
        // The emissions are fixed: exponentiated once, not at every iteration.
        let tables: Vec<Shifted> = sequences.iter().map(|s| Shifted::new(s, k)).collect();
        let mut ws = ForwardBackward::default();
        let mut first = vec![0.0; k];
        let mut hmm = init;
        let mut trace = Vec::new();
        let mut iterations = 0;
        loop {
            let mut initial = vec![0.0; k];
            let mut counts = vec![0.0; k * k];
            let mut total = 0.0;
            for table in &tables {
                let (log_likelihood, xi_sum) = hmm.forward_backward(table, &mut ws, &mut first);
                total += log_likelihood;
                if !log_likelihood.is_finite() {
                    continue;
                }
                for (v, g) in initial.iter_mut().zip(&first) {
                    *v += g;
                }
                for (c, x) in counts.iter_mut().zip(&xi_sum) {
                    *c += x;
                }
            }
            let done = trace
                .last()
                .is_some_and(|prev: &f64| (total - prev) / (samples as f64) < params.tolerance);
            trace.push(total);
            if done || iterations >= params.max_iterations || !total.is_finite() {
                return HmmFit {
                    hmm,
                    log_likelihood: total,
                    iterations,
                    trace,
                };
            }
            let s: f64 = initial.iter().sum();
            if s > 0.0 {
                hmm.initial = initial
                    .iter()
                    .zip(&allowed_initial)
                    .map(|(v, a)| if *a { (v / s).max(FLOOR) } else { 0.0 })
                    .collect();
                let s: f64 = hmm.initial.iter().sum();
                hmm.initial.iter_mut().for_each(|v| *v /= s);
            }
            for i in 0..k {
                let row = &counts[i * k..(i + 1) * k];
                let s: f64 = row.iter().sum();
                if s > 0.0 {
                    for j in 0..k {
                        hmm.transition[i * k + j] = if allowed[i * k + j] {
                            (row[j] / s).max(FLOOR)
                        } else {
                            0.0
                        };
                    }
                    let s: f64 = hmm.transition[i * k..(i + 1) * k].iter().sum();
                    hmm.transition[i * k..(i + 1) * k]
                        .iter_mut()
                        .for_each(|v| *v /= s);
                }
            }
            iterations += 1;
        }
    }
}

/// An emission table shifted step by step: `b_t(j) = exp(ln b_t(j) - m_t)`, `m_t = max_j ln b_t(j)`.
struct Shifted {
    b: Vec<f64>,
    m: Vec<f64>,
}

impl Shifted {
    fn new(log_b: &[f64], k: usize) -> Self {
        let mut b = vec![0.0; log_b.len()];
        let m = log_b
            .chunks_exact(k)
            .zip(b.chunks_exact_mut(k))
            .map(|(row, out)| shifted(row, out))
            .collect();
        Self { b, m }
    }
}

/// The forward pass's buffers, kept between Baum-Welch iterations.
#[derive(Default)]
struct ForwardBackward {
    alpha: Vec<f64>,
    scale: Vec<f64>,
}

/// `out = exp(row - max(row))`; returns the max (the scaling offset `m_t`).
fn shifted(row: &[f64], out: &mut [f64]) -> f64 {
    let m = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for (o, v) in out.iter_mut().zip(row) {
        *o = (v - m).exp();
    }
    m
}

/// The emission table `ln N(x_t; mu_k, Sigma_k)` of a sequence under a GMM's states.
pub fn emission_table(gmm: &Gmm, points: &Points) -> Vec<f64> {
    let k = gmm.states();
    let mut out = vec![0.0; points.len() * k];
    let mut scratch = vec![0.0; gmm.dim()];
    for (n, x) in points.rows().enumerate() {
        gmm.component_log_densities(x, &mut scratch, &mut out[n * k..(n + 1) * k]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn umbrella() -> (Hmm, Vec<f64>) {
        let hmm = Hmm::new(vec![0.5, 0.5], vec![vec![0.7, 0.3], vec![0.3, 0.7]]);
        let obs = [(0.9, 0.2), (0.9, 0.2), (0.1, 0.8), (0.9, 0.2), (0.9, 0.2)];
        (
            hmm,
            obs.iter()
                .flat_map(|(a, b)| [f64::ln(*a), f64::ln(*b)])
                .collect(),
        )
    }

    #[test]
    fn umbrella_forward_matches_published_value() {
        // Russell & Norvig's umbrella world: P(u1..u5) with u3 = no umbrella.
        let (hmm, log_b) = umbrella();
        assert!((hmm.log_likelihood(&log_b) - (-3.372_502_044_3)).abs() < 1e-9);
    }

    #[test]
    fn forward_steps_are_the_predictive_terms_and_sum_to_the_log_likelihood() {
        let (hmm, log_b) = umbrella();
        let (ll, steps) = hmm.log_likelihood_and_steps(&log_b);
        assert_eq!(ll, hmm.log_likelihood(&log_b));
        assert_eq!(steps.len(), 5);
        // Day 1: p(u1) = 0.5 * 0.9 + 0.5 * 0.2 = 0.55 (Russell & Norvig's umbrella world).
        assert!((steps[0] - 0.55f64.ln()).abs() < 1e-12);
        // Day 2: the filtered rain belief after u1 is 0.45 / 0.55 = 0.818; predicted
        // 0.7 * 0.818 + 0.3 * 0.182 = 0.627, so p(u2 | u1) = 0.627 * 0.9 + 0.373 * 0.2.
        let rain = 0.45 / 0.55;
        let pred = 0.7 * rain + 0.3 * (1.0 - rain);
        assert!((steps[1] - f64::ln(pred * 0.9 + (1.0 - pred) * 0.2)).abs() < 1e-12);
        let total: f64 = steps.iter().sum();
        assert!((total - hmm.log_likelihood(&log_b)).abs() < 1e-12);
        // An impossible third day: -inf, and the two days' terms before it.
        let mut impossible = log_b.clone();
        impossible[4] = f64::NEG_INFINITY;
        impossible[5] = f64::NEG_INFINITY;
        let (ll, before) = hmm.log_likelihood_and_steps(&impossible);
        assert_eq!(ll, f64::NEG_INFINITY);
        assert_eq!(before, steps[..2]);
    }

    #[test]
    fn forward_and_backward_agree() {
        let (hmm, log_b) = umbrella();
        let p = hmm.posteriors(&log_b);
        assert!((p.log_likelihood - hmm.log_likelihood(&log_b)).abs() < 1e-12);
        // Smoothed posterior of rain at day 1 from the textbook example (Russell & Norvig, 2 days):
        // with evidence u1, u2 only it is 0.883; check gamma rows sum to one here.
        for row in p.gamma.chunks(2) {
            assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        // sum_ij xi = T - 1
        assert!((p.xi_sum.iter().sum::<f64>() - 4.0).abs() < 1e-12);
    }

    #[test]
    fn smoothing_matches_textbook_two_day_example() {
        // Russell & Norvig 15.2: P(R1 | u1, u2) = <0.883, 0.117>.
        let hmm = Hmm::new(vec![0.5, 0.5], vec![vec![0.7, 0.3], vec![0.3, 0.7]]);
        let log_b: Vec<f64> = [0.9f64, 0.2, 0.9, 0.2].iter().map(|v| v.ln()).collect();
        let p = hmm.posteriors(&log_b);
        assert!((p.gamma[0] - 0.883).abs() < 5e-4, "{}", p.gamma[0]);
    }

    #[test]
    fn long_sequences_do_not_underflow() {
        let (hmm, log_b) = umbrella();
        let long: Vec<f64> = log_b
            .iter()
            .cycle()
            .take(2 * 20_000)
            .map(|v| v - 50.0)
            .collect();
        let ll = hmm.log_likelihood(&long);
        assert!(ll.is_finite() && ll < -1e6);
    }

    #[test]
    fn baum_welch_keeps_a_left_right_structure() {
        // Three states visited in order: emissions make state k likely in the k-th third.
        let k = 3;
        let seq: Vec<f64> = (0..30)
            .flat_map(|t| (0..k).map(move |j| if j == t / 10 { -0.1 } else { -4.0 }))
            .collect();
        let init = Hmm::new(
            vec![1.0, 0.0, 0.0],
            vec![
                vec![0.5, 0.5, 0.0],
                vec![0.0, 0.5, 0.5],
                vec![0.0, 0.0, 1.0],
            ],
        );
        let fit = Hmm::baum_welch(init, &[seq.clone(), seq], &BaumWelchParams::default());
        let a = fit.hmm.transition();
        assert_eq!(a[1][0], 0.0);
        assert_eq!(a[2][0], 0.0);
        assert_eq!(a[2][1], 0.0);
        assert_eq!(a[0][2], 0.0);
        assert!(a[0][0] > 0.8 && a[1][1] > 0.8);
        assert!(fit.trace.windows(2).all(|w| w[1] >= w[0] - 1e-9));
    }
}
