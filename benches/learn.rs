//! The full `learn` (BIC over K = 1..15 with 5 restarts each, HMM, GMR, leave-one-out
//! recognition threshold) on paper-sized data and on a larger set.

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
    for (demos, rows, dim) in [(5, 100, 4), (5, 1000, 7)] {
        let data = dataset(demos, rows, dim);
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("{demos}x{rows}x{dim}")),
            &data,
            |b, data| {
                b.iter(|| fit_task(black_box(data), &LearnParams::default(), &()).expect("fits"))
            },
        );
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
