use nalgebra::Vector3;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// A minimum-jerk point-to-point motion (Flash & Hogan 1985):
/// `p(s) = p0 + (p1 - p0)(10 s^3 - 15 s^4 + 6 s^5)`, `s = t / T`, plus an optional smooth
/// detour `bump * sin^2(pi s)` that vanishes, with its velocity, at both ends (a via-point the
/// path passes through without stopping).
#[derive(Debug, Clone)]
pub struct MinimumJerk {
    /// Start point.
    pub from: Vector3<f64>,
    /// End point.
    pub to: Vector3<f64>,
    /// Detour at mid-motion (m).
    pub bump: Vector3<f64>,
    /// Duration (s).
    pub duration_s: f64,
}

impl MinimumJerk {
    /// The minimum-jerk profile `10 s^3 - 15 s^4 + 6 s^5` at normalised time `s` (clamped to
    /// [0, 1]): 0 to 1 with zero velocity and acceleration at both ends.
    pub fn shape(s: f64) -> f64 {
        let s = s.clamp(0.0, 1.0);
        s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
    }

    /// Position at time `t` (s) after the start, held at the ends outside [0, T].
    pub fn position(&self, t: f64) -> Vector3<f64> {
        let s = (t / self.duration_s).clamp(0.0, 1.0);
        self.from + (self.to - self.from) * Self::shape(s) + self.bump * (PI * s).sin().powi(2)
    }
}

/// A small smooth hand tremor: a sum of three sinusoids per axis between 4 and 9 Hz with random
/// phases, scaled to `amplitude_m`, faded in and out over 0.2 s so that the grasp and goal poses
/// are steady.
#[derive(Debug, Clone)]
pub struct Tremor {
    terms: Vec<(usize, f64, f64, f64)>,
}

impl Tremor {
    /// Draws a tremor from `rng`.
    pub fn new(amplitude_m: f64, rng: &mut ChaCha8Rng) -> Self {
        let mut terms = Vec::new();
        for axis in 0..3 {
            for _ in 0..3 {
                let freq = 4.0 + 5.0 * rng.random::<f64>();
                let phase = 2.0 * PI * rng.random::<f64>();
                terms.push((axis, freq, phase, amplitude_m / 3.0));
            }
        }
        Self { terms }
    }

    /// Offset at time `t` (s) of a motion of total duration `total_s`.
    pub fn offset(&self, t: f64, total_s: f64) -> Vector3<f64> {
        let fade = (t / 0.2)
            .clamp(0.0, 1.0)
            .min(((total_s - t) / 0.2).clamp(0.0, 1.0));
        let mut v = Vector3::zeros();
        for &(axis, f, p, a) in &self.terms {
            v[axis] += a * (2.0 * PI * f * t + p).sin();
        }
        v * fade
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_jerk_ends_at_rest_at_the_end_points() {
        let m = MinimumJerk {
            from: Vector3::zeros(),
            to: Vector3::new(1.0, 2.0, 3.0),
            bump: Vector3::new(0.0, 0.5, 0.0),
            duration_s: 2.0,
        };
        assert_eq!(m.position(0.0), Vector3::zeros());
        assert!((m.position(2.0) - m.to).norm() < 1e-15);
        let h = 1e-6;
        assert!(((m.position(h) - m.position(0.0)) / h).norm() < 1e-5);
        assert!(((m.position(2.0) - m.position(2.0 - h)) / h).norm() < 1e-5);
        // Halfway along a minimum-jerk path, plus the full bump.
        assert!((m.position(1.0) - Vector3::new(0.5, 1.5, 1.5)).norm() < 1e-12);
    }
}
