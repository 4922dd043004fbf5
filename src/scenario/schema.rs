use super::ScenarioError;
use crate::data::Modality;
use crate::learn::LearnParams;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A task description: a task file's path (relative to the scenario file's folder), or the
/// description itself (what a scenario holds once read, and how sweep plans keep it).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum TaskRef {
    /// `task = "tasks/chess.toml"`.
    File(PathBuf),
    /// The description, read.
    Inline(Box<crate::task::TaskDef>),
}

impl TaskRef {
    /// The description (a scenario read by [`Scenario::from_str_at`] holds it).
    pub fn def(&self) -> &crate::task::TaskDef {
        match self {
            Self::Inline(d) => d,
            Self::File(p) => panic!("task file {} not read", p.display()),
        }
    }

    /// Reads the task file, if this names one, relative to the folder of `scenario` (whose
    /// `text` gives the line of `key` in a message when the file cannot be read).
    fn resolve(&mut self, scenario: &Path, text: &str, key: &str) -> Result<(), ScenarioError> {
        if let Self::File(p) = self {
            let dir = scenario.parent().unwrap_or(Path::new("."));
            let path = if p.is_absolute() {
                p.clone()
            } else {
                dir.join(&p)
            };
            let def = crate::task::TaskDef::from_file(&path).map_err(|e| match e {
                ScenarioError::Io { path, source } => ScenarioError::OutOfRange {
                    path: scenario.into(),
                    line: crate::task::line_in(text, "", None, key),
                    field: key.into(),
                    value: format!("{:?}", p.display().to_string()),
                    expected: format!(
                        "a task file, relative to the scenario's folder ({} cannot be read: {source})",
                        path.display()
                    ),
                },
                other => other,
            })?;
            *self = Self::Inline(Box::new(def));
        }
        Ok(())
    }
}

/// The robot: an arm description file's path (relative to the scenario file's folder;
/// `robots/hoap2_right_arm.toml`), or a `[robot]` table in the scenario itself. Read, a scenario
/// holds the description, its paths relative to the scenario's folder or absolute.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum RobotRef {
    /// `robot = "../robots/hoap2_right_arm.toml"`.
    File(PathBuf),
    /// A `[robot]` table ([`crate::robot::ArmSpec`]).
    Inline(Box<crate::robot::ArmSpec>),
}

impl RobotRef {
    /// The description (a scenario read by [`Scenario::from_str_at`] holds it).
    pub fn spec(&self) -> &crate::robot::ArmSpec {
        match self {
            Self::Inline(s) => s,
            Self::File(p) => panic!("robot file {} not read", p.display()),
        }
    }

    /// Reads the arm description file, if this names one, relative to the folder of
    /// `scenario`; its URDF and package paths, relative to the file's own folder, become
    /// absolute.
    fn resolve(&mut self, scenario: &Path, text: &str) -> Result<(), ScenarioError> {
        let Self::File(p) = self else {
            return Ok(());
        };
        let dir = scenario.parent().unwrap_or(Path::new("."));
        let path = if p.is_absolute() {
            p.clone()
        } else {
            dir.join(&p)
        };
        let unreadable = |message: String| ScenarioError::OutOfRange {
            path: scenario.into(),
            line: crate::task::line_in(text, "", None, "robot"),
            field: "robot".into(),
            value: format!("{:?}", p.display().to_string()),
            expected: message,
        };
        let body = std::fs::read_to_string(&path).map_err(|e| {
            unreadable(format!(
                "an arm description file, relative to the scenario's folder ({} cannot be \
                 read: {e})",
                path.display()
            ))
        })?;
        let mut spec: crate::robot::ArmSpec =
            toml::from_str(&body).map_err(|e| ScenarioError::Parse {
                path: path.clone(),
                message: one_line(&e.to_string()),
            })?;
        spec.source = path.clone();
        let folder = path.parent().unwrap_or(Path::new("."));
        let absolute = |q: &Path| {
            let q = folder.join(q);
            std::path::absolute(&q).unwrap_or(q)
        };
        spec.urdf = absolute(&spec.urdf);
        spec.package_path = spec.package_path.iter().map(|q| absolute(q)).collect();
        *self = Self::Inline(Box::new(spec));
        Ok(())
    }
}

/// A path (a string) or a table read as `T`, whose own error (a misspelt key, a wrong type)
/// is the error: serde's untagged enums only say that no variant matched.
fn path_or_table<'de, D, T>(d: D, expecting: &'static str) -> Result<Result<PathBuf, T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    struct PathOrTable<T>(&'static str, std::marker::PhantomData<T>);
    impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for PathOrTable<T> {
        type Value = Result<PathBuf, T>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str(self.0)
        }
        fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
            Ok(Ok(PathBuf::from(v)))
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
            T::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(Err)
        }
    }
    d.deserialize_any(PathOrTable(expecting, std::marker::PhantomData))
}

