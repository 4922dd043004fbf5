/// N samples of D values, row-major: the data layout of every fit in this module.
///
/// Row-major keeps one sample contiguous, which is what the E step's per-sample triangular
/// solve reads.
#[derive(Debug, Clone, PartialEq)]
pub struct Points {
    dim: usize,
    values: Vec<f64>,
}

impl Points {
    /// Wraps `values` (`len = n * dim`).
    pub fn new(values: Vec<f64>, dim: usize) -> Self {
        assert!(
            dim > 0 && values.len().is_multiple_of(dim),
            "values must be rows x dim"
        );
        Self { dim, values }
    }

    /// From rows of equal length.
    pub fn from_rows(rows: &[Vec<f64>]) -> Self {
        let dim = rows.first().map_or(1, Vec::len);
        Self::new(rows.iter().flatten().copied().collect(), dim)
    }

    /// D.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// N.
    pub fn len(&self) -> usize {
        self.values.len() / self.dim
    }

    /// True when N = 0.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Sample `n`.
    pub fn row(&self, n: usize) -> &[f64] {
        &self.values[n * self.dim..(n + 1) * self.dim]
    }

    /// All samples, one after another.
    pub fn rows(&self) -> impl Iterator<Item = &[f64]> {
        self.values.chunks_exact(self.dim)
    }

    /// Per-column mean.
    pub fn mean(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.dim];
        for r in self.rows() {
            for (a, b) in m.iter_mut().zip(r) {
                *a += b;
            }
        }
        m.iter_mut().for_each(|a| *a /= self.len() as f64);
        m
    }

    /// Per-column maximum-likelihood variance (divided by N).
    pub fn variance(&self) -> Vec<f64> {
        let m = self.mean();
        let mut v = vec![0.0; self.dim];
        for r in self.rows() {
            for ((a, x), mu) in v.iter_mut().zip(r).zip(&m) {
                *a += (x - mu) * (x - mu);
            }
        }
        v.iter_mut().for_each(|a| *a /= self.len() as f64);
        v
    }
}
