//! The stages of a run, in order, each a function from the earlier stages' values to its own
//! (ARCHITECTURE.md): teach, learn, recognise, reproduce at the named contexts, map the costs.
//! Each begins and ends its progress stage.

use super::PipelineError;
use super::summary::RecognitionEntry;
use crate::data::{Dataset, PerModality};
use crate::learn::{TaskModel, fit_task};
use crate::progress::Progress;
use crate::reproduce::{
    CollisionChecker, Context, CostMap, Desired, GraspPlan, Method, ReplayedCell, Reproduced,
    SolverParams, costmap, replay_distinct, replay_subsample, reproduce, subsample_cells,
};
use crate::robot::Arm;
use crate::scenario::Scenario;
use crate::scene::SceneLayout;
use crate::teach::{DemoSet, Teacher};
use rayon::prelude::*;

/// The methods the cost map's subsample is replayed with.
const MAP_METHODS: [Method; 2] = [Method::Metric, Method::Avoid];

/// Teaching: `[demonstrations] count` demonstrations, one held out, one of the other task.
pub fn teach(teacher: &Teacher, progress: &dyn Progress) -> Result<DemoSet, PipelineError> {
    let count = teacher.scenario().demonstrations.count;
    progress.begin("demos", Some(DemoSet::size(count) as u64));
    let demos = DemoSet::teach(teacher, progress)?;
    progress.end(&format!("{} + 2 demonstrations", demos.train.len()));
    Ok(demos)
}

/// Learning (paper III-A): one model per modality from the training demonstrations, time
/// normalised as `[demonstrations] samples` says.
pub fn learn(
    scenario: &Scenario,
    demos: &DemoSet,
    progress: &dyn Progress,
) -> Result<PerModality<TaskModel>, PipelineError> {
    let samples = scenario.demonstrations.samples;
    let params = PerModality::try_from_fn(|m| {
        scenario
            .learn_params(m)
            .check()
            .map_err(|e| PipelineError::Learn {
                modality: m,
                source: e.into(),
            })
    })?;
    let n = demos.train.len();
    progress.begin(
        "learn",
        Some(params.theta.work_units(n) + params.x.work_units(n)),
    );
    let models = PerModality::try_from_fn(|m| {
        let data = Dataset {
            columns: demos.train[0].columns(m),
            sequences: demos
                .train
                .iter()
                .map(|d| d.normalized(m, samples))
                .collect(),
        };
        fit_task(&data, &params[m], progress)
            .map(|learned| learned.model)
            .map_err(|source| PipelineError::Learn {
                modality: m,
                source,
            })
    })?;
    progress.end(&format!(
        "K = {} (theta), {} (x)",
        models.theta.states, models.x.states
    ));
    Ok(models)
}

/// Recognition (paper III-A.3): the forward algorithm's verdict on both modalities of the
/// held-out demonstration (expected: accepted) and of the other task's (expected: rejected),
/// each named by its file in the results folder.
pub fn recognize(
    models: &PerModality<TaskModel>,
    demos: &DemoSet,
    samples: Option<usize>,
) -> Result<Vec<RecognitionEntry>, PipelineError> {
    let mut out = Vec::new();
    for (folder, demo, expected) in [
        ("heldout", &demos.held_out, true),
        ("other", &demos.other, false),
    ] {
        for (m, model) in models.iter() {
            let file = format!("demos/{folder}/{m}_{}.csv", demo.index);
            let columns: Vec<String> = std::iter::once("t".to_string())
                .chain(demo.columns(m))
                .collect();
            let r = model
                .recognize(&file, &columns, &demo.normalized(m, samples))
                .map_err(|source| PipelineError::Recognize {
                    modality: m,
                    source,
                })?;
            out.push(RecognitionEntry {
                file,
                modality: m,
                per_sample: r.per_sample.max(f64::MIN),
                accepted: r.accepted,
                expected,
            });
        }
    }
    Ok(out)
}

/// How the physics replays grasp: at the demonstrations' mean time of the grasp (normalised),
/// holding the object where they held it on average.
pub fn grasp_plan(scenario: &Scenario, demos: &DemoSet) -> GraspPlan {
    let train = &demos.train;
    let mean = |f: &dyn Fn(&crate::teach::DemoSummary) -> f64| {
        train.iter().map(|d| f(&d.summary)).sum::<f64>() / train.len() as f64
    };
    GraspPlan {
        duration_s: demos.mean_duration_s(),
        at: mean(&|s| s.grasp_s / s.duration_s),
        offset_m: Some([
            mean(&|s| s.grasp_offset_m[0]),
            mean(&|s| s.grasp_offset_m[1]),
            mean(&|s| s.grasp_offset_m[2]),
        ]),
        tolerance_m: scenario.reproduction.grasp_tolerance_m,
    }
}

/// What reproduction works with: the robot and its arm in the demonstrated scene, the desired
/// trajectories and weights (paper III-B) and the replays' grasp.
pub struct Bench<'a> {
    /// The robot and its arm (each physics replay loads its URDF into a world of its own).
    pub arm: &'a Arm,
    /// The demonstrated layout.
    pub layout: &'a SceneLayout,
    /// theta_d(t), x_d(t) and their weights, over the demonstrations' mean duration.
    pub desired: Desired,
    /// How the replays grasp.
    pub grasp: GraspPlan,
    /// `[reproduction]`'s solver settings.
    pub solver: SolverParams,
    /// `[costmap] solved_m`: how near its end a map cell's reproduction solves the task (m).
    pub solved_m: f64,
    /// `[reproduction] physics`: whether reproductions are replayed in physics.
    pub physics: bool,
}

