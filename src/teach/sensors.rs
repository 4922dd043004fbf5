use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// A joint encoder reading: the angle rounded to whole pulses (`pulses_per_degree` per degree).
pub fn quantize_encoder(angle_rad: f64, pulses_per_degree: f64) -> f64 {
    let pulses = (angle_rad.to_degrees() * pulses_per_degree).round();
    (pulses / pulses_per_degree).to_radians()
}

/// A vision reading of the hand relative to the goal marker: the true offset plus independent
/// Gaussian noise of standard deviation `noise_m` per axis.
pub fn vision_sample(
    hand: &Vector3<f64>,
    marker: &Vector3<f64>,
    noise_m: f64,
    rng: &mut ChaCha8Rng,
) -> Vector3<f64> {
    let noise = Normal::new(0.0, noise_m).expect("finite, non-negative standard deviation");
    hand - marker + Vector3::new(noise.sample(rng), noise.sample(rng), noise.sample(rng))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoder_resolution_is_one_pulse() {
        let step = (1.0f64 / 209.0).to_radians();
        let q = 0.123_456;
        let r = quantize_encoder(q, 209.0);
        assert!((r - q).abs() <= step / 2.0 + 1e-15);
        assert!(((r / step).round() - r / step).abs() < 1e-9);
    }

    #[test]
    fn vision_noise_has_the_stated_spread() {
        let mut rng = crate::seed::stream(1, "t", 0);
        let n = 20_000;
        let mut ss = 0.0;
        for _ in 0..n {
            let v = vision_sample(&Vector3::zeros(), &Vector3::zeros(), 0.01, &mut rng);
            ss += v.norm_squared();
        }
        let sd = (ss / (3.0 * n as f64)).sqrt();
        assert!((sd - 0.01).abs() < 0.0003, "{sd}");
    }
}
