use crate::data::{Dataset, Sequence};
use crate::learn::{LearnError, LearnParams, Progress, TaskModel, fit_task};
use crate::record;
use crate::reproduce::{
    CollisionChecker, Context, CostMap, Desired, GraspPlan, Method, PhysicsOutcome, ReplayedCell,
    ReproduceError, Reproduction, costmap, replay_distinct, replay_subsample, reproduce,
    subsample_cells,
};
use crate::robot::Chain;
use crate::scenario::{Scenario, Task};
use crate::sim::SimError;
use crate::teach::{DemoSummary, Demonstration, HAND_COLUMNS, JOINT_COLUMNS, TeachError, Teacher};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;
use thiserror::Error;

/// Why a run could not complete.
#[derive(Debug, Error)]
pub enum PipelineError {
    /// Demonstrations failed.
    #[error(transparent)]
    Teach(#[from] TeachError),
    /// Learning failed.
    #[error("learning the {modality} model: {source}")]
    Learn {
        /// `theta` or `x`.
        modality: &'static str,
        /// The cause.
        source: LearnError,
    },
    /// Reproduction could not be set up.
    #[error(transparent)]
    Reproduce(#[from] ReproduceError),
    /// The physics replay failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// Writing results failed.
    #[error("{}: cannot write results: {message}", path.display())]
    Write {
        /// The folder or file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// Progress of the stages; `()` reports nothing.
pub trait Stages: Sync {
    /// A stage starts, with `total` units if known.
    fn begin(&self, _stage: &str, _total: Option<u64>) {}
    /// One unit of the current stage finished.
    fn advance(&self) {}
    /// The current stage ended.
    fn end(&self, _message: &str) {}
}

impl Stages for () {}

struct LearnProgress<'a>(&'a dyn Stages);

impl Progress for LearnProgress<'_> {
    fn start(&self, _total: u64) {}
    fn advance(&self) {
        self.0.advance();
    }
}

/// Options of [`run`] beyond the scenario.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Results folder (default results/<name>); replaced whole at the end.
    pub out: PathBuf,
    /// Cost map cells per axis, overriding the scenario's (e.g. a reduced grid in CI).
    pub costmap_cells: Option<usize>,
}

/// One recognition decision.
#[derive(Debug, Clone, Serialize)]
pub struct RecognitionEntry {
    /// The file, relative to the results folder.
    pub file: String,
    /// The forward algorithm's log-likelihood per sample.
    pub per_sample: f64,
    /// The model's decision.
    pub accepted: bool,
    /// What it should be: true for the held-out demonstration of this task.
    pub expected: bool,
}

/// One reproduction's figures.
#[derive(Debug, Clone, Serialize)]
pub struct ContextEntry {
    /// Context name.
    pub name: String,
    /// `metric`, `joints` or `hand`.
    pub method: Method,
    /// Mean H.
    pub mean_cost: f64,
    /// |x'(T) - x_d(T)| (m).
    pub final_error: f64,
    /// Steps with a collision.
    pub collisions: usize,
    /// Joint-steps at a position limit.
    pub saturations: usize,
    /// Joint-steps held at the joint's speed limit.
    pub velocity_saturations: usize,
    /// The distinct `link/other` pairs that collided.
    pub collided: Vec<String>,
    /// Physics replay outcome (metric reproductions of the named contexts).
    pub physics: Option<PhysicsOutcome>,
}

/// The cost map's figures.
#[derive(Debug, Clone, Serialize)]
pub struct CostMapSummary {
    /// Cells computed.
    pub cells: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Largest final error over the map (m).
    pub worst_final_error: f64,
    /// Smallest and largest mean H over the map.
    pub mean_cost_range: [f64; 2],
    /// Cells with a collision.
    pub cells_with_collisions: usize,
    /// Cells the reachability reference reaches (a collision-free posture at the task's end).
    pub reachable_cells: usize,
    /// Reachable cells whose reproduction ends within 10 mm of x_d(T) with no collision
    /// ([`crate::reproduce::CostMapCell::solved`]).
    pub reachable_cells_solved: usize,
    /// Cells where the collision-aware reproduction collides.
    pub avoid_cells_with_collisions: usize,
    /// Reachable cells the collision-aware reproduction solves (the same test).
    pub reachable_cells_solved_avoid: usize,
    /// The physics replays of the subsample's reachable cells, per method (empty without
    /// physics).
    pub physics: Vec<MapPhysics>,
}

/// How one method's reproductions of the cost map's subsample fare in physics.
#[derive(Debug, Clone, Serialize)]
pub struct MapPhysics {
    /// The method.
    pub method: Method,
    /// Reachable cells of the subsample replayed.
    pub replayed: usize,
    /// Of them, those whose object ends within `threshold_m` of its goal, no obstacle moved.
    pub passed: usize,
    /// `passed / replayed` (1 when none was replayed).
    pub pass_rate: f64,
    /// The goal distance judged (m): `checks.context_physics_error_m`, else 0.015.
    pub threshold_m: f64,
    /// Replays in which the knight or the bishop moved (chess).
    pub obstacles_moved: usize,
    /// The largest end distance of the object from its goal (m).
    pub worst_object_error_m: f64,
}

/// The goal distance a cost-map replay is judged by when the scenario sets none (m).
pub const MAP_PHYSICS_DEFAULT_M: f64 = 0.015;

/// BIC-selected state counts, and how the states read as phases.
#[derive(Debug, Clone, Serialize)]
pub struct States {
    /// Joint-angle model.
    pub theta: usize,
    /// Hand-path model.
    pub x: usize,
    /// The hand path's GMR covariance over the first third of the task against the last
    /// third ([`TaskModel::spread_ratio`]).
    pub x_spread_ratio: f64,
}

/// `summary.json`: every figure of a run and every check.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Task.
    pub task: Task,
    /// The seed of every random stream.
    pub seed: u64,
    /// States chosen by BIC.
    pub states: States,
    /// Recognition decisions.
    pub recognition: Vec<RecognitionEntry>,
    /// Reproductions at the named contexts.
    pub contexts: Vec<ContextEntry>,
    /// The cost map.
    pub costmap: CostMapSummary,
    /// Checks against the scenario's thresholds.
    pub checks: Vec<super::Check>,
    /// The training demonstrations.
    pub demos: Vec<DemoSummary>,
    /// Seconds per stage.
    pub timings: BTreeMap<String, f64>,
    /// The method whose reproductions the named-context checks judge
    /// (`[reproduction] method`).
    pub judged_method: Method,
}