impl<'de> Deserialize<'de> for TaskRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(
            match path_or_table(d, "a task file's path (relative to the scenario's folder)")? {
                Ok(p) => Self::File(p),
                Err(def) => Self::Inline(Box::new(def)),
            },
        )
    }
}

impl<'de> Deserialize<'de> for RobotRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(
            match path_or_table(d, "an arm description file's path, or a [robot] table")? {
                Ok(p) => Self::File(p),
                Err(spec) => Self::Inline(Box::new(spec)),
            },
        )
    }
}

/// The demonstrations the scripted teacher gives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Demonstrations {
    /// How many (default 5, as in the paper).
    pub count: usize,
    /// Samples per demonstration after time normalisation, T. Absent (the default): each
    /// demonstration keeps the samples its sensors took (15 Hz, about 55 for a chess
    /// demonstration) with time normalised to [0, 1]; with `samples = T` every demonstration is
    /// interpolated to T evenly spaced points, as in the authors' 2007 journal paper.
    pub samples: Option<usize>,
    /// Standard deviation of the start posture around the nominal one, per joint (rad, default 0.25).
    pub start_spread_rad: f64,
    /// Spread of the demonstrator's habitual humeral rotation (rad, default 0.2): the redundant
    /// degree of freedom (elbow swivel) differs between demonstrations, in joint space only.
    pub posture_spread_rad: f64,
    /// Spread of what a context varies between demonstrations, in the task's units (m for a
    /// goal's position, rad for joints): overrides the task's `[context] spread` for this
    /// scenario's own teacher (default: the task's). The joint angles at the goal then vary
    /// while the hand relative to the goal does not.
    pub context_spread: Option<f64>,
    /// Jitter of the approach via-point (m, default 0.03): the loosely constrained phase.
    pub approach_jitter_m: f64,
    /// Jitter of the grasp and goal waypoints (m, default 0.001): the tightly constrained phases.
    pub grasp_jitter_m: f64,
    /// Amplitude of the smooth hand tremor (m, default 0.0008).
    pub tremor_m: f64,
    /// Relative spread of segment durations (default 0.15).
    pub duration_spread: f64,
    /// A demonstration meets the task when its moved object ends within this distance of its
    /// goal (as the task's `[outcome] distance` measures it) and no obstacle was touched or
    /// moved (m, default 0.01).
    pub success_error_m: f64,
    /// How many times the teacher may redo a demonstration that did not meet the task, with a
    /// fresh draw of its variation (default 3); `redone` in demos/summary.json counts them.
    pub max_redos: usize,
    /// The hard-coded gripper's capture range while demonstrating: "close" holds the object if
    /// its centre is within this distance of the hand point (m, default 0.03; the task's
    /// robot's `grasp_offset_m` must be well inside it).
    pub grasp_tolerance_m: f64,
    /// Where this robot's hand holds this task's moved object: the hand point's offset from the
    /// object's centre (m, world axes), in place of the robot file's `grasp_offset_m` (which
    /// is how the hand holds an object by default). A scenario is one robot doing one task, so
    /// how the one's hand takes the other's object is said here, not in the task file. Not
    /// scaled by `[placement]`: it is the hand's.
    pub grasp_offset_m: Option<[f64; 3]>,
}

impl Default for Demonstrations {
    fn default() -> Self {
        Self {
            count: 5,
            samples: None,
            start_spread_rad: 0.25,
            posture_spread_rad: 0.2,
            context_spread: None,
            approach_jitter_m: 0.03,
            grasp_jitter_m: 0.001,
            tremor_m: 0.0008,
            duration_spread: 0.15,
            success_error_m: 0.01,
            max_redos: 3,
            grasp_tolerance_m: 0.03,
            grasp_offset_m: None,
        }
    }
}

/// The simulated sensors (paper section IV-A).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sensors {
    /// Joint encoder resolution (pulses per degree, default 209).
    pub encoder_pulses_per_degree: f64,
    /// Rate the encoders and the vision system are sampled at for learning (Hz, default 15).
    pub rate_hz: f64,
    /// Standard deviation of the vision system's error per axis (m, default 0.0058: the paper's
    /// "10 mm accuracy" read as a 10 mm RMS 3-D error, 0.01 / sqrt(3) per axis).
    pub vision_noise_m: f64,
}

impl Default for Sensors {
    fn default() -> Self {
        Self {
            encoder_pulses_per_degree: 209.0,
            rate_hz: 15.0,
            vision_noise_m: 0.0058,
        }
    }
}

