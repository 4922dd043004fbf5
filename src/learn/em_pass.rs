//! One EM iteration as a single pass over the samples, in blocks of [`BLOCK`]: the E step's
//! responsibilities of a block are turned into the M step's sums before the next block is read.
//!
//! The samples are stored column by column inside each block ([`Blocks`]), so every inner loop
//! runs across the block's samples: the compiler vectorises them (each sample's arithmetic is
//! the scalar one, in the same order), and the sums over samples are kept in [`LANES`]
//! partial sums. The M step's second moments are taken about the component's mean at the
//! start of the pass (the shifted-data form, `S = sum r (x - c)(x - c)^T - N_k d d^T` with
//! `d = mu_new - c`): one pass instead of two, and `d` is the small step of one EM iteration,
//! so nothing cancels.

use super::{Gaussian, Points};

/// Samples per block.
pub(super) const BLOCK: usize = 64;

/// Samples processed together in registers, and the partial sums of a sum over samples.
pub(super) const LANES: usize = 8;

/// The samples of a [`Points`] in blocks of [`BLOCK`], column-major inside each block: block b,
/// dimension a, lane l is sample `b * BLOCK + l`'s value a.
pub(super) struct Blocks {
    n: usize,
    d: usize,
    values: Vec<f64>,
}

impl Blocks {
    /// The points rearranged (the last block may be short).
    pub(super) fn new(points: &Points) -> Self {
        let (n, d) = (points.len(), points.dim());
        let mut values = vec![0.0; n.div_ceil(BLOCK) * BLOCK * d];
        for (i, x) in points.rows().enumerate() {
            let (b, l) = (i / BLOCK, i % BLOCK);
            for (a, v) in x.iter().enumerate() {
                values[(b * d + a) * BLOCK + l] = *v;
            }
        }
        Self { n, d, values }
    }

    /// Blocks as (first sample, samples in it, the block's values).
    pub(super) fn iter(&self) -> impl Iterator<Item = (usize, usize, &[f64])> {
        self.values
            .chunks_exact(self.d * BLOCK)
            .enumerate()
            .map(move |(b, v)| {
                let first = b * BLOCK;
                (first, BLOCK.min(self.n - first), v)
            })
    }

    /// Dimension a of a block's `len` samples.
    pub(super) fn column(block: &[f64], a: usize, len: usize) -> &[f64] {
        &block[a * BLOCK..a * BLOCK + len]
    }
}

/// The M step's sums over one pass: `N_k = sum r`, `sum r (x - c_k)` and the lower triangle of
/// `sum r (x - c_k)(x - c_k)^T`, with `c_k` the component's mean during the pass.
pub(super) struct Sums {
    d: usize,
    /// N_k per component.
    pub(super) weight: Vec<f64>,
    /// K x D first moments about c_k.
    first: Vec<f64>,
    /// K x D x D second moments about c_k (lower triangle, row-major).
    second: Vec<f64>,
    /// K x D: the shift c_k.
    shift: Vec<f64>,
}

impl Sums {
    pub(super) fn new(k: usize, d: usize) -> Self {
        Self {
            d,
            weight: vec![0.0; k],
            first: vec![0.0; k * d],
            second: vec![0.0; k * d * d],
            shift: vec![0.0; k * d],
        }
    }

    /// Component j's weight N_j, mean and (unregularised) covariance.
    pub(super) fn moments(&self, j: usize) -> (f64, Vec<f64>, Vec<f64>) {
        let d = self.d;
        let w = self.weight[j];
        let c = &self.shift[j * d..(j + 1) * d];
        let first = &self.first[j * d..(j + 1) * d];
        let step: Vec<f64> = first.iter().map(|f| f / w).collect();
        let mean = c.iter().zip(&step).map(|(c, s)| c + s).collect();
        let s = &self.second[j * d * d..(j + 1) * d * d];
        let mut cov = vec![0.0; d * d];
        for a in 0..d {
            for b in 0..=a {
                let v = s[a * d + b] / w - step[a] * step[b];
                cov[a * d + b] = v;
                cov[b * d + a] = v;
            }
        }
        (w, mean, cov)
    }
}