/// Everything a run produced, in memory.
pub struct Report {
    /// The figures.
    pub summary: Summary,
    /// Training demonstrations.
    pub demos: Vec<Demonstration>,
    /// The joint model.
    pub theta_model: TaskModel,
    /// The hand-path model.
    pub x_model: TaskModel,
    /// Desired trajectories.
    pub desired: Desired,
    /// Reproductions (every context, every method).
    pub reproductions: Vec<Reproduction>,
    /// The cost map.
    pub costmap: CostMap,
    /// The cost map's subsample replayed in physics (cell order, then method).
    pub costmap_physics: Vec<ReplayedCell>,
    /// The replays' timing and grip, from the demonstrations.
    pub grasp: GraspPlan,
    /// The held-out demonstration of the task (recognition).
    pub held_out: Demonstration,
    /// The other task's demonstration (recognition).
    pub other: Demonstration,
    /// The robot model.
    pub robot: crate::robot::Robot,
    /// The demonstrated scene layout.
    pub layout: crate::sim::SceneLayout,
}

impl Report {
    /// True when every check passed.
    pub fn passed(&self) -> bool {
        self.summary.checks.iter().all(|c| c.passed)
    }
}

/// Per method, how the cost map's replays fare against `threshold_m`.
fn map_physics_summary(replayed: &[ReplayedCell], threshold_m: f64) -> Vec<MapPhysics> {
    Method::ALL
        .into_iter()
        .filter(|m| replayed.iter().any(|r| r.method == *m))
        .map(|method| {
            let of: Vec<&ReplayedCell> = replayed.iter().filter(|r| r.method == method).collect();
            let passed = of.iter().filter(|r| r.passed(threshold_m)).count();
            MapPhysics {
                method,
                replayed: of.len(),
                passed,
                pass_rate: if of.is_empty() {
                    1.0
                } else {
                    passed as f64 / of.len() as f64
                },
                threshold_m,
                obstacles_moved: of.iter().filter(|r| r.obstacles_moved).count(),
                worst_object_error_m: of.iter().map(|r| r.object_error_m).fold(0.0, f64::max),
            }
        })
        .collect()
}