/// A named reproduction context: what the task's context varies, set by its name
/// (`goal = [x, y]`, `head = [pan, tilt]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedContext {
    /// Name used in results files.
    pub name: String,
    /// The value of what the context varies, under the task's `[context] name`; exactly one.
    #[serde(flatten)]
    pub set: std::collections::BTreeMap<String, [f64; 2]>,
}

impl NamedContext {
    /// The context's coordinates (checked present when the scenario was read).
    pub fn coords(&self) -> [f64; 2] {
        *self
            .set
            .values()
            .next()
            .expect("a checked context sets one value")
    }
}

/// The cost map grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CostMapConfig {
    /// Cells along each axis (default 21).
    pub cells: usize,
    /// Cells along each axis of the subsample replayed in physics (default 5, spread evenly
    /// with the grid's ends; its reachable cells are replayed; 0: none). Needs
    /// `reproduction.physics`.
    pub physics_cells: usize,
    /// A cell's reproduction solves the task when it ends within this of the task's end (m,
    /// default 0.01); the cell's reachability reference must reach within half of it.
    pub solved_m: f64,
}

impl Default for CostMapConfig {
    fn default() -> Self {
        Self {
            cells: 21,
            physics_cells: 5,
            solved_m: 0.01,
        }
    }
}

/// How the two models are learned (the `imitate learn` options).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Learning {
    /// Largest K of the BIC sweep (default 15).
    pub max_states: usize,
    /// EM restarts per K (default 5).
    pub restarts: usize,
    /// `hmm` (default) or `joint`.
    pub encoding: crate::learn::Encoding,
    /// `linear` (default), `squared` or `total`.
    pub covariance: crate::learn::CovarianceRule,
    /// Covariance floor of the joint-angle model: the smallest standard deviation of each joint
    /// angle in every state (rad; default none).
    pub min_std_theta: Option<f64>,
    /// Covariance floor of the hand-path model: the smallest standard deviation of each hand
    /// coordinate in every state (m; default none).
    pub min_std_x: Option<f64>,
    /// What recognition scores with: `fitted` (default: the states as EM fitted them) or
    /// `predictive` (each state's posterior predictive given the demonstrations).
    pub recognition: crate::learn::Emissions,
}

impl Default for Learning {
    /// The learning core's defaults ([`LearnParams::default`]), no covariance floor.
    fn default() -> Self {
        let d = LearnParams::default();
        Self {
            max_states: d.max_states,
            restarts: d.restarts,
            encoding: d.encoding,
            covariance: d.covariance,
            min_std_theta: None,
            min_std_x: None,
            recognition: d.recognition,
        }
    }
}

/// Reproduction settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Reproduction {
    /// Time steps of a reproduction (default 100).
    pub steps: usize,
    /// Replay the named contexts' metric reproductions in physics (default true).
    pub physics: bool,
    /// The replay's gripper capture range (m, default 0.02): it closes only if the object is
    /// within this distance of where the demonstrators held it (in the hand frame); the miss at
    /// the grasp is reported as `physics.grasp_miss_m`.
    pub grasp_tolerance_m: f64,
    /// How each time step minimises H(t): `gauss-newton` (default: eq. 5 re-linearised until
    /// H(t) stops falling) or `single-step` (the paper's eq. 5 once, J at the previous posture).
    pub solver: crate::reproduce::StepSolver,
    /// Most Gauss-Newton iterations per time step (default 20).
    pub iterations: usize,
    /// The reproduction the named contexts' checks judge and the recording shows: `avoid`
    /// (default: the metric under the body's clearance) or `metric` (the paper's eq. 5 alone).
    /// Every method is run and reported either way.
    pub method: crate::reproduce::Method,
    /// The collision-aware method (`avoid`) constrains every arm-link / obstacle pair closer
    /// than this (m, default 0.02).
    pub margin_m: f64,
    /// ... and keeps each such pair at least this far apart (m, default 0.002; below
    /// `margin_m`).
    pub clearance_m: f64,
    /// The joint-angle weights the collision-aware method minimises with where the goal moved:
    /// `demonstrated` (default, the paper's W_theta(t)) or `transferred` (relaxed along the
    /// joint change that carries the hand path to the moved goal; docs/findings.md, "Reaching a moved
    /// goal").
    pub joint_weights: crate::reproduce::JointWeights,
}

impl Default for Reproduction {
    fn default() -> Self {
        let solver = crate::reproduce::SolverParams::default();
        Self {
            steps: 100,
            physics: true,
            grasp_tolerance_m: 0.02,
            solver: solver.solver,
            iterations: solver.max_iterations,
            method: crate::reproduce::Method::Avoid,
            margin_m: solver.clearance.margin_m,
            clearance_m: solver.clearance.clearance_m,
            joint_weights: solver.joint_weights,
        }
    }
}