/// Scratch of one pass, allocated once per fit.
pub(super) struct Workspace {
    /// K x BLOCK log terms, then responsibilities.
    terms: Vec<f64>,
    /// D x BLOCK forward-substitution values, then centred samples.
    y: Vec<f64>,
    /// D x BLOCK weighted centred samples.
    wy: Vec<f64>,
    dot: Vec<f64>,
    max: Vec<f64>,
    sum: Vec<f64>,
}

impl Workspace {
    pub(super) fn new(k: usize, d: usize) -> Self {
        Self {
            terms: vec![0.0; k * BLOCK],
            y: vec![0.0; d * BLOCK],
            wy: vec![0.0; d * BLOCK],
            dot: vec![0.0; BLOCK],
            max: vec![0.0; BLOCK],
            sum: vec![0.0; BLOCK],
        }
    }
}

/// `ln pi_k + ln N(x; mu_k, Sigma_k)` of one block's samples into `out` (`len` values, or up
/// to the next multiple of [`LANES`]: the block's padding is finite), by forward substitution
/// with the Cholesky factor, across the samples. Dimensions up to 8 run with the size known at
/// compile time, [`LANES`] samples at once held in registers; each sample's arithmetic is the
/// scalar forward substitution's, in its order.
#[inline(always)]
fn log_terms(
    g: &Gaussian,
    log_prior: f64,
    block: &[f64],
    len: usize,
    ws_y: &mut [f64],
    dot: &mut [f64],
    out: &mut [f64],
) {
    match g.dim() {
        1 => log_terms_fixed::<1>(g, log_prior, block, len, out),
        2 => log_terms_fixed::<2>(g, log_prior, block, len, out),
        3 => log_terms_fixed::<3>(g, log_prior, block, len, out),
        4 => log_terms_fixed::<4>(g, log_prior, block, len, out),
        5 => log_terms_fixed::<5>(g, log_prior, block, len, out),
        6 => log_terms_fixed::<6>(g, log_prior, block, len, out),
        7 => log_terms_fixed::<7>(g, log_prior, block, len, out),
        8 => log_terms_fixed::<8>(g, log_prior, block, len, out),
        _ => log_terms_any(g, log_prior, block, len, ws_y, dot, out),
    }
}

#[inline(always)]
fn log_terms_fixed<const D: usize>(
    g: &Gaussian,
    log_prior: f64,
    block: &[f64],
    len: usize,
    out: &mut [f64],
) {
    let (mu, packed, inv) = (
        &g.mean().as_slice()[..D],
        &g.packed()[..D * (D - 1) / 2],
        &g.inv_diag()[..D],
    );
    let c = log_prior + g.log_norm();
    for chunk in 0..len.div_ceil(LANES) {
        let s = chunk * LANES;
        let mut y = [[0.0; LANES]; D];
        let mut acc = [0.0; LANES];
        let mut row = 0;
        for i in 0..D {
            let mut dot = [0.0; LANES];
            for j in 0..i {
                let lij = packed[row + j];
                for l in 0..LANES {
                    dot[l] += lij * y[j][l];
                }
            }
            let x = &block[i * BLOCK + s..i * BLOCK + s + LANES];
            for l in 0..LANES {
                let v = (x[l] - mu[i] - dot[l]) * inv[i];
                y[i][l] = v;
                acc[l] += v * v;
            }
            row += i;
        }
        for (o, a) in out[s..s + LANES].iter_mut().zip(acc) {
            *o = c - 0.5 * a;
        }
    }
}

