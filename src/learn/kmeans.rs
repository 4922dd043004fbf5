use super::Points;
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

fn dist_sq(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The nearest centre to `r` and its squared distance (ties to the lower index).
fn nearest(r: &[f64], centers: &[Vec<f64>]) -> (usize, f64) {
    centers
        .iter()
        .enumerate()
        .map(|(j, c)| (j, dist_sq(r, c)))
        .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
}

impl KMeans {
    /// k-means++ seeding (Arthur & Vassilvitskii 2007) then Lloyd iterations, `restarts` times.
    ///
    /// An empty cluster is re-seeded at the sample farthest from its centre, so every centre
    /// stays a finite point of the data's hull. Requires `1 <= k <= N`.
    pub fn fit(points: &Points, params: &KMeansParams, rng: &mut ChaCha8Rng) -> Self {
        let k = params.clusters;
        assert!(k >= 1 && k <= points.len(), "k-means needs 1 <= k <= N");
        let mut best: Option<KMeans> = None;
        for _ in 0..params.restarts.max(1) {
            let run = Self::lloyd(
                points,
                Self::seed_plus_plus(points, k, rng),
                params.max_iterations,
            );
            if best.as_ref().is_none_or(|b| run.inertia < b.inertia) {
                best = Some(run);
            }
        }
        best.expect("at least one restart ran")
    }

    fn seed_plus_plus(points: &Points, k: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
        let n = points.len();
        let mut centers = vec![points.row(rng.random_range(0..n)).to_vec()];
        let mut d2: Vec<f64> = points.rows().map(|r| dist_sq(r, &centers[0])).collect();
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
            for (d, r) in d2.iter_mut().zip(points.rows()) {
                *d = d.min(dist_sq(r, &c));
            }
            centers.push(c);
        }
        centers
    }

    fn lloyd(points: &Points, mut centers: Vec<Vec<f64>>, max_iterations: usize) -> Self {
        let (n, d, k) = (points.len(), points.dim(), centers.len());
        let mut labels = vec![usize::MAX; n];
        let mut dists = vec![0.0; n];
        let mut sums = vec![0.0; k * d];
        let mut counts = vec![0usize; k];
        for _ in 0..max_iterations.max(1) {
            let mut changed = false;
            for (i, r) in points.rows().enumerate() {
                let (best, bd) = nearest(r, &centers);
                changed |= labels[i] != best;
                labels[i] = best;
                dists[i] = bd;
            }
            if !changed {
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
        let mut inertia = 0.0;
        for (i, r) in points.rows().enumerate() {
            let (best, bd) = nearest(r, &centers);
            labels[i] = best;
            inertia += bd;
        }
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