impl Reproduction {
    /// The per-step solver these settings ask for.
    pub fn solver_params(&self) -> crate::reproduce::SolverParams {
        crate::reproduce::SolverParams {
            solver: self.solver,
            max_iterations: self.iterations,
            clearance: crate::reproduce::ClearanceParams {
                margin_m: self.margin_m,
                clearance_m: self.clearance_m,
            },
            joint_weights: self.joint_weights,
        }
    }
}

/// Pass/fail thresholds checked by `imitate run`; each is skipped when absent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Checks {
    /// Allowed range of BIC state counts [min, max] for both models.
    pub states: Option<[usize; 2]>,
    /// Smallest allowed ratio of the hand path's GMR covariance (mean trace of Sigma_x(t))
    /// over the first third of the task to the last third: the states read as phases, a loose
    /// approach and a tight end (paper Fig. 2 and 7).
    pub min_x_spread_ratio: Option<f64>,
    /// Largest allowed final object-to-goal distance of a demonstration (m).
    pub demo_final_error_m: Option<f64>,
    /// Largest allowed mean H of the metric reproduction at the demonstrated context.
    pub mean_cost_demonstrated: Option<f64>,
    /// Largest allowed |x'(T) - x_d(T)| of the judged reproduction (`[reproduction] method`) at
    /// the named contexts (m).
    pub final_error_m: Option<f64>,
    /// Largest allowed final error over the cost map (m).
    pub map_worst_final_error_m: Option<f64>,
    /// Require no collision in the metric reproductions at the named contexts.
    pub no_collision: Option<bool>,
    /// Largest allowed object-to-goal distance after the physics replay at the demonstrated
    /// context (m).
    pub physics_error_m: Option<f64>,
    /// Largest allowed object-to-goal distance after the physics replay at the other named
    /// contexts (m).
    pub context_physics_error_m: Option<f64>,
    /// Require the metric solution's mean H to be below both baselines' at every named context.
    pub metric_beats_baselines: Option<bool>,
    /// Require the collision-aware reproduction (`avoid`) to collide in no cell of the cost map.
    pub map_no_collision: Option<bool>,
    /// Smallest share of the cost map's reachable cells where the collision-aware reproduction
    /// ends within 10 mm of x_d(T) with no collision.
    pub map_solved_rate: Option<f64>,
    /// Smallest share of the physics subsample's reachable cells (`costmap.physics_cells`)
    /// where the collision-aware replay puts the object within `context_physics_error_m` of its
    /// goal (0.015 m when that is absent) with no obstacle moved.
    pub map_physics_rate: Option<f64>,
    /// Require recognition to accept the held-out demonstration and reject the other task's.
    pub recognition: Option<bool>,
    /// The modalities whose models decide recognition, all of them accepting (default both,
    /// `["theta", "x"]`).
    pub recognition_by: Option<Vec<Modality>>,
    /// The pass rate every check must reach over a seed sweep (`imitate sweep`; default 1: every
    /// seed passes).
    pub min_pass_rate: Option<f64>,
    /// Pass rates for checks by name over a seed sweep, overriding `min_pass_rate`; `*` in a
    /// name matches any run of characters (`"demos.*" = 1.0`); the longest matching name wins.
    pub min_pass_rates: std::collections::BTreeMap<String, f64>,
    /// Largest fraction of all demonstrations of a seed sweep that the teacher may redo.
    pub max_redo_rate: Option<f64>,
}

impl Checks {
    /// The modalities whose models decide recognition (`recognition_by`, default both).
    pub fn recognition_modalities(&self) -> Vec<Modality> {
        self.recognition_by
            .clone()
            .unwrap_or_else(|| Modality::ALL.to_vec())
    }

    /// The pass rate check `name` must reach over a seed sweep.
    pub fn required_rate(&self, name: &str) -> f64 {
        self.min_pass_rates
            .iter()
            .filter(|(pattern, _)| glob_match(pattern, name))
            .max_by_key(|(pattern, _)| (pattern.len(), !pattern.contains('*')))
            .map_or(self.min_pass_rate.unwrap_or(1.0), |(_, r)| *r)
    }
}

/// The text of a scenario or task file, or the error naming it.
pub(crate) fn read_text(path: &Path) -> Result<String, ScenarioError> {
    std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
        path: path.into(),
        source,
    })
}

