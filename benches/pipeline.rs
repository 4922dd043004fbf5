//! The simulation-side stages: the ten demonstrations in physics (5 chess + 5 sugar), the
//! 21 x 21 cost map of the metric reproduction with its reachability reference, and the hot
//! paths inside it: one posture's collision query, one cell's reachability search and the
//! joint-angle weights carried to a moved goal.

use criterion::{Criterion, criterion_group, criterion_main};
use imitate::pipeline::stages::{self, Bench};
use imitate::reproduce::{
    CollisionChecker, Context, ReachParams, costmap, reach, transferred_weights,
};
use imitate::scenario::Scenario;
use imitate::teach::Teacher;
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
    for name in ["chess", "sugar", "panda_chess"] {
        let s = scenario(name);
        let teacher = Teacher::new(&s).expect("loads");
        // Desired trajectories as the pipeline makes them (the scenario's 100 steps).
        let demos = stages::teach(&teacher, &()).expect("demonstrations succeed");
        let models = stages::learn(&s, &demos, &()).expect("fits");
        let bench = Bench::new(&s, &teacher, &models, &demos).expect("matching models");
        let (desired, arm) = (&bench.desired, teacher.arm());
        let chain = &arm.chain;
        let mut group = c.benchmark_group("costmap");
        group.sample_size(10);
        group.bench_function(format!("{name}_21x21"), |b| {
            b.iter(|| {
                black_box(costmap(
                    arm,
                    desired,
                    teacher.layout(),
                    21,
                    &s.reproduction.solver_params(),
                    s.costmap.solved_m,
                    &(),
                ))
                .cells
                .len()
            })
        });
        group.finish();

        // The hot paths of one cell, at the demonstrated context.
        let ctx = Context::new(
            "demonstrated",
            teacher.layout().clone(),
            teacher.layout(),
            arm,
        );
        let checker = CollisionChecker::new(arm, &ctx.layout);
        let end = desired.len() - 1;
        let q = desired.theta[end].clone();
        let poses = ctx.layout.link_poses(arm, q.as_slice());
        let mut group = c.benchmark_group("hot");
        group.bench_function(format!("{name}_collision_check"), |b| {
            b.iter(|| black_box(checker.check(0, &poses)).len())
        });
        // The collision-aware step's query: every pair a step at the joints' speed limit could
        // bring within the margin, with its distance and gradient (parry3d-f64 `contact`).
        let clearance = s.reproduction.solver_params().clearance;
        let max_step: Vec<f64> = (0..chain.dofs())
            .map(|i| chain.max_velocity()[i] * desired.step_s().unwrap_or(0.04))
            .collect();
        group.bench_function(format!("{name}_clearances"), |b| {
            b.iter(|| black_box(checker.clearances(&poses, clearance.margin_m, &max_step)).len())
        });
        // The joint-angle weights carried to the scenario's first moved context (chess
        // "farther", sugar "pan_left"): every time step's transfer (the collision-aware
        // method's weights, made once per context and per cost-map cell; sugar's only from the
        // grasp on, the sugar staying where it lies).
        let moved = Context::named(&s, teacher.layout(), arm)
            .into_iter()
            .nth(1)
            .expect("a named context");
        let optima = desired.optima_at(arm, &(moved.goal - moved.shift));
        group.bench_function(format!("{name}_transfer_{}", moved.name), |b| {
            b.iter(|| {
                black_box(transferred_weights(
                    desired,
                    chain,
                    &optima,
                    &moved.shift,
                    &moved.object_shift,
                ))
                .len()
            })
        });
        let target = ctx.goal + desired.x[end];
        // Out of reach (0.3 m beyond): every start is tried, the search's worst case.
        let far = target + nalgebra::Vector3::new(0.3, 0.0, 0.0);
        for (case, at) in [("demonstrated", target), ("out_of_reach", far)] {
            group.bench_function(format!("{name}_reach_{case}"), |b| {
                b.iter(|| {
                    black_box(reach(
                        arm,
                        &arm.chain,
                        &checker,
                        &ctx.layout,
                        &at,
                        std::slice::from_ref(&q),
                        &ReachParams::default(),
                    ))
                    .error
                })
            });
        }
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
