//! The simulation-side stages: the ten demonstrations in physics (5 chess + 5 sugar) and the
//! 21 x 21 cost map of the metric reproduction.

use criterion::{Criterion, criterion_group, criterion_main};
use imitate::data::Dataset;
use imitate::learn::{LearnParams, fit_task};
use imitate::reproduce::{Desired, costmap};
use imitate::robot::Chain;
use imitate::scenario::Scenario;
use imitate::teach::{HAND_COLUMNS, JOINT_COLUMNS, Teacher};
use std::hint::black_box;
use std::path::Path;

fn scenario(name: &str) -> Scenario {
    Scenario::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{name}.toml")),
    )
    .expect("shipped scenario")
}

fn teach(c: &mut Criterion) {
    let teachers: Vec<Teacher> = ["chess", "sugar"]
        .iter()
        .map(|n| Teacher::new(&scenario(n)).expect("loads"))
        .collect();
    let mut group = c.benchmark_group("teach");
    group.sample_size(10);
    group.bench_function("10_demonstrations", |b| {
        b.iter(|| {
            teachers
                .iter()
                .map(|t| black_box(t.demonstrate_all().expect("demonstrations succeed")).len())
                .sum::<usize>()
        })
    });
    group.finish();
}

fn map(c: &mut Criterion) {
    for name in ["chess", "sugar"] {
        let s = scenario(name);
        let teacher = Teacher::new(&s).expect("loads");
        let demos = teacher.demonstrate_all().expect("demonstrations succeed");
        let cols = |c: &[&str]| c.iter().map(|s| s.to_string()).collect();
        let theta = Dataset {
            columns: cols(&JOINT_COLUMNS),
            sequences: demos
                .iter()
                .map(|d| d.joints_normalized(Some(100)))
                .collect(),
        };
        let x = Dataset {
            columns: cols(&HAND_COLUMNS),
            sequences: demos.iter().map(|d| d.hand_normalized(Some(100))).collect(),
        };
        let params = LearnParams {
            max_states: s.learning.max_states,
            restarts: s.learning.restarts,
            seed: s.seed,
            encoding: s.learning.encoding,
            covariance: s.learning.covariance,
            ..LearnParams::default()
        };
        let mt = fit_task(&theta, &params, &()).expect("fits").model;
        let mx = fit_task(&x, &params, &()).expect("fits").model;
        let duration = demos.iter().map(|d| d.summary.duration_s).sum::<f64>() / demos.len() as f64;
        let desired = Desired::from_models(&mt, &mx, 100)
            .expect("matching models")
            .with_duration(duration);
        let chain = Chain::right_arm(teacher.robot()).expect("arm chain");
        let mut group = c.benchmark_group("costmap");
        group.sample_size(10);
        group.bench_function(format!("{name}_21x21"), |b| {
            b.iter(|| {
                black_box(costmap(
                    teacher.robot(),
                    &chain,
                    &desired,
                    teacher.layout(),
                    21,
                    &s.reproduction.solver_params(),
                    &|| {},
                ))
                .cells
                .len()
            })
        });
        group.finish();
    }
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotting needs system fonts, which imitate's plotters build leaves out.
    config = Criterion::default().without_plots();
    targets = teach, map
}
criterion_main!(benches);