/// A parser's message on one line (toml's span a few lines long).
pub fn one_line(message: &str) -> String {
    message
        .lines()
        .filter(|l| !l.trim().is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Whether `name` matches `pattern`, where `*` matches any run of characters (none included).
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !name.starts_with(first) || name.len() < first.len() + last.len() || !name.ends_with(last) {
        return false;
    }
    let mut rest = &name[first.len()..name.len() - last.len()];
    for part in &parts[1..parts.len() - 1] {
        match rest.find(part) {
            Some(i) => rest = &rest[i + part.len()..],
            None => return false,
        }
    }
    true
}

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name of the results folder (`results/<name>/`).
    pub name: String,
    /// The task: its file (relative to this file's folder), read into its description.
    pub task: TaskRef,
    /// The task whose demonstration recognition must reject (`recognition.other_task_accepted`),
    /// taught by a teacher of its own with this scenario's demonstrator.
    pub other_task: TaskRef,
    /// Seed of every random stream.
    #[serde(default)]
    pub seed: u64,
    /// The robot: its URDF, the arm's chain, where it stands and how the rest of it is posed
    /// ([`crate::robot::ArmSpec`]), in a file of its own or as a `[robot]` table.
    pub robot: RobotRef,
    /// Where the task (and the other task) stands in the world and at what scale: every point
    /// of a task file is placed by it, and every length of the task and every length this
    /// scenario gives (jitters, tolerances, margins, the named contexts' goals, the checks'
    /// distances) is at the task's scale and multiplied by it; the sensors' are not. A read
    /// scenario holds its tasks and lengths placed.
    #[serde(default)]
    pub placement: crate::task::Placement,
    /// Teacher settings.
    #[serde(default)]
    pub demonstrations: Demonstrations,
    /// Sensor settings.
    #[serde(default)]
    pub sensors: Sensors,
    /// Reproduction contexts.
    #[serde(default)]
    pub contexts: Vec<NamedContext>,
    /// Cost map settings.
    #[serde(default)]
    pub costmap: CostMapConfig,
    /// Learning settings.
    #[serde(default)]
    pub learning: Learning,
    /// Reproduction settings.
    #[serde(default)]
    pub reproduction: Reproduction,
    /// Thresholds.
    #[serde(default)]
    pub checks: Checks,
    /// Where the file was read from (not part of the TOML).
    #[serde(skip)]
    pub source: PathBuf,
}

impl Learning {
    /// The covariance floor of modality `m` (`min_std_theta`, `min_std_x`).
    pub fn min_std(&self, m: Modality) -> Option<f64> {
        match m {
            Modality::Theta => self.min_std_theta,
            Modality::X => self.min_std_x,
        }
    }
}

impl Scenario {
    /// The learning settings of modality `m`: the `[learning]` table, the scenario's seed, the
    /// learning core's defaults for the rest.
    pub fn learn_params(&self, m: Modality) -> LearnParams {
        let l = &self.learning;
        LearnParams {
            max_states: l.max_states,
            restarts: l.restarts,
            seed: self.seed,
            encoding: l.encoding,
            covariance: l.covariance,
            min_std: l.min_std(m).into_iter().collect(),
            recognition: l.recognition,
            ..LearnParams::default()
        }
    }