fn log_terms_any(
    g: &Gaussian,
    log_prior: f64,
    block: &[f64],
    len: usize,
    ws_y: &mut [f64],
    dot: &mut [f64],
    out: &mut [f64],
) {
    let d = g.dim();
    let (mu, packed, inv) = (g.mean().as_slice(), g.packed(), g.inv_diag());
    let out = &mut out[..len];
    out.iter_mut().for_each(|v| *v = 0.0);
    let mut row = 0;
    for i in 0..d {
        let dot = &mut dot[..len];
        dot.iter_mut().for_each(|v| *v = 0.0);
        let (done, rest) = ws_y.split_at_mut(i * BLOCK);
        for (l, lij) in packed[row..row + i].iter().enumerate() {
            for (s, y) in dot.iter_mut().zip(&done[l * BLOCK..l * BLOCK + len]) {
                *s += lij * y;
            }
        }
        let yi = &mut rest[..len];
        let x = Blocks::column(block, i, len);
        let (m, iv) = (mu[i], inv[i]);
        for (((y, x), s), o) in yi.iter_mut().zip(x).zip(dot.iter()).zip(out.iter_mut()) {
            let v = (x - m - s) * iv;
            *y = v;
            *o += v * v;
        }
        row += i;
    }
    let c = log_prior + g.log_norm();
    out.iter_mut().for_each(|o| *o = c - 0.5 * *o);
}

/// `e^x` for `x <= 0`, written without branches so that a loop of it vectorises (libm's `exp`
/// is a call per value): Cody-Waite reduction `x = k ln 2 + r`, `|r| <= ln 2 / 2`, the
/// rational approximation of Cephes' `exp` (relative error about 1 ulp) for `e^r`, and `2^k`
/// built in the exponent bits. Inputs are clamped at -700 (`e^-700` is about 1e-304, far under
/// any sum it enters; [`pass`] zeroes everything below `e^-40` anyway). (A Taylor polynomial
/// of degree 13 instead, without the division, measured slower: its Horner chain is longer.)
#[inline(always)]
#[allow(clippy::excessive_precision)] // Cephes' constants, as published.
pub(super) fn exp_nonpositive(x: f64) -> f64 {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
    // 1.5 * 2^52: adding it rounds to an integer held in the low mantissa bits.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    const P: [f64; 3] = [
        1.261_771_930_748_105_908_78e-4,
        3.029_944_077_074_419_613_00e-2,
        9.999_999_999_999_999_999_10e-1,
    ];
    const Q: [f64; 4] = [
        3.001_985_051_386_644_550_42e-6,
        2.524_483_403_496_841_041_92e-3,
        2.272_655_482_081_550_287_66e-1,
        2.000_000_000_000_000_000_09,
    ];
    let x = x.max(-700.0);
    let t = x * LOG2E + ROUND;
    let k = t - ROUND;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let rr = r * r;
    let p = r * ((P[0] * rr + P[1]) * rr + P[2]);
    let q = ((Q[0] * rr + Q[1]) * rr + Q[2]) * rr + Q[3];
    let e = 1.0 + 2.0 * (p / (q - p));
    let k_int = (t.to_bits() as i64).wrapping_sub(ROUND.to_bits() as i64);
    e * f64::from_bits(((k_int + 1023) << 52) as u64)
}

/// `sum_l a_l b_l` in [`LANES`] partial sums.
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; LANES];
    let (ca, cb) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..LANES {
            acc[l] += x[l] * y[l];
        }
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// [`dot`] of `a` with four vectors at once (each sum in the same order as `dot`'s).
#[inline(always)]
fn dots4(a: &[f64], b: [&[f64]; 4]) -> [f64; 4] {
    let mut acc = [[0.0; LANES]; 4];
    let whole = a.len() / LANES * LANES;
    for chunk in 0..whole / LANES {
        let s = chunk * LANES;
        let x = &a[s..s + LANES];
        for (acc, b) in acc.iter_mut().zip(&b) {
            let y = &b[s..s + LANES];
            for l in 0..LANES {
                acc[l] += x[l] * y[l];
            }
        }
    }
    let mut out = [0.0; 4];
    for ((o, acc), b) in out.iter_mut().zip(&acc).zip(&b) {
        let tail: f64 = a[whole..].iter().zip(&b[whole..]).map(|(x, y)| x * y).sum();
        *o = ((acc[0] + acc[4]) + (acc[1] + acc[5]))
            + ((acc[2] + acc[6]) + (acc[3] + acc[7]))
            + tail;
    }
    out
}