fn dataset(columns: &[&str], seqs: Vec<Sequence>) -> Dataset {
    Dataset {
        columns: columns.iter().map(|s| s.to_string()).collect(),
        sequences: seqs,
    }
}

/// Runs the whole pipeline for `scenario` and writes `opts.out` (ARCHITECTURE.md outputs).
pub fn run(
    scenario: &Scenario,
    opts: &RunOptions,
    stages: &dyn Stages,
) -> Result<Report, PipelineError> {
    let report = execute(scenario, opts.costmap_cells, stages)?;
    write_results(&report, scenario, &opts.out, stages)?;
    Ok(report)
}

/// Every stage of the pipeline for `scenario` in memory, the checks included; nothing is
/// written. `costmap_cells` overrides the scenario's grid.
pub fn execute(
    scenario: &Scenario,
    costmap_cells: Option<usize>,
    stages: &dyn Stages,
) -> Result<Report, PipelineError> {
    let mut timings = BTreeMap::new();
    let samples = scenario.demonstrations.samples;
    let count = scenario.demonstrations.count;

    // Demonstrations: `count` for training, one held out, one of the other task.
    let t = Instant::now();
    stages.begin("demos", Some(count as u64 + 2));
    let teacher = Teacher::new(scenario)?;
    let mut other_scenario = scenario.clone();
    other_scenario.task = match scenario.task {
        Task::Chess => Task::Sugar,
        Task::Sugar => Task::Chess,
    };
    other_scenario.seed = scenario.seed ^ 0x0123_4567_89ab_cdef;
    let other_teacher = Teacher::new(&other_scenario)?;
    let mut all: Vec<Demonstration> = (1..=count + 2)
        .into_par_iter()
        .map(|i| {
            let d = if i <= count + 1 {
                teacher.demonstrate(i)
            } else {
                other_teacher.demonstrate(1)
            };
            stages.advance();
            d
        })
        .collect::<Result<_, _>>()?;
    let other = all.pop().expect("count + 2 demonstrations");
    let held_out = all.pop().expect("count + 1 demonstrations");
    let demos = all;
    stages.end(&format!("{} + 2 demonstrations", demos.len()));
    timings.insert("demos".into(), t.elapsed().as_secs_f64());

    // Learning.
    let t = Instant::now();
    let params = LearnParams {
        max_states: scenario.learning.max_states,
        restarts: scenario.learning.restarts,
        seed: scenario.seed,
        encoding: scenario.learning.encoding,
        covariance: scenario.learning.covariance,
        ..LearnParams::default()
    };
    let per_model = (params.max_states * params.restarts + count) as u64;
    stages.begin("learn", Some(2 * per_model));
    let theta_data = dataset(
        &JOINT_COLUMNS,
        demos.iter().map(|d| d.joints_normalized(samples)).collect(),
    );
    let x_data = dataset(
        &HAND_COLUMNS,
        demos.iter().map(|d| d.hand_normalized(samples)).collect(),
    );
    let progress = LearnProgress(stages);
    let floor = |v: Option<f64>| LearnParams {
        min_std: v.into_iter().collect(),
        ..params.clone()
    };
    let theta_model = fit_task(
        &theta_data,
        &floor(scenario.learning.min_std_theta),
        &progress,
    )
    .map_err(|source| PipelineError::Learn {
        modality: "theta",
        source,
    })?
    .model;
    let x_model = fit_task(&x_data, &floor(scenario.learning.min_std_x), &progress)
        .map_err(|source| PipelineError::Learn {
            modality: "x",
            source,
        })?
        .model;
    stages.end(&format!(
        "K = {} (theta), {} (x)",
        theta_model.states, x_model.states
    ));
    timings.insert("learn".into(), t.elapsed().as_secs_f64());

    // Recognition.
    let header = |cols: &[&str]| {
        std::iter::once("t".to_string())
            .chain(cols.iter().map(|s| s.to_string()))
            .collect::<Vec<_>>()
    };
    let (th, xh) = (header(&JOINT_COLUMNS), header(&HAND_COLUMNS));
    let cases = [
        (
            format!("demos/heldout/theta_{}.csv", held_out.index),
            &theta_model,
            &th,
            held_out.joints_normalized(samples),
            true,
        ),
        (
            format!("demos/heldout/x_{}.csv", held_out.index),
            &x_model,
            &xh,
            held_out.hand_normalized(samples),
            true,
        ),
        (
            "demos/other/theta_1.csv".to_string(),
            &theta_model,
            &th,
            other.joints_normalized(samples),
            false,
        ),
        (
            "demos/other/x_1.csv".to_string(),
            &x_model,
            &xh,
            other.hand_normalized(samples),
            false,
        ),
    ];
    let mut recognition = Vec::new();
    for (file, model, cols, seq, expected) in &cases {
        let r = model
            .recognize(file, cols, seq)
            .map_err(|source| PipelineError::Learn {
                modality: "recognition",
                source,
            })?;
        recognition.push(RecognitionEntry {
            file: file.clone(),
            per_sample: r.per_sample.max(f64::MIN),
            accepted: r.accepted,
            expected: *expected,
        });
    }

    // Reproductions at the named contexts.
    let t = Instant::now();
    let duration = demos.iter().map(|d| d.summary.duration_s).sum::<f64>() / demos.len() as f64;
    let desired = Desired::from_models(&theta_model, &x_model, scenario.reproduction.steps)?
        .with_duration(duration);
    let robot = teacher.robot();
    let chain = Chain::right_arm(robot).map_err(TeachError::from)?;
    let base_layout = teacher.layout().clone();
    let contexts = Context::named(scenario, &base_layout, robot);
    let grasp_at = demos
        .iter()
        .map(|d| d.summary.grasp_s / d.summary.duration_s)
        .sum::<f64>()
        / demos.len() as f64;
    let mean_offset = |i: usize| {
        demos
            .iter()
            .map(|d| d.summary.grasp_offset_m[i])
            .sum::<f64>()
            / demos.len() as f64
    };
    let grasp = GraspPlan {
        duration_s: duration,
        at: grasp_at,
        offset_m: Some([mean_offset(0), mean_offset(1), mean_offset(2)]),
        tolerance_m: scenario.reproduction.grasp_tolerance_m,
    };
    stages.begin(
        "reproduce",
        Some((contexts.len() * Method::ALL.len()) as u64),
    );
    let jobs: Vec<(usize, Method)> = (0..contexts.len())
        .flat_map(|c| Method::ALL.iter().map(move |m| (c, *m)))
        .collect();
    let urdf = scenario.robot_path();
    let solver = scenario.reproduction.solver_params();
    let reps: Vec<Reproduction> = jobs
        .par_iter()
        .map(|&(c, m)| {
            let ctx = &contexts[c];
            let checker = CollisionChecker::new(robot, &ctx.layout);
            let rep = reproduce(robot, &chain, &desired, ctx, m, &checker, &solver);
            stages.advance();
            rep
        })
        .collect();
    stages.end(&format!(
        "{} contexts x {} methods",
        contexts.len(),
        Method::ALL.len()
    ));
    // Physics for the metric and the collision-aware reproductions.
    let replayed: Vec<usize> = (0..reps.len())
        .filter(|&i| !reps[i].method.is_baseline() && scenario.reproduction.physics)
        .collect();
    let items: Vec<(usize, &Context, &Reproduction)> = replayed
        .iter()
        .map(|&i| (jobs[i].0, &contexts[jobs[i].0], &reps[i]))
        .collect();
    stages.begin("replay", Some(items.len() as u64));
    let outcomes = replay_distinct(&urdf, robot, &items, &grasp, &|| stages.advance())?;
    stages.end(&format!("{} physics replays", items.len()));
    let mut physics: Vec<Option<PhysicsOutcome>> = vec![None; reps.len()];
    for (i, o) in replayed.into_iter().zip(outcomes) {
        physics[i] = Some(o);
    }
    let results: Vec<(Reproduction, Option<PhysicsOutcome>)> =
        reps.into_iter().zip(physics).collect();
    timings.insert("reproduce".into(), t.elapsed().as_secs_f64());
    let context_entries: Vec<ContextEntry> = results
        .iter()
        .map(|(r, p)| ContextEntry {
            name: r.context.clone(),
            method: r.method,
            mean_cost: r.mean_cost,
            final_error: r.final_error,
            collisions: r.collision_steps,
            saturations: r.saturations,
            velocity_saturations: r.velocity_saturations,
            collided: {
                let mut v: Vec<String> = r
                    .collisions
                    .iter()
                    .map(|c| format!("{}/{}", c.link, c.other))
                    .collect();
                v.sort();
                v.dedup();
                v
            },
            physics: p.clone(),
        })
        .collect();
    let reproductions: Vec<Reproduction> = results.into_iter().map(|(r, _)| r).collect();

    // Cost map.
    let t = Instant::now();
    let cells = costmap_cells.unwrap_or(scenario.costmap.cells);
    stages.begin("costmap", Some((cells * cells) as u64));
    let map = costmap(
        robot,
        &chain,
        &desired,
        &base_layout,
        cells,
        &solver,
        &|| stages.advance(),
    );
    let seconds = t.elapsed().as_secs_f64();
    stages.end(&format!("{cells} x {cells} cells in {seconds:.2} s"));
    timings.insert("costmap".into(), seconds);
    let t = Instant::now();
    let per_axis = scenario.costmap.physics_cells;
    let sub = if scenario.reproduction.physics && per_axis > 0 {
        subsample_cells(&map, per_axis)
    } else {
        Vec::new()
    };
    const MAP_METHODS: [Method; 2] = [Method::Metric, Method::Avoid];
    let replayed = if sub.is_empty() {
        Vec::new()
    } else {
        stages.begin(
            "costmap physics",
            Some((sub.len() * MAP_METHODS.len()) as u64),
        );
        let r = replay_subsample(
            &urdf,
            robot,
            &chain,
            &desired,
            &base_layout,
            &map,
            &sub,
            &MAP_METHODS,
            &solver,
            &grasp,
            &|| stages.advance(),
        )?;
        stages.end(&format!(
            "{} reachable cells x {} methods",
            sub.len(),
            MAP_METHODS.len()
        ));
        r
    };
    timings.insert("costmap_physics".into(), t.elapsed().as_secs_f64());
    let threshold_m = scenario
        .checks
        .context_physics_error_m
        .unwrap_or(MAP_PHYSICS_DEFAULT_M);
    let costmap_summary = CostMapSummary {
        cells: map.cells.len(),
        seconds,
        worst_final_error: map.cells.iter().map(|c| c.final_error).fold(0.0, f64::max),
        mean_cost_range: [
            map.cells
                .iter()
                .map(|c| c.mean_cost)
                .fold(f64::INFINITY, f64::min),
            map.cells
                .iter()
                .map(|c| c.mean_cost)
                .fold(f64::NEG_INFINITY, f64::max),
        ],
        cells_with_collisions: map.cells.iter().filter(|c| c.collisions > 0).count(),
        reachable_cells: map.cells.iter().filter(|c| c.reachable).count(),
        reachable_cells_solved: map.cells.iter().filter(|c| c.solved()).count(),
        avoid_cells_with_collisions: map.cells.iter().filter(|c| c.avoid.collisions > 0).count(),
        reachable_cells_solved_avoid: map.cells.iter().filter(|c| c.avoid_solved()).count(),
        physics: map_physics_summary(&replayed, threshold_m),
    };

    let mut summary = Summary {
        scenario: scenario.name.clone(),
        task: scenario.task,
        seed: scenario.seed,
        states: States {
            theta: theta_model.states,
            x: x_model.states,
            x_spread_ratio: x_model.spread_ratio(),
        },
        recognition,
        contexts: context_entries,
        costmap: costmap_summary,
        checks: Vec::new(),
        demos: demos.iter().map(|d| d.summary.clone()).collect(),
        timings,
        judged_method: scenario.reproduction.method,
    };
    summary.checks = super::evaluate(&scenario.checks, &summary);
    let report = Report {
        summary,
        demos,
        theta_model,
        x_model,
        desired,
        reproductions,
        costmap: map,
        costmap_physics: replayed,
        grasp,
        held_out,
        other,
        robot: robot.clone(),
        layout: base_layout,
    };
    Ok(report)
}

