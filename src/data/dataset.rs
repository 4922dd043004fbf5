/// One demonstration: times and the signal values sampled at them.
#[derive(Debug, Clone, PartialEq)]
pub struct Sequence {
    /// Where it came from (a file path as given, or a generated name).
    pub name: String,
    /// Sample times, strictly increasing (seconds, or normalised to [0, 1]).
    pub times: Vec<f64>,
    /// Row-major `times.len() x dim` signal values.
    pub values: Vec<f64>,
    /// Signals per sample.
    pub dim: usize,
}

impl Sequence {
    /// A sequence from rows of signal values; `values.len()` must be `times.len() * dim`.
    pub fn new(name: impl Into<String>, times: Vec<f64>, values: Vec<f64>, dim: usize) -> Self {
        assert_eq!(values.len(), times.len() * dim, "values must be rows x dim");
        Self {
            name: name.into(),
            times,
            values,
            dim,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The signal values of sample `n`.
    pub fn row(&self, n: usize) -> &[f64] {
        &self.values[n * self.dim..(n + 1) * self.dim]
    }

    /// The same signals with time mapped linearly onto [0, 1] (first sample 0, last 1).
    pub fn normalized_time(&self) -> Self {
        let (t0, t1) = (self.times[0], self.times[self.times.len() - 1]);
        let span = t1 - t0;
        let times = self.times.iter().map(|t| (t - t0) / span).collect();
        Self {
            times,
            ..self.clone()
        }
    }

    /// Linear interpolation of the signals at `samples` evenly spaced times over the sequence's
    /// own span, re-timed onto [0, 1]. Used to bring demonstrations of different durations to
    /// a common length T.
    pub fn resampled(&self, samples: usize) -> Self {
        assert!(samples >= 2, "resampling needs at least 2 samples");
        let (t0, t1) = (self.times[0], self.times[self.times.len() - 1]);
        let mut values = Vec::with_capacity(samples * self.dim);
        let mut j = 0;
        for i in 0..samples {
            let u = i as f64 / (samples - 1) as f64;
            let t = t0 + u * (t1 - t0);
            while j + 2 < self.times.len() && self.times[j + 1] < t {
                j += 1;
            }
            let (ta, tb) = (self.times[j], self.times[j + 1]);
            let w = ((t - ta) / (tb - ta)).clamp(0.0, 1.0);
            let (a, b) = (self.row(j), self.row(j + 1));
            values.extend(a.iter().zip(b).map(|(a, b)| a + w * (b - a)));
        }
        let times = (0..samples)
            .map(|i| i as f64 / (samples - 1) as f64)
            .collect();
        Self {
            name: self.name.clone(),
            times,
            values,
            dim: self.dim,
        }
    }
}

/// Demonstrations of one modality that share their signal columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Signal names (the header without `t`).
    pub columns: Vec<String>,
    /// One entry per demonstration.
    pub sequences: Vec<Sequence>,
}

impl Dataset {
    /// Total number of samples over all sequences.
    pub fn samples(&self) -> usize {
        self.sequences.iter().map(Sequence::len).sum()
    }

    /// Signals per sample.
    pub fn dim(&self) -> usize {
        self.columns.len()
    }

    /// Every sequence with time mapped onto [0, 1].
    pub fn normalized_time(&self) -> Self {
        Self {
            columns: self.columns.clone(),
            sequences: self
                .sequences
                .iter()
                .map(Sequence::normalized_time)
                .collect(),
        }
    }

    /// The smallest and largest time over all sequences.
    pub fn time_range(&self) -> [f64; 2] {
        let lo = self
            .sequences
            .iter()
            .map(|s| s.times[0])
            .fold(f64::INFINITY, f64::min);
        let hi = self
            .sequences
            .iter()
            .map(|s| s.times[s.len() - 1])
            .fold(f64::NEG_INFINITY, f64::max);
        [lo, hi]
    }

    /// All sequences but the one at `skip` (for leave-one-out).
    pub fn without(&self, skip: usize) -> Self {
        Self {
            columns: self.columns.clone(),
            sequences: self
                .sequences
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != skip)
                .map(|(_, s)| s.clone())
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_a_line_is_exact() {
        let s = Sequence::new("a", vec![0.0, 1.0, 3.0], vec![0.0, 10.0, 30.0], 1);
        let r = s.resampled(4);
        assert_eq!(r.times, vec![0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]);
        for (v, want) in r.values.iter().zip([0.0, 10.0, 20.0, 30.0]) {
            assert!((v - want).abs() < 1e-12);
        }
    }

    #[test]
    fn normalised_time_spans_unit_interval() {
        let s = Sequence::new("a", vec![2.0, 3.0, 6.0], vec![1.0, 2.0, 3.0], 1).normalized_time();
        assert_eq!(s.times, vec![0.0, 0.25, 1.0]);
    }
}
