//! The full `learn` (BIC over K = 1..15, HMM, GMR, leave-one-out recognition threshold) on
//! paper-sized data with the default 5 restarts, and at 1 restart on the two shapes of the
//! comparison with scikit-learn in BENCHES.md: 7 x 1000 x 2 (the LASA handwriting data's shape,
//! here synthetic curves) and 5 x 1000 x 7.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use imitate::data::{Dataset, Sequence};
use imitate::learn::{LearnParams, fit_task};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use std::hint::black_box;

/// `demos` demonstrations of `rows` samples of `dim` smooth signals with jitter and noise.
fn dataset(demos: usize, rows: usize, dim: usize) -> Dataset {
    let mut rng = imitate::seed::stream(42, "bench", 0);
    let sequences = (0..demos)
        .map(|s| {
            let amp = 1.0 + 0.1 * rng.random::<f64>();
            let mut values = Vec::with_capacity(rows * dim);
            let times: Vec<f64> = (0..rows).map(|i| i as f64 / (rows - 1) as f64).collect();
            for &t in &times {
                for j in 0..dim {
                    let noise: f64 = StandardNormal.sample(&mut rng);
                    values.push(
                        amp * ((j + 1) as f64 * std::f64::consts::PI * t + j as f64).sin()
                            + 0.01 * noise,
                    );
                }
            }
            Sequence::new(format!("demo{s}"), times, values, dim)
        })
        .collect();
    Dataset {
        columns: (1..=dim).map(|j| format!("s{j}")).collect(),
        sequences,
    }
}

fn learn(c: &mut Criterion) {
    let mut group = c.benchmark_group("learn");
    group.sample_size(10);
    for (demos, rows, dim, restarts) in [(5, 100, 4, 5), (7, 1000, 2, 1), (5, 1000, 7, 1)] {
        let data = dataset(demos, rows, dim);
        let params = LearnParams {
            restarts,
            ..LearnParams::default()
        }
        .check()
        .expect("valid settings");
        let name = match restarts {
            5 => format!("{demos}x{rows}x{dim}"),
            r => format!("{demos}x{rows}x{dim}_restarts_{r}"),
        };
        group.bench_with_input(BenchmarkId::from_parameter(name), &data, |b, data| {
            b.iter(|| fit_task(black_box(data), &params, &()).expect("fits"))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotting needs system fonts, which imitate's plotters build leaves out.
    config = Criterion::default().without_plots();
    targets = learn
}
criterion_main!(benches);