impl<'a> Bench<'a> {
    /// The bench of `scenario`'s teacher with the models' desired trajectories.
    pub fn new(
        scenario: &Scenario,
        teacher: &'a Teacher,
        models: &PerModality<TaskModel>,
        demos: &DemoSet,
    ) -> Result<Self, PipelineError> {
        let grasp = grasp_plan(scenario, demos);
        let arm = teacher.arm();
        let layout = teacher.layout();
        // theta*(t) once for every context the bench reproduces in.
        let joints = arm.joint_names();
        let desired = Desired::from_models(
            &models.theta,
            &models.x,
            joints,
            scenario.reproduction.steps,
        )?
        .with_duration(demos.mean_duration_s())
        .with_grasp_at(grasp.at);
        let desired = match grasp.offset_m {
            Some(o) => desired.with_held_offset(o.into()),
            None => desired,
        }
        .with_optima(arm, layout.goal_marker(arm));
        Ok(Self {
            arm,
            layout,
            desired,
            grasp,
            solver: scenario.reproduction.solver_params(),
            solved_m: scenario.costmap.solved_m,
            physics: scenario.reproduction.physics,
        })
    }
}

/// Reproduction (paper III-B, IV-B): every method at every named context (context order, then
/// method order), the metric and collision-aware ones replayed in physics.
pub fn reproduce_contexts(
    scenario: &Scenario,
    bench: &Bench,
    progress: &dyn Progress,
) -> Result<Vec<Reproduced>, PipelineError> {
    let contexts = Context::named(scenario, bench.layout, bench.arm);
    let jobs: Vec<(usize, Method)> = (0..contexts.len())
        .flat_map(|c| Method::ALL.iter().map(move |m| (c, *m)))
        .collect();
    progress.begin("reproduce", Some(jobs.len() as u64));
    let reps: Vec<_> = jobs
        .par_iter()
        .map(|&(c, m)| {
            let ctx = &contexts[c];
            let checker = CollisionChecker::new(bench.arm, &ctx.layout);
            let rep = reproduce(bench.arm, &bench.desired, ctx, m, &checker, &bench.solver);
            progress.advance();
            rep
        })
        .collect();
    progress.end(&format!(
        "{} contexts x {} methods",
        contexts.len(),
        Method::ALL.len()
    ));
    let replayed: Vec<usize> = (0..reps.len())
        .filter(|&i| bench.physics && !reps[i].method.is_baseline())
        .collect();
    let items: Vec<_> = replayed
        .iter()
        .map(|&i| (jobs[i].0, &contexts[jobs[i].0], &reps[i]))
        .collect();
    progress.begin("replay", Some(items.len() as u64));
    let outcomes = replay_distinct(bench.arm, &items, &bench.grasp, progress)?;
    progress.end(&format!("{} physics replays", items.len()));
    let mut physics = vec![None; reps.len()];
    for (i, o) in replayed.into_iter().zip(outcomes) {
        physics[i] = Some(o);
    }
    Ok(reps
        .into_iter()
        .zip(physics)
        .map(|(reproduction, physics)| Reproduced {
            reproduction,
            physics,
        })
        .collect())
}

/// The cost map (paper IV-B, Figs. 8 and 9) over `cells` x `cells` contexts.
pub fn map_costs(bench: &Bench, cells: usize, progress: &dyn Progress) -> CostMap {
    progress.begin("costmap", Some((cells * cells) as u64));
    let t = std::time::Instant::now();
    let map = costmap(
        bench.arm,
        &bench.desired,
        bench.layout,
        cells,
        &bench.solver,
        bench.solved_m,
        progress,
    );
    progress.end(&format!(
        "{cells} x {cells} cells in {:.2} s",
        t.elapsed().as_secs_f64()
    ));
    map
}

/// The reachable cells of the map's `[costmap] physics_cells` subsample replayed in physics with
/// the metric and the collision-aware reproductions (none without physics).
pub fn replay_map(
    scenario: &Scenario,
    bench: &Bench,
    map: &CostMap,
    progress: &dyn Progress,
) -> Result<Vec<ReplayedCell>, PipelineError> {
    let per_axis = scenario.costmap.physics_cells;
    if !bench.physics || per_axis == 0 {
        return Ok(Vec::new());
    }
    let sub = subsample_cells(map, per_axis);
    if sub.is_empty() {
        return Ok(Vec::new());
    }
    progress.begin(
        "costmap physics",
        Some((sub.len() * MAP_METHODS.len()) as u64),
    );
    let replayed = replay_subsample(
        bench.arm,
        &bench.desired,
        bench.layout,
        map,
        &sub,
        &MAP_METHODS,
        &bench.solver,
        &bench.grasp,
        progress,
    )?;
    progress.end(&format!(
        "{} reachable cells x {} methods",
        sub.len(),
        MAP_METHODS.len()
    ));
    Ok(replayed)
}
