use super::Points;
use super::em_pass::{BLOCK, Blocks, LANES, with_simd};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Settings of [`KMeans::fit`].
#[derive(Debug, Clone)]
pub struct KMeansParams {
    /// Clusters k (no default: set by the caller).
    pub clusters: usize,
    /// Independent k-means++ seedings; the lowest inertia wins (default 3).
    pub restarts: usize,
    /// Lloyd iterations per restart at most (default 100).
    pub max_iterations: usize,
}

impl Default for KMeansParams {
    fn default() -> Self {
        Self {
            clusters: 1,
            restarts: 3,
            max_iterations: 100,
        }
    }
}

/// A k-means clustering: centres and the label of every sample.
#[derive(Debug, Clone)]
pub struct KMeans {
    /// k centres, each of D values.
    pub centers: Vec<Vec<f64>>,
    /// The cluster of each sample.
    pub labels: Vec<usize>,
    /// Sum of squared distances of samples to their centres.
    pub inertia: f64,
}

/// `|x_n - c|^2` of one block's samples into `out`, summed over the dimensions in order (the
/// loop runs across the samples, so it vectorises).
#[inline(always)]
fn block_dist_sq(block: &[f64], len: usize, c: &[f64], out: &mut [f64]) {
    let out = &mut out[..len];
    out.iter_mut().for_each(|o| *o = 0.0);
    for (a, ca) in c.iter().enumerate() {
        for (o, x) in out.iter_mut().zip(Blocks::column(block, a, len)) {
            let diff = x - ca;
            *o += diff * diff;
        }
    }
}

/// Every sample's nearest centre and squared distance to it (ties to the lower index).
fn assign(blocks: &Blocks, centers: &[Vec<f64>], labels: &mut [usize], dists: &mut [f64]) {
    with_simd(
        #[inline(always)]
        || assign_portable(blocks, centers, labels, dists),
    )
}

#[inline(always)]
fn assign_portable(blocks: &Blocks, centers: &[Vec<f64>], labels: &mut [usize], dists: &mut [f64]) {
    match centers.first().map_or(0, Vec::len) {
        1 => assign_fixed::<1>(blocks, centers, labels, dists),
        2 => assign_fixed::<2>(blocks, centers, labels, dists),
        3 => assign_fixed::<3>(blocks, centers, labels, dists),
        4 => assign_fixed::<4>(blocks, centers, labels, dists),
        5 => assign_fixed::<5>(blocks, centers, labels, dists),
        6 => assign_fixed::<6>(blocks, centers, labels, dists),
        7 => assign_fixed::<7>(blocks, centers, labels, dists),
        8 => assign_fixed::<8>(blocks, centers, labels, dists),
        _ => assign_any(blocks, centers, labels, dists),
    }
}

/// [`assign`] with the dimension known at compile time: [`LANES`] samples at once, their
/// values and their best distances held in registers while the centres go by (the same sums,
/// in the same order, as [`block_dist_sq`]).
#[inline(always)]
fn assign_fixed<const D: usize>(
    blocks: &Blocks,
    centers: &[Vec<f64>],
    labels: &mut [usize],
    dists: &mut [f64],
) {
    for (first, len, block) in blocks.iter() {
        for chunk in 0..len.div_ceil(LANES) {
            let s = chunk * LANES;
            let mut x = [[0.0; LANES]; D];
            for (a, xa) in x.iter_mut().enumerate() {
                xa.copy_from_slice(&block[a * BLOCK + s..a * BLOCK + s + LANES]);
            }
            let mut best = [f64::INFINITY; LANES];
            let mut label = [0usize; LANES];
            for (j, c) in centers.iter().enumerate() {
                let c = &c[..D];
                let mut acc = [0.0; LANES];
                for a in 0..D {
                    for l in 0..LANES {
                        let diff = x[a][l] - c[a];
                        acc[l] += diff * diff;
                    }
                }
                for l in 0..LANES {
                    if acc[l] < best[l] {
                        best[l] = acc[l];
                        label[l] = j;
                    }
                }
            }
            let n = LANES.min(len - s);
            labels[first + s..first + s + n].copy_from_slice(&label[..n]);
            dists[first + s..first + s + n].copy_from_slice(&best[..n]);
        }
    }
}

fn assign_any(blocks: &Blocks, centers: &[Vec<f64>], labels: &mut [usize], dists: &mut [f64]) {
    let mut d = [0.0; BLOCK];
    for (first, len, block) in blocks.iter() {
        let (labels, dists) = (
            &mut labels[first..first + len],
            &mut dists[first..first + len],
        );
        labels.iter_mut().for_each(|l| *l = 0);
        dists.iter_mut().for_each(|v| *v = f64::INFINITY);
        for (j, c) in centers.iter().enumerate() {
            block_dist_sq(block, len, c, &mut d);
            for ((l, best), v) in labels.iter_mut().zip(dists.iter_mut()).zip(&d) {
                if *v < *best {
                    *best = *v;
                    *l = j;
                }
            }
        }
    }
}