/// `sum_l a_l` in [`LANES`] partial sums.
#[inline(always)]
fn total(a: &[f64]) -> f64 {
    let mut acc = [0.0; LANES];
    let c = a.chunks_exact(LANES);
    let tail: f64 = c.remainder().iter().sum();
    for x in c {
        for l in 0..LANES {
            acc[l] += x[l];
        }
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// Adds one block's responsibilities `r` of component j, whose sum is `weight`, to the sums.
#[inline(always)]
fn accumulate(
    sums: &mut Sums,
    j: usize,
    r: &[f64],
    weight: f64,
    block: &[f64],
    ws_y: &mut [f64],
    ws_wy: &mut [f64],
) {
    let (d, len) = (sums.d, r.len());
    sums.weight[j] += weight;
    let c = &sums.shift[j * d..(j + 1) * d];
    for a in 0..d {
        let x = Blocks::column(block, a, len);
        let (y, wy) = (
            &mut ws_y[a * BLOCK..a * BLOCK + len],
            &mut ws_wy[a * BLOCK..a * BLOCK + len],
        );
        for (((y, wy), x), w) in y.iter_mut().zip(wy.iter_mut()).zip(x).zip(r) {
            *y = x - c[a];
            *wy = w * *y;
        }
    }
    let first = &mut sums.first[j * d..(j + 1) * d];
    let second = &mut sums.second[j * d * d..(j + 1) * d * d];
    let y = |b: usize| &ws_y[b * BLOCK..b * BLOCK + len];
    for a in 0..d {
        let wa = &ws_wy[a * BLOCK..a * BLOCK + len];
        first[a] += total(wa);
        // Four products of a row at a time: `wa` is read once for the four.
        let mut b = 0;
        while b + 4 <= a + 1 {
            let four = dots4(wa, [y(b), y(b + 1), y(b + 2), y(b + 3)]);
            for (q, v) in four.iter().enumerate() {
                second[a * d + b + q] += v;
            }
            b += 4;
        }
        for b in b..=a {
            second[a * d + b] += dot(wa, y(b));
        }
    }
}

/// Each sample's `ln p(x_n) = m_n + ln s_n` kept as its two parts (the largest log term and the
/// sum of the exponentials shifted by it), so that a pass takes one logarithm a block, not one
/// a sample; [`Self::ln_p`] takes it for the samples that need it.
pub(super) struct SampleScores {
    max: Vec<f64>,
    sum: Vec<f64>,
}

impl SampleScores {
    pub(super) fn new(n: usize) -> Self {
        Self {
            max: vec![0.0; n],
            sum: vec![1.0; n],
        }
    }

    /// `ln p(x_n)` (`-inf` for a sample no component can explain).
    pub(super) fn ln_p(&self, n: usize) -> f64 {
        if self.max[n].is_finite() {
            self.max[n] + self.sum[n].ln()
        } else {
            self.max[n]
        }
    }
}

/// One pass: fills `scores` with every `ln p(x_n)` and returns the total log-likelihood of
/// `components` (with `ln pi_k` in `log_priors`); when `sums` is given, it is reset and filled
/// with the M step's sums over the responsibilities.
///
/// Responsibilities below e^-40 of a sample's largest are exactly zero: they change neither
/// the sum (they are under its rounding) nor, measurably, the M step; a component with no
/// responsibility in a block skips that block's sums. A sample no component can explain
/// (every term -inf) gets uniform responsibilities and `ln p = -inf`, as the scalar E step did.
pub(super) fn pass(
    components: &[Gaussian],
    log_priors: &[f64],
    blocks: &Blocks,
    ws: &mut Workspace,
    sums: Option<&mut Sums>,
    scores: &mut SampleScores,
) -> f64 {
    with_simd(
        #[inline(always)]
        || pass_portable(components, log_priors, blocks, ws, sums, scores),
    )
}

/// `f()`, compiled for AVX-512 (8 samples per instruction) or AVX2 (4) when the CPU has them,
/// instead of the portable build's SSE2 (2). Without FMA: every sample's arithmetic stays the
/// portable build's, to the bit, so a result does not depend on the machine. `f` must be
/// `#[inline(always)]` down to its loops.
#[inline(always)]
pub(super) fn with_simd<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        #[target_feature(enable = "avx512f")]
        fn run512<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        // SAFETY: the CPU has AVX-512F (checked just above), the one requirement of `run512`.
        return unsafe { run512(f) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[target_feature(enable = "avx2")]
        fn run<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        // SAFETY: the CPU has AVX2 (checked just above), the one requirement of `run`.
        return unsafe { run(f) };
    }
    f()
}

#[inline(always)]
fn pass_portable(
    components: &[Gaussian],
    log_priors: &[f64],
    blocks: &Blocks,
    ws: &mut Workspace,
    mut sums: Option<&mut Sums>,
    scores: &mut SampleScores,
) -> f64 {
    let k = components.len();
    if let Some(s) = sums.as_deref_mut() {
        s.weight.iter_mut().for_each(|v| *v = 0.0);
        s.first.iter_mut().for_each(|v| *v = 0.0);
        s.second.iter_mut().for_each(|v| *v = 0.0);
        for (j, g) in components.iter().enumerate() {
            s.shift[j * s.d..(j + 1) * s.d].copy_from_slice(g.mean().as_slice());
        }
    }
    let mut ll = 0.0;
    for (first, len, block) in blocks.iter() {
        for (j, g) in components.iter().enumerate() {
            let out = &mut ws.terms[j * BLOCK..(j + 1) * BLOCK];
            log_terms(g, log_priors[j], block, len, &mut ws.y, &mut ws.dot, out);
        }
        let (max, sum) = (&mut ws.max[..len], &mut ws.sum[..len]);
        max.iter_mut().for_each(|m| *m = f64::NEG_INFINITY);
        for j in 0..k {
            for (m, t) in max.iter_mut().zip(&ws.terms[j * BLOCK..j * BLOCK + len]) {
                *m = m.max(*t);
            }
        }
        sum.iter_mut().for_each(|s| *s = 0.0);
        for j in 0..k {
            let terms = &mut ws.terms[j * BLOCK..j * BLOCK + len];
            for ((t, m), s) in terms.iter_mut().zip(max.iter()).zip(sum.iter_mut()) {
                let e = *t - m;
                *t = if e < -40.0 { 0.0 } else { exp_nonpositive(e) };
                *s += *t;
            }
        }
        scores.max[first..first + len].copy_from_slice(max);
        scores.sum[first..first + len].copy_from_slice(sum);
        // sum_n (m_n + ln s_n) with one logarithm a block: every s_n is in [1, K] (the largest
        // term is e^0), so their product over a block stays finite for any K below 6e4.
        let (mut offsets, mut product, mut impossible) = (0.0, 1.0, 0.0);
        for (l, (m, s)) in max.iter().zip(sum.iter_mut()).enumerate() {
            if m.is_finite() {
                offsets += m;
                product *= *s;
            } else {
                impossible += m;
                for j in 0..k {
                    ws.terms[j * BLOCK + l] = 1.0 / k as f64;
                }
                *s = 1.0;
            }
            *s = 1.0 / *s;
        }
        ll += if product.is_finite() {
            offsets + product.ln() + impossible
        } else {
            (first..first + len).map(|i| scores.ln_p(i)).sum()
        };
        let Some(s) = sums.as_deref_mut() else {
            continue;
        };
        for j in 0..k {
            let r = &mut ws.terms[j * BLOCK..j * BLOCK + len];
            for (r, inv) in r.iter_mut().zip(sum.iter()) {
                *r *= inv;
            }
            // Responsibilities are not negative: a zero sum means none in this block.
            let weight = total(r);
            if weight == 0.0 {
                continue;
            }
            accumulate(s, j, r, weight, block, &mut ws.y, &mut ws.wy);
        }
    }
    ll
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::Gmm;
    use nalgebra::{DMatrix, DVector};

    /// A K-component mixture in D dimensions with correlated covariances, and N points around it.
    fn mixture_and_points(k: usize, d: usize, n: usize) -> (Gmm, Points) {
        let comps = (0..k)
            .map(|j| {
                let mean = DVector::from_fn(d, |i, _| (j * 3 + i) as f64 * 0.7 - 2.0);
                let a = DMatrix::from_fn(d, d, |r, c| ((r * 7 + c * 3 + j) % 5) as f64 * 0.3);
                let cov = &a * a.transpose() + DMatrix::identity(d, d) * (0.5 + j as f64);
                Gaussian::new(mean, cov).unwrap()
            })
            .collect();
        let gmm = Gmm::new((1..=k).map(|p| p as f64).collect(), comps);
        let values = (0..n * d)
            .map(|i| ((i * 37 % 101) as f64 / 101.0 - 0.5) * 9.0 + (i % d) as f64)
            .collect();
        (gmm, Points::new(values, d))
    }

    #[test]
    fn one_pass_gives_the_scalar_log_likelihood_and_the_two_pass_moments() {
        // D = 2 and 7 run the fixed-size kernels, D = 10 the general one; N = 150 leaves a
        // short last block.
        for (k, d, n) in [(3, 2, 150), (4, 7, 150), (2, 10, 70)] {
            let (gmm, points) = mixture_and_points(k, d, n);
            let blocks = Blocks::new(&points);
            let mut ws = Workspace::new(k, d);
            let mut sums = Sums::new(k, d);
            let mut scores = SampleScores::new(n);
            let log_priors: Vec<f64> = gmm.priors().iter().map(|p| p.ln()).collect();
            let ll = pass(
                gmm.components(),
                &log_priors,
                &blocks,
                &mut ws,
                Some(&mut sums),
                &mut scores,
            );
            let want = gmm.log_likelihood(&points);
            assert!(
                (ll - want).abs() < 1e-10 * want.abs(),
                "D = {d}: {ll} vs {want}"
            );
            for (i, x) in points.rows().enumerate() {
                let single = gmm.log_likelihood(&Points::new(x.to_vec(), d));
                assert!((scores.ln_p(i) - single).abs() < 1e-10 * single.abs().max(1.0));
            }
            // The M step's moments, by the textbook two passes over explicit responsibilities.
            let resp: Vec<Vec<f64>> = points.rows().map(|x| gmm.responsibilities(x)).collect();
            for j in 0..k {
                let w: f64 = resp.iter().map(|r| r[j]).sum();
                let mean: Vec<f64> = (0..d)
                    .map(|a| {
                        points
                            .rows()
                            .zip(&resp)
                            .map(|(x, r)| r[j] * x[a])
                            .sum::<f64>()
                            / w
                    })
                    .collect();
                let (got_w, got_mean, got_cov) = sums.moments(j);
                assert!((got_w - w).abs() < 1e-10 * w);
                for a in 0..d {
                    assert!((got_mean[a] - mean[a]).abs() < 1e-10 * (1.0 + mean[a].abs()));
                    for b in 0..d {
                        let c = points
                            .rows()
                            .zip(&resp)
                            .map(|(x, r)| r[j] * (x[a] - mean[a]) * (x[b] - mean[b]))
                            .sum::<f64>()
                            / w;
                        assert!(
                            (got_cov[a * d + b] - c).abs() < 1e-10 * (1.0 + c.abs()),
                            "D = {d}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn exp_matches_libm_to_an_ulp_or_two() {
        let mut worst: f64 = 0.0;
        for i in 0..=400_000 {
            let x = -40.0 * i as f64 / 400_000.0;
            let (got, want) = (exp_nonpositive(x), x.exp());
            worst = worst.max(((got - want) / want).abs());
        }
        assert!(worst < 4.5e-16, "worst relative error {worst:e}");
        assert_eq!(exp_nonpositive(0.0), 1.0);
        assert!(exp_nonpositive(-1e6) < 1e-300 && exp_nonpositive(f64::NEG_INFINITY) >= 0.0);
    }
}