    /// Reads, parses and validates a scenario file.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        Self::from_str_at(&read_text(path)?, path)
    }

    /// Parses and validates scenario text; `path` names it in errors and anchors relative paths.
    pub fn from_str_at(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let mut s: Scenario = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: path.into(),
            message: one_line(&e.to_string()),
        })?;
        s.source = path.into();
        s.robot.resolve(path, text)?;
        s.task.resolve(path, text, "task")?;
        s.other_task.resolve(path, text, "other_task")?;
        s.validate(text)?;
        s.place();
        Ok(s)
    }

    /// Places both tasks and scales this scenario's task lengths by `[placement]` (once, as the
    /// file is read: a read scenario, as a sweep plan's manifest keeps it, is placed).
    fn place(&mut self) {
        let p = self.placement;
        if p.is_identity() {
            return;
        }
        for t in [&mut self.task, &mut self.other_task] {
            if let TaskRef::Inline(def) = t {
                **def = p.place(def);
            }
        }
        let goal_varies = self.task.def().context.vary == crate::task::Vary::Goal;
        let d = &mut self.demonstrations;
        if goal_varies {
            d.context_spread = d.context_spread.map(|v| p.length(v));
        }
        for v in [
            &mut d.approach_jitter_m,
            &mut d.grasp_jitter_m,
            &mut d.tremor_m,
            &mut d.success_error_m,
            &mut d.grasp_tolerance_m,
            &mut self.costmap.solved_m,
            &mut self.reproduction.grasp_tolerance_m,
            &mut self.reproduction.margin_m,
            &mut self.reproduction.clearance_m,
        ] {
            *v = p.length(*v);
        }
        let c = &mut self.checks;
        for v in [
            &mut c.demo_final_error_m,
            &mut c.final_error_m,
            &mut c.map_worst_final_error_m,
            &mut c.physics_error_m,
            &mut c.context_physics_error_m,
        ]
        .into_iter()
        .flatten()
        {
            *v = p.length(*v);
        }
        if goal_varies {
            for c in &mut self.contexts {
                for v in c.set.values_mut() {
                    *v = p.point2(*v);
                }
            }
        }
    }

    /// The scenario the other task is demonstrated in (recognition must reject that
    /// demonstration): this one with the two tasks swapped, the other task's own context spread
    /// and the robot's own grasp (this scenario's `context_spread` and `grasp_offset_m` are for
    /// its task), and a seed of its own ([`crate::seed::other_task`]).
    pub fn other_task_scenario(&self) -> Scenario {
        let mut other = self.clone();
        other.task = self.other_task.clone();
        other.other_task = self.task.clone();
        other.demonstrations.context_spread = None;
        other.demonstrations.grasp_offset_m = None;
        other.seed = crate::seed::other_task(self.seed);
        other
    }

    /// The task, with what the code derives from its description.
    pub fn task(&self) -> std::sync::Arc<crate::task::Task> {
        std::sync::Arc::new(crate::task::Task::new(self.task.def().clone()))
    }

    /// The other task (the one recognition must reject).
    pub fn other_task(&self) -> std::sync::Arc<crate::task::Task> {
        std::sync::Arc::new(crate::task::Task::new(self.other_task.def().clone()))
    }

    /// The spread of the context's coordinates between this scenario's demonstrations.
    pub fn context_spread(&self) -> f64 {
        self.demonstrations
            .context_spread
            .unwrap_or(self.task.def().context.spread)
    }

    /// The robot file, resolved against the scenario's folder.
    pub fn robot_path(&self) -> PathBuf {
        let urdf = &self.robot.spec().urdf;
        if urdf.is_absolute() {
            urdf.clone()
        } else {
            self.folder().join(urdf)
        }
    }

    /// The folder relative paths in the scenario are resolved against.
    pub fn folder(&self) -> &Path {
        self.source.parent().unwrap_or(Path::new("."))
    }

    /// The robot and its arm as `[robot]` describes them: an error names the scenario file,
    /// the field and its line.
    pub fn arm(&self) -> Result<crate::robot::Arm, ScenarioError> {
        use crate::robot::{Arm, ArmLoadError};
        let spec = self.robot.spec();
        // A robot file names its own fields; a `[robot]` table the scenario's.
        let (file, prefix) = if spec.source.as_os_str().is_empty() {
            (self.source.clone(), "robot.")
        } else {
            (spec.source.clone(), "")
        };
        let mut arm = Arm::load(spec, self.folder()).map_err(|e| {
            let (key, message) = match e {
                ArmLoadError::Robot(r) => ("urdf".to_string(), r.to_string()),
                ArmLoadError::Spec(s) => (s.field, s.message),
            };
            ScenarioError::Robot {
                line: line_of_robot(&file, prefix, &key),
                path: file,
                field: format!("{prefix}{key}"),
                message,
            }
        })?;
        if let Some(o) = self.demonstrations.grasp_offset_m {
            arm.grasp_offset_m = nalgebra::Vector3::from(o);
        }
        Ok(arm)
    }
}

