//! Property tests of the invariants EM and Baum-Welch must keep on any data.

use super::*;
use proptest::prelude::*;

fn points_strategy() -> impl Strategy<Value = Points> {
    // 2-D data: three loose clusters with random offsets, 60 samples.
    (
        prop::collection::vec(-3.0f64..3.0, 120),
        -5.0f64..5.0,
        0.1f64..3.0,
    )
        .prop_map(|(noise, shift, scale)| {
            let v = noise
                .chunks(2)
                .enumerate()
                .flat_map(|(i, c)| {
                    let centre = (i % 3) as f64 * shift;
                    [centre + scale * c[0], -centre + 0.5 * c[1] + 0.3 * c[0]]
                })
                .collect();
            Points::new(v, 2)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn em_log_likelihood_never_decreases(points in points_strategy(), k in 1usize..4, seed in 0u64..1000) {
        // Without regularisation EM is a monotone ascent on the likelihood.
        let fit = Gmm::fit_once(&points, &GmmParams { states: k, seed, regularization: 0.0, ..Default::default() }.check().unwrap(), 0);
        prop_assume!(fit.repairs == 0); // a re-seed or repair may legitimately step down
        for w in fit.trace.windows(2) {
            prop_assert!(w[1] >= w[0] - 1e-9 * w[0].abs().max(1.0), "{} -> {}", w[0], w[1]);
        }
    }

    #[test]
    fn responsibilities_sum_to_one(points in points_strategy(), k in 1usize..5, x in -10.0f64..10.0, y in -10.0f64..10.0) {
        let fit = Gmm::fit_once(&points, &GmmParams { states: k, regularization: 1e-6, max_iterations: 20, ..Default::default() }.check().unwrap(), 0);
        let r = fit.gmm.responsibilities(&[x, y]);
        prop_assert!((r.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        prop_assert!(r.iter().all(|v| (0.0..=1.0).contains(v)));
    }

    #[test]
    fn baum_welch_rows_are_distributions(
        table in prop::collection::vec(-30.0f64..0.0, 3 * 40),
        table2 in prop::collection::vec(-30.0f64..0.0, 3 * 25),
    ) {
        let fit = Hmm::baum_welch(Hmm::uniform(3), &[table, table2], &BaumWelchParams::default());
        prop_assert!((fit.hmm.initial().iter().sum::<f64>() - 1.0).abs() < 1e-12);
        for row in fit.hmm.transition() {
            prop_assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            prop_assert!(row.iter().all(|p| *p >= 0.0));
        }
        for w in fit.trace.windows(2) {
            prop_assert!(w[1] >= w[0] - 1e-9 * w[0].abs());
        }
    }

    #[test]
    fn gmr_weights_are_a_distribution(t in -5.0f64..5.0, m in -2.0f64..2.0, v in 0.01f64..2.0) {
        let comp = |mu: f64, var: f64| GmrComponent {
            prior: 0.5,
            mean: nalgebra::DVector::from_vec(vec![mu, 1.0]),
            covariance: nalgebra::DMatrix::from_row_slice(2, 2, &[var, 0.0, 0.0, 1.0]),
        };
        let gmr = Gmr::new(vec![comp(m, v), comp(-m, 1.0)], 0, CovarianceRule::Linear).unwrap();
        let w = gmr.weights(t);
        prop_assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}