/// Writes `report` as the results folder `out` (ARCHITECTURE.md outputs), whole through a
/// temporary sibling and renamed, so a failure leaves the previous results as they were.
pub fn write_results(
    report: &Report,
    scenario: &Scenario,
    out: &std::path::Path,
    stages: &dyn Stages,
) -> Result<(), PipelineError> {
    let samples = scenario.demonstrations.samples;
    let (held_out, other) = (&report.held_out, &report.other);
    let t = Instant::now();
    stages.begin("write", None);
    let recording_s = std::cell::Cell::new(0.0);
    let write = |dir: &std::path::Path| -> Result<(), Box<dyn std::error::Error>> {
        record::write_demos_into(&dir.join("demos"), &report.demos, samples)?;
        record::write_demos_into(
            &dir.join("demos/heldout"),
            std::slice::from_ref(held_out),
            samples,
        )?;
        record::write_demos_into(
            &dir.join("demos/other"),
            std::slice::from_ref(other),
            samples,
        )?;
        std::fs::write(dir.join("model_theta.json"), report.theta_model.to_json())?;
        std::fs::write(dir.join("model_x.json"), report.x_model.to_json())?;
        std::fs::write(
            dir.join("desired.csv"),
            record::desired_csv(&report.desired),
        )?;
        std::fs::write(
            dir.join("reproductions.csv"),
            record::reproductions_csv(&report.reproductions),
        )?;
        std::fs::write(
            dir.join("costmap.csv"),
            record::costmap_csv(&report.costmap),
        )?;
        std::fs::write(
            dir.join("costmap_physics.csv"),
            record::costmap_physics_csv(report.costmap.task, &report.costmap_physics),
        )?;
        record::write_figures(dir, report)?;
        #[cfg(feature = "rerun")]
        {
            let t = Instant::now();
            record::write_recording(
                &dir.join("recording.rrd"),
                report,
                &report.robot,
                &report.layout,
            )?;
            recording_s.set(t.elapsed().as_secs_f64());
        }
        Ok(())
    };
    let mut summary_text = String::new();
    crate::atomic::write_dir(out, |dir| -> Result<(), PipelineError> {
        write(dir).map_err(|e| PipelineError::Write {
            path: dir.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut s = report.summary.clone();
        s.timings.insert("write".into(), t.elapsed().as_secs_f64());
        s.timings.insert("recording".into(), recording_s.get());
        summary_text = serde_json::to_string_pretty(&s).expect("summary serialises") + "\n";
        std::fs::write(dir.join("summary.json"), &summary_text).map_err(|e| PipelineError::Write {
            path: dir.join("summary.json"),
            message: e.to_string(),
        })
    })
    .map_err(|e| match e {
        // The folder itself (creating, replacing, renaming): name it.
        PipelineError::Write { path, message } if path.as_os_str() == "results" => {
            PipelineError::Write {
                path: out.to_path_buf(),
                message,
            }
        }
        other => other,
    })?;
    stages.end(&format!("{}", out.display()));
    Ok(())
}

/// An I/O error of the results folder itself; [`run`] replaces the placeholder path with the
/// folder's.
impl From<std::io::Error> for PipelineError {
    fn from(e: std::io::Error) -> Self {
        PipelineError::Write {
            path: PathBuf::from("results"),
            message: e.to_string(),
        }
    }
}