/// The line of `key` in `file`: in its `[robot]` table when `prefix` is `robot.` (a scenario),
/// at its top level otherwise (an arm description file); 0 when not found.
fn line_of_robot(file: &Path, prefix: &str, key: &str) -> usize {
    let Ok(text) = std::fs::read_to_string(file) else {
        return 0;
    };
    let table = prefix.trim_end_matches('.');
    match key {
        // The joints' posture is a table of its own: a joint's line in it, or its header.
        k if k.starts_with("posture.") => {
            let sub = if table.is_empty() {
                "posture".to_string()
            } else {
                format!("{table}.posture")
            };
            match super::validate::line_of(&text, &sub, &k["posture.".len()..]) {
                0 => line_of_robot(file, prefix, "posture"),
                n => n,
            }
        }
        "posture" => {
            let header = if table.is_empty() {
                "[posture]".to_string()
            } else {
                format!("[{table}.posture]")
            };
            text.lines()
                .position(|l| l.trim() == header)
                .map_or(0, |i| i + 1)
        }
        _ => super::validate::line_of(&text, table, key),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The HOAP-2's arm description (robots/hoap2_right_arm.toml) as a scenario's `[robot]`
    /// table, to append to a scenario text without moving its lines.
    fn hoap2_table() -> String {
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/hoap2_right_arm.toml");
        let body = std::fs::read_to_string(file)
            .unwrap()
            .replace("urdf = \"hoap2.urdf\"", "urdf = \"../robots/hoap2.urdf\"")
            .replace("[posture]", "[robot.posture]");
        format!("\n[robot]\n{body}")
    }

    /// `text` read as a scenario beside the shipped ones (so that `tasks/chess.toml` is found),
    /// with the HOAP-2's arm appended unless it names a robot.
    fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        let text = if text.contains("robot") {
            text.to_string()
        } else {
            format!("{text}{}", hoap2_table())
        };
        Scenario::from_str_at(
            &text,
            Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/s.toml")),
        )
    }

    #[test]
    fn minimal_scenario_takes_defaults() {
        let s =
            parse("name = \"c\"\ntask = \"tasks/chess.toml\"\nother_task = \"tasks/sugar.toml\"\n")
                .unwrap();
        assert_eq!(s.demonstrations.count, 5);
        assert_eq!(s.demonstrations.samples, None);
        assert!(s.robot_path().ends_with("robots/hoap2.urdf"));
        assert!(s.robot_path().is_absolute());
        assert_eq!(s.task.def().name, "chess");
        assert_eq!(s.other_task.def().name, "sugar");
        assert_eq!(s.context_spread(), 0.025);
    }

    #[test]
    fn samples_is_the_sensors_own_unless_given_and_then_checked() {
        let base = "name = \"c\"\ntask = \"tasks/chess.toml\"\nother_task = \"tasks/sugar.toml\"\n[demonstrations]\n";
        let s = parse(&format!("{base}samples = 100\n")).unwrap();
        assert_eq!(s.demonstrations.samples, Some(100));
        let e = parse(&format!("{base}samples = 5\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("demonstrations.samples") && e.contains("between 10 and 10000"),
            "{e}"
        );
    }

    #[test]
    fn unknown_key_names_the_key_and_line() {
        let e = parse("name = \"c\"\ntask = \"tasks/chess.toml\"\nother_task = \"tasks/sugar.toml\"\n[demonstrations]\ncuont = 3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("cuont") && e.contains("line 5"), "{e}");
    }

    #[test]
    fn out_of_range_names_field_and_line() {
        let e = parse("name = \"c\"\ntask = \"tasks/chess.toml\"\nother_task = \"tasks/sugar.toml\"\n\n[demonstrations]\ncount = 1\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("demonstrations.count")
                && e.contains("line 6")
                && e.contains("between 2 and 100"),
            "{e}"
        );
    }

    #[test]
    fn the_collision_aware_settings_are_checked_with_field_and_line() {
        let base = "name = \"c\"\ntask = \"tasks/chess.toml\"\nother_task = \"tasks/sugar.toml\"\n[reproduction]\n";
        let s = parse(base).unwrap();
        assert_eq!(s.reproduction.method, crate::reproduce::Method::Avoid);
        assert_eq!(
            s.reproduction.solver_params().joint_weights,
            crate::reproduce::JointWeights::Demonstrated
        );
        let t = parse(&format!("{base}joint_weights = \"transferred\"\n")).unwrap();
        assert_eq!(
            t.reproduction.solver_params().joint_weights,
            crate::reproduce::JointWeights::Transferred
        );
        assert_eq!(
            s.reproduction.solver_params().clearance,
            crate::reproduce::ClearanceParams::default()
        );
        let head = "name = \"c\"\ntask = \"tasks/chess.toml\"\nother_task = \"tasks/sugar.toml\"\n";
        for (body, field, expected) in [
            (
                "[reproduction]\nmargin_m = -0.01",
                "reproduction.margin_m",
                "between 0 and 0.2",
            ),
            (
                "[reproduction]\nmargin_m = nan",
                "reproduction.margin_m",
                "between 0 and 0.2",
            ),
            (
                "[reproduction]\nmargin_m = inf",
                "reproduction.margin_m",
                "between 0 and 0.2",
            ),
            (
                "[reproduction]\nclearance_m = 0.05",
                "reproduction.clearance_m",
                "below `margin_m`",
            ),
            (
                "[reproduction]\nclearance_m = -1.0",
                "reproduction.clearance_m",
                "at least 0",
            ),
            (
                "[reproduction]\nmethod = \"hand\"",
                "reproduction.method",
                "\"avoid\" or \"metric\"",
            ),
            (
                "[reproduction]\nmethod = \"fast\"",
                "fast",
                "unknown variant",
            ),
            (
                "[reproduction]\njoint_weights = \"moved\"",
                "moved",
                "expected `demonstrated` or `transferred`",
            ),
            (
                "[costmap]\nphysics_cells = 1",
                "costmap.physics_cells",
                "0 (none)",
            ),
            ("[costmap]\ncells = 0", "costmap.cells", "between 2 and 201"),
            (
                "[checks]\nmap_physics_rate = 1.5",
                "checks.map_physics_rate",
                "between 0 and 1",
            ),
        ] {
            let e = parse(&format!("{head}{body}\n")).unwrap_err().to_string();
            assert!(
                e.contains(field) && e.contains("line 5") && e.contains(expected),
                "{body}: {e}"
            );
        }
    }

    #[test]
    fn recognition_settings_parse_and_bad_ones_name_field_and_line() {
        let head = "name = \"c\"\ntask = \"tasks/chess.toml\"\nother_task = \"tasks/sugar.toml\"\n";
        let s = parse(head).unwrap();
        assert_eq!(s.learning.recognition, crate::learn::Emissions::Fitted);
        assert_eq!(s.checks.recognition_modalities(), Modality::ALL.to_vec());
        let s = parse(&format!(
            "{head}[learning]\nrecognition = \"predictive\"\n[checks]\nrecognition_by = [\"x\"]\n"
        ))
        .unwrap();
        assert_eq!(s.learning.recognition, crate::learn::Emissions::Predictive);
        assert_eq!(
            s.learn_params(Modality::Theta).recognition,
            crate::learn::Emissions::Predictive
        );
        assert_eq!(s.checks.recognition_modalities(), vec![Modality::X]);
        for (body, field, expected) in [
            (
                "[checks]\nrecognition_by = []",
                "checks.recognition_by",
                "each once",
            ),
            (
                "[checks]\nrecognition_by = [\"x\", \"x\"]",
                "checks.recognition_by",
                "each once",
            ),
            ("[checks]\nrecognition_by = [\"y\"]", "y", "unknown variant"),
            (
                "[learning]\nrecognition = \"student\"",
                "student",
                "`fitted` or `predictive`",
            ),
        ] {
            let e = parse(&format!("{head}{body}\n")).unwrap_err().to_string();
            assert!(
                e.contains(field) && e.contains("line 5") && e.contains(expected),
                "{body}: {e}"
            );
        }
    }

    #[test]
    fn unknown_task_is_an_error() {
        let e = parse("name = \"c\"\ntask = \"juggle\"\nother_task = \"tasks/sugar.toml\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("juggle") && e.contains("line 2"), "{e}");
    }

    #[test]
    fn required_rates_by_pattern_longest_first() {
        let s = parse(
            "name = \"c\"\ntask = \"tasks/chess.toml\"\nother_task = \"tasks/sugar.toml\"\n[checks]\nmin_pass_rate = 0.95\n[checks.min_pass_rates]\n\"demos.*\" = 1.0\n\"*.final_error_m\" = 0.9\n\"left.final_error_m\" = 0.5\n",
        )
        .unwrap();
        let c = &s.checks;
        assert_eq!(c.required_rate("demos.worst_final_error_m"), 1.0);
        assert_eq!(c.required_rate("farther.final_error_m"), 0.9);
        assert_eq!(c.required_rate("left.final_error_m"), 0.5);
        assert_eq!(c.required_rate("left.collisions"), 0.95);
        assert_eq!(Checks::default().required_rate("anything"), 1.0);
        assert!(glob_match("a*b*c", "aXbYc") && glob_match("*", "") && !glob_match("a*b", "ba"));
        assert!(!glob_match("ab*ba", "aba"));
    }

    #[test]
    fn a_rate_outside_zero_one_names_the_field_and_line() {
        let e = parse(
            "name = \"c\"\ntask = \"tasks/chess.toml\"\nother_task = \"tasks/sugar.toml\"\n[checks]\n[checks.min_pass_rates]\n\"demos.*\" = 1.5\n",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("checks.min_pass_rates.\"demos.*\"") && e.contains("line 6"),
            "{e}"
        );
        let e = parse("name = \"c\"\ntask = \"tasks/chess.toml\"\nother_task = \"tasks/sugar.toml\"\n[checks]\nmin_pass_rate = -0.1\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("checks.min_pass_rate") && e.contains("line 5"),
            "{e}"
        );
    }

    #[test]
    fn context_must_match_task() {
        let e = parse(
            "name = \"c\"\ntask = \"tasks/sugar.toml\"\nother_task = \"tasks/chess.toml\"\n[[contexts]]\nname = \"x\"\ngoal = [0.1, 0.0]\n",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("contexts[0].goal") && e.contains("only `head`") && e.contains("line 5"),
            "{e}"
        );
    }
}