impl KMeans {
    /// k-means++ seeding (Arthur & Vassilvitskii 2007) then Lloyd iterations, `restarts` times.
    ///
    /// An empty cluster is re-seeded at the sample farthest from its centre, so every centre
    /// stays a finite point of the data's hull. Requires `1 <= k <= N`.
    pub fn fit(points: &Points, params: &KMeansParams, rng: &mut ChaCha8Rng) -> Self {
        let k = params.clusters;
        assert!(k >= 1 && k <= points.len(), "k-means needs 1 <= k <= N");
        let blocks = Blocks::new(points);
        let mut best: Option<KMeans> = None;
        for _ in 0..params.restarts.max(1) {
            let run = Self::lloyd(
                points,
                &blocks,
                Self::seed_plus_plus(points, &blocks, k, rng),
                params.max_iterations,
            );
            if best.as_ref().is_none_or(|b| run.inertia < b.inertia) {
                best = Some(run);
            }
        }
        best.expect("at least one restart ran")
    }

    fn seed_plus_plus(
        points: &Points,
        blocks: &Blocks,
        k: usize,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec<f64>> {
        let n = points.len();
        let mut centers = vec![points.row(rng.random_range(0..n)).to_vec()];
        let mut d2 = vec![0.0; n];
        let mut d = [0.0; BLOCK];
        for (first, len, block) in blocks.iter() {
            block_dist_sq(block, len, &centers[0], &mut d2[first..first + len]);
        }
        while centers.len() < k {
            let total: f64 = d2.iter().sum();
            let pick = if total > 0.0 {
                let mut u = rng.random::<f64>() * total;
                let mut idx = n - 1;
                for (i, w) in d2.iter().enumerate() {
                    if u < *w {
                        idx = i;
                        break;
                    }
                    u -= w;
                }
                idx
            } else {
                rng.random_range(0..n) // all samples coincide with centres already
            };
            let c = points.row(pick).to_vec();
            for (first, len, block) in blocks.iter() {
                block_dist_sq(block, len, &c, &mut d);
                for (old, new) in d2[first..first + len].iter_mut().zip(&d) {
                    *old = old.min(*new);
                }
            }
            centers.push(c);
        }
        centers
    }

    fn lloyd(
        points: &Points,
        blocks: &Blocks,
        mut centers: Vec<Vec<f64>>,
        max_iterations: usize,
    ) -> Self {
        let (n, d, k) = (points.len(), points.dim(), centers.len());
        let mut labels = vec![usize::MAX; n];
        let mut previous = vec![usize::MAX; n];
        let mut dists = vec![0.0; n];
        let mut sums = vec![0.0; k * d];
        let mut counts = vec![0usize; k];
        for _ in 0..max_iterations.max(1) {
            std::mem::swap(&mut labels, &mut previous);
            assign(blocks, &centers, &mut labels, &mut dists);
            if labels == previous {
                break;
            }
            sums.iter_mut().for_each(|s| *s = 0.0);
            counts.iter_mut().for_each(|c| *c = 0);
            for (i, r) in points.rows().enumerate() {
                counts[labels[i]] += 1;
                for (s, x) in sums[labels[i] * d..(labels[i] + 1) * d].iter_mut().zip(r) {
                    *s += x;
                }
            }
            for j in 0..k {
                if counts[j] == 0 {
                    // Re-seed at the sample farthest from its own centre, and take it out of
                    // further consideration for other empty clusters this round.
                    let far = (0..n).fold(0, |a, b| if dists[b] > dists[a] { b } else { a });
                    centers[j] = points.row(far).to_vec();
                    dists[far] = 0.0;
                } else {
                    for (c, s) in centers[j].iter_mut().zip(&sums[j * d..(j + 1) * d]) {
                        *c = s / counts[j] as f64;
                    }
                }
            }
        }
        // Final assignment against the final centres.
        assign(blocks, &centers, &mut labels, &mut dists);
        let inertia = dists.iter().sum();
        Self {
            centers,
            labels,
            inertia,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::stream;

    #[test]
    fn separates_two_obvious_blobs() {
        let rows: Vec<Vec<f64>> = (0..20)
            .map(|i| vec![if i < 10 { 0.0 } else { 10.0 } + 0.01 * i as f64])
            .collect();
        let km = KMeans::fit(
            &Points::from_rows(&rows),
            &KMeansParams {
                clusters: 2,
                ..Default::default()
            },
            &mut stream(1, "t", 0),
        );
        assert!(km.labels[..10].iter().all(|&l| l == km.labels[0]));
        assert!(km.labels[10..].iter().all(|&l| l == km.labels[10]));
        assert_ne!(km.labels[0], km.labels[10]);
    }

    #[test]
    fn more_clusters_than_distinct_points_gives_no_nan() {
        let rows = vec![vec![1.0, 1.0]; 5];
        let km = KMeans::fit(
            &Points::from_rows(&rows),
            &KMeansParams {
                clusters: 4,
                ..Default::default()
            },
            &mut stream(1, "t", 0),
        );
        assert!(km.centers.iter().flatten().all(|v| v.is_finite()));
        assert_eq!(km.inertia, 0.0);
    }
}
