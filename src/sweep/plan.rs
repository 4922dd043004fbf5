//! A sweep file (`sweep.toml`: base scenarios, seeds, fixed overrides and a grid of overrides by
//! dotted key) and the frozen plan made from it: `manifest.jsonl`, one fully resolved run a line,
//! each with an id that hashes what it runs and the program's version.
//!
//! Every override is applied to the base scenario's TOML and the result validated by the
//! scenario schema itself ([`Scenario::from_str_at`]) when the plan is made, so a bad key or
//! value is an error before anything runs.

use super::SeedRange;
use crate::scenario::{Scenario, ScenarioError};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The format tag of `plan.json`.
pub const PLAN_FORMAT: &str = "imitate-sweep-plan/1";

/// The program that makes and runs plans, by version and the git commit it was built from
/// (build.rs; none outside a git checkout); a plan made by another is refused, so that runs of
/// two builds are never merged as one sweep.
pub fn program_version() -> String {
    match env!("IMITATE_COMMIT") {
        "" => format!("imitate {}", env!("CARGO_PKG_VERSION")),
        commit => format!("imitate {} ({commit})", env!("CARGO_PKG_VERSION")),
    }
}

/// What is wrong with a sweep file or a plan folder: one line naming the file, the key or the
/// line, and what was expected.
#[derive(Debug, Error)]
pub enum PlanError {
    /// A file could not be read or written.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause (its message is part of this one's).
        error: std::io::Error,
    },
    /// The sweep file itself is malformed.
    #[error("{}: {message}", path.display())]
    SweepFile {
        /// The sweep file.
        path: PathBuf,
        /// What is wrong, with the line where known.
        message: String,
    },
    /// An override (or a combination of them) makes an invalid scenario.
    #[error("{0}")]
    Override(Box<OverrideError>),
    /// A base scenario is invalid as it stands.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The plan folder is not a plan of this program.
    #[error("{}: {message}", path.display())]
    Plan {
        /// The plan file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// An override that makes an invalid scenario: where it is and what the schema says.
#[derive(Debug, Error)]
#[error("{}: line {line}: `{key}` = {value}: {message} (applied to {})", path.display(), scenario.display())]
pub struct OverrideError {
    /// The sweep file.
    pub path: PathBuf,
    /// Line of the key in the sweep file (0 if not found).
    pub line: usize,
    /// The dotted key.
    pub key: String,
    /// The value, as TOML.
    pub value: String,
    /// The base scenario it was applied to.
    pub scenario: PathBuf,
    /// The scenario schema's verdict.
    pub message: String,
}

/// One base scenario of a sweep file and its seeds.
#[derive(Debug, Clone)]
pub struct BaseScenario {
    /// The scenario file (absolute).
    pub file: PathBuf,
    /// Its seeds.
    pub seeds: SeedRange,
    /// Its TOML, the robot made an absolute path (the plan is run from anywhere): what the
    /// overrides are applied to.
    pub table: toml::Table,
    /// `table` read by the scenario schema.
    pub scenario: Scenario,
}

impl BaseScenario {
    /// Reads `file` once: parsed by the schema first (so a broken base is reported as itself,
    /// with its own line numbers), then as the table the overrides apply to.
    fn read(file: PathBuf, seeds: SeedRange) -> Result<Self, PlanError> {
        let text = std::fs::read_to_string(&file).map_err(|error| PlanError::Io {
            path: file.clone(),
            error,
        })?;
        let own = Scenario::from_str_at(&text, &file)?;
        let mut table: toml::Table = toml::from_str(&text).map_err(|e| PlanError::SweepFile {
            path: file.clone(),
            message: e.to_string(),
        })?;
        // The robot's paths made absolute, so that the runs' manifests, elsewhere, find them:
        // an arm description file's path, or a `[robot]` table's URDF and package folders.
        let absolute = |p: &Path| {
            let p = own.folder().join(p);
            std::fs::canonicalize(&p)
                .or_else(|_| std::path::absolute(&p))
                .map_err(|error| PlanError::Io { path: p, error })
                .map(|p| toml::Value::String(p.to_string_lossy().into_owned()))
        };
        match table.get_mut("robot") {
            Some(v @ toml::Value::String(_)) => {
                let file = PathBuf::from(v.as_str().expect("a string"));
                *v = absolute(&file)?;
            }
            Some(toml::Value::Table(robot)) => {
                let spec = own.robot.spec();
                robot.insert("urdf".into(), absolute(&spec.urdf)?);
                if !spec.package_path.is_empty() {
                    let dirs = spec
                        .package_path
                        .iter()
                        .map(|p| absolute(p))
                        .collect::<Result<Vec<_>, _>>()?;
                    robot.insert("package_path".into(), toml::Value::Array(dirs));
                }
            }
            _ => {}
        }
        let scenario = Scenario::from_str_at(&toml::to_string(&table).expect("TOML"), &file)?;
        Ok(Self {
            file,
            seeds,
            table,
            scenario,
        })
    }
}

/// A parsed, validated sweep file.
#[derive(Debug, Clone)]
pub struct SweepFile {
    /// Where it was read from.
    pub path: PathBuf,
    /// Base scenarios, in file order.
    pub scenarios: Vec<BaseScenario>,
    /// Cost-map cells per axis of every run, overriding each scenario's `costmap.cells`.
    pub cells: Option<usize>,
    /// Overrides applied to every run (`[set]`), by dotted key.
    pub set: Vec<(String, toml::Value)>,
    /// The grid (`[grid]`): each dotted key with its values; runs take every combination.
    pub grid: Vec<(String, Vec<toml::Value>)>,
    text: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepToml {
    scenarios: Vec<toml::Value>,
    seeds: Option<toml::Value>,
    cells: Option<i64>,
    #[serde(default)]
    set: toml::Table,
    grid: Option<toml::Table>,
}

/// The sweep file's base scenarios (absolute, against `folder`) with their seeds (their own,
/// or the file's `seeds`); the message of the first that is wrong.
fn base_entries(
    raw: &SweepToml,
    folder: &Path,
    text: &str,
) -> Result<Vec<(PathBuf, SeedRange)>, String> {
    let line = |key: &str| line_of_key(text, key);
    let default_seeds = raw
        .seeds
        .as_ref()
        .map(seeds_from)
        .transpose()
        .map_err(|m| format!("line {}: `seeds` = {m}", line("seeds")))?;
    if raw.scenarios.is_empty() {
        return Err("`scenarios` is empty: list at least one scenario file".into());
    }
    let mut entries = Vec::new();
    for (i, v) in raw.scenarios.iter().enumerate() {
        let (file, seeds) = entry(v).map_err(|m| {
            format!(
                "line {}: `scenarios` entry {}: {m}",
                line("scenarios"),
                i + 1
            )
        })?;
        let seeds = match seeds {
            Some(v) => {
                seeds_from(v).map_err(|m| format!("`seeds` of scenario {}: {m}", file.display()))?
            }
            None => default_seeds.ok_or_else(|| {
                format!(
                    "no seeds for scenario {}: give `seeds = \"A..B\"` at the top or in its entry",
                    file.display()
                )
            })?,
        };
        entries.push((folder.join(&file), seeds));
    }
    Ok(entries)
}

/// The `[grid]` table's keys and value lists; an empty table is an error.
fn grid_of(g: &toml::Table, text: &str) -> Result<Vec<(String, Vec<toml::Value>)>, String> {
    if g.is_empty() {
        let at = text
            .lines()
            .position(|l| l.trim() == "[grid]")
            .map_or(0, |i| i + 1);
        return Err(format!(
            "line {at}: `[grid]` is empty: give at least one key with a list of values, or leave the table out"
        ));
    }
    grid_lists(g)
}

/// A `scenarios` entry: a file name, or `{ file = "...", seeds = "A..B" }`.
fn entry(v: &toml::Value) -> Result<(PathBuf, Option<&toml::Value>), String> {
    let expected = "expected a scenario file name or { file = \"x.toml\", seeds = \"A..B\" }";
    match v {
        toml::Value::String(f) => Ok((PathBuf::from(f), None)),
        toml::Value::Table(t) => {
            if let Some(k) = t.keys().find(|k| *k != "file" && *k != "seeds") {
                return Err(format!("unknown key `{k}` in {v}: {expected}"));
            }
            match t.get("file") {
                Some(toml::Value::String(f)) => Ok((PathBuf::from(f), t.get("seeds"))),
                _ => Err(format!("{v}: {expected}")),
            }
        }
        other => Err(format!("{other}: {expected}")),
    }
}

/// The 1-based line of the sweep file where `key` is given (quoted or bare, as a key or as the
/// last part of a table's key), or 0.
fn line_of_key(text: &str, key: &str) -> usize {
    let last = key.rsplit('.').next().unwrap_or(key);
    let starts = |l: &str, k: &str| {
        l.strip_prefix(k)
            .is_some_and(|rest| rest.trim_start().starts_with('='))
    };
    let hit = |l: &str| {
        starts(l, &format!("\"{key}\""))
            || starts(l, &format!("'{key}'"))
            || starts(l, key)
            || starts(l, last)
    };
    text.lines()
        .position(|l| hit(l.trim()))
        .map_or(0, |i| i + 1)
}

fn seeds_from(v: &toml::Value) -> Result<SeedRange, String> {
    let text = match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) if *i >= 0 => i.to_string(),
        other => {
            return Err(format!(
                "{other}: expected \"A..B\" (both included) or a seed"
            ));
        }
    };
    text.parse::<SeedRange>()
        .map_err(|e| e.to_string().replace("--seeds ", ""))
}

/// Leaves of a table by dotted key (a value that is not a table is a leaf).
fn flatten(prefix: &str, t: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in t {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(inner) => flatten(&key, inner, out),
            other => out.push((key, other.clone())),
        }
    }
}

/// A `[grid]` table's keys with their lists of values; a leaf that is not a non-empty list is
/// an error.
fn grid_lists(t: &toml::Table) -> Result<Vec<(String, Vec<toml::Value>)>, String> {
    let mut leaves = Vec::new();
    flatten("", t, &mut leaves);
    leaves
        .into_iter()
        .map(|(key, v)| match v {
            toml::Value::Array(values) if values.is_empty() => Err(format!(
                "grid `{key}` has no values: give a list of at least one"
            )),
            toml::Value::Array(values) => Ok((key, values)),
            other => Err(format!(
                "grid `{key}` = {other}: expected a list of values, e.g. [{other}]"
            )),
        })
        .collect()
}

/// Sets `key` (dotted; a part that is a number indexes an array) in `root` to `value`.
fn set_path(root: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err("an empty part in the dotted key".into());
    }
    let mut table = root;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        if last {
            table.insert((*part).to_string(), value);
            return Ok(());
        }
        let next = table
            .entry((*part).to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        table = match next {
            toml::Value::Table(t) => t,
            toml::Value::Array(a) => {
                let index: usize = parts[i + 1]
                    .parse()
                    .map_err(|_| format!("`{part}` is a list: the next part must be an index"))?;
                let n = a.len();
                let item = a.get_mut(index).ok_or_else(|| {
                    format!("`{part}` has {n} entries; index {index} is beyond it")
                })?;
                if i + 2 == parts.len() {
                    *item = value;
                    return Ok(());
                }
                match item {
                    toml::Value::Table(t) => {
                        // Skip the index part.
                        return set_path(t, &parts[i + 2..].join("."), value);
                    }
                    other => return Err(format!("`{part}.{index}` = {other} is not a table")),
                }
            }
            other => return Err(format!("`{part}` = {other} is not a table")),
        };
    }
    unreachable!("the loop returns at the last part")
}

/// One line of `manifest.jsonl`: a fully resolved run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedRun {
    /// Position in the plan, from 0.
    pub index: usize,
    /// A hash of what it runs (the resolved scenario, the cells) and the program's version.
    pub id: String,
    /// The base scenario file.
    pub scenario_file: PathBuf,
    /// The scenario's name.
    pub name: String,
    /// Its seed.
    pub seed: u64,
    /// Its seed range (the group's).
    pub seeds: String,
    /// Cost-map cells per axis, when the sweep file overrides them.
    pub cells: Option<usize>,
    /// The grid's values for this run, by dotted key.
    pub settings: BTreeMap<String, serde_json::Value>,
    /// The scenario as it runs (overrides applied, seed set, robot path absolute).
    pub scenario: Scenario,
}

impl PlannedRun {
    /// The group of runs that differ only in their seed: the scenario and the grid's values.
    pub fn group(&self) -> String {
        let mut g = self.name.clone();
        for (k, v) in &self.settings {
            let v = match v {
                serde_json::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            g.push_str(&format!(" {k}={v}"));
        }
        g
    }

    /// The scenario, ready to run (its source set to the base file, for relative paths).
    pub fn runnable(&self) -> Scenario {
        Scenario {
            source: self.scenario_file.clone(),
            ..self.scenario.clone()
        }
    }
}

/// The id of a run: the first 16 hex digits of SHA-256 over the program's version, the
/// resolved scenario's JSON and the cells.
pub fn run_id(scenario: &Scenario, cells: Option<usize>) -> String {
    let mut h = Sha256::new();
    h.update(program_version().as_bytes());
    h.update(b"\n");
    h.update(
        serde_json::to_string(scenario)
            .expect("a scenario serialises")
            .as_bytes(),
    );
    h.update(b"\n");
    h.update(format!("{cells:?}").as_bytes());
    h.finalize()
        .iter()
        .take(8)
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// `plan.json`: what the plan was made from, by which program.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanInfo {
    /// [`PLAN_FORMAT`].
    pub format: String,
    /// [`program_version`] of the program that made it.
    pub program: String,
    /// The sweep file.
    pub sweep_file: PathBuf,
    /// Runs in the manifest.
    pub runs: usize,
    /// The grid's keys, in file order.
    pub grid: Vec<String>,
}

impl SweepFile {
    /// Reads and validates a sweep file: its own keys, its seeds, and every override and grid
    /// combination applied to every base scenario.
    pub fn from_file(path: &Path) -> Result<Self, PlanError> {
        let text = std::fs::read_to_string(path).map_err(|error| PlanError::Io {
            path: path.into(),
            error,
        })?;
        let bad = |message: String| PlanError::SweepFile {
            path: path.into(),
            message,
        };
        let raw: SweepToml = toml::from_str(&text).map_err(|e| {
            bad(e
                .to_string()
                .lines()
                .filter(|l| !l.trim().is_empty())
                .collect::<Vec<_>>()
                .join(" "))
        })?;
        let folder =
            std::path::absolute(path.parent().unwrap_or(Path::new("."))).map_err(|error| {
                PlanError::Io {
                    path: path.into(),
                    error,
                }
            })?;
        let line = |key: &str| line_of_key(&text, key);
        let entries = base_entries(&raw, &folder, &text).map_err(bad)?;
        let cells = match raw.cells {
            None => None,
            Some(n) if (2..=201).contains(&n) => Some(n as usize),
            Some(n) => {
                return Err(bad(format!(
                    "line {}: `cells` = {n}: between 2 and 201",
                    line("cells")
                )));
            }
        };
        let mut set = Vec::new();
        flatten("", &raw.set, &mut set);
        let grid = match &raw.grid {
            Some(g) => grid_of(g, &text).map_err(bad)?,
            None => Vec::new(),
        };
        for k in set
            .iter()
            .map(|(k, _)| k)
            .chain(grid.iter().map(|(k, _)| k))
        {
            if k == "seed" {
                return Err(bad(format!(
                    "line {}: `seed` cannot be overridden: the seeds are the sweep's own `seeds`",
                    line(k)
                )));
            }
        }
        let scenarios = entries
            .into_iter()
            .map(|(file, seeds)| BaseScenario::read(file, seeds))
            .collect::<Result<_, _>>()?;
        let file = Self {
            path: path.into(),
            scenarios,
            cells,
            set,
            grid,
            text,
        };
        file.validate()?;
        Ok(file)
    }

    /// Every override alone, then every combination, on every base scenario.
    fn validate(&self) -> Result<(), PlanError> {
        for base in &self.scenarios {
            for (key, value) in self.set.iter().cloned().chain(
                self.grid
                    .iter()
                    .flat_map(|(k, vs)| vs.iter().map(move |v| (k.clone(), v.clone()))),
            ) {
                self.resolve(&base.file, &base.table, &[(key, value)])?;
            }
        }
        Ok(())
    }

    /// `base` with the overrides applied, validated by the scenario schema.
    fn resolve(
        &self,
        file: &Path,
        base: &toml::Table,
        overrides: &[(String, toml::Value)],
    ) -> Result<Scenario, PlanError> {
        let mut table = base.clone();
        let fail = |key: &str, value: &toml::Value, message: String| {
            PlanError::Override(Box::new(OverrideError {
                path: self.path.clone(),
                line: line_of_key(&self.text, key),
                key: key.into(),
                value: value.to_string(),
                scenario: file.into(),
                message,
            }))
        };
        for (key, value) in overrides {
            set_path(&mut table, key, value.clone()).map_err(|m| fail(key, value, m))?;
        }
        let text = toml::to_string(&table).expect("a TOML table serialises");
        let scenario = Scenario::from_str_at(&text, file).map_err(|e| {
            let (key, value) = overrides
                .last()
                .expect("validated with at least one override");
            let message = match &e {
                ScenarioError::OutOfRange {
                    field, expected, ..
                } if field == key => expected.clone(),
                ScenarioError::OutOfRange {
                    field,
                    value,
                    expected,
                    ..
                } => format!("makes `{field}` = {value}: {expected}"),
                // toml's message quotes the generated text; its last part is the verdict.
                ScenarioError::Parse { message, .. } => message
                    .rsplit_once('^')
                    .map_or(message.as_str(), |(_, m)| m)
                    .trim()
                    .to_string(),
                ScenarioError::Io { .. } | ScenarioError::Robot { .. } => e.to_string(),
            };
            fail(key, value, message)
        })?;
        if overrides.iter().any(|(k, _)| k == "robot.urdf") && !scenario.robot_path().is_file() {
            let (key, value) = overrides
                .iter()
                .find(|(k, _)| k == "robot.urdf")
                .expect("found");
            return Err(fail(key, value, "no such robot file".into()));
        }
        Ok(scenario)
    }

    /// Every run of the sweep: base scenarios in file order, then the grid's combinations (the
    /// last key varying fastest), then the seeds.
    pub fn plan(&self) -> Result<Vec<PlannedRun>, PlanError> {
        let combos = self.combinations();
        let mut runs = Vec::new();
        let mut seen: BTreeMap<String, usize> = BTreeMap::new();
        for base in &self.scenarios {
            let robot = base.scenario.robot_path();
            if !robot.is_file() {
                return Err(PlanError::SweepFile {
                    path: base.file.clone(),
                    message: format!("the robot file {} does not exist", robot.display()),
                });
            }
            for combo in &combos {
                let overrides: Vec<(String, toml::Value)> = self
                    .set
                    .iter()
                    .cloned()
                    .chain(combo.iter().cloned())
                    .collect();
                let scenario = if overrides.is_empty() {
                    base.scenario.clone()
                } else {
                    self.resolve(&base.file, &base.table, &overrides)?
                };
                let settings: BTreeMap<String, serde_json::Value> = combo
                    .iter()
                    .map(|(k, v)| {
                        (
                            k.clone(),
                            serde_json::to_value(v).expect("TOML values are JSON"),
                        )
                    })
                    .collect();
                for seed in base.seeds.iter() {
                    let scenario = Scenario {
                        seed,
                        source: PathBuf::new(),
                        ..scenario.clone()
                    };
                    let id = run_id(&scenario, self.cells);
                    let index = runs.len();
                    if let Some(first) = seen.insert(id.clone(), index) {
                        return Err(PlanError::SweepFile {
                            path: self.path.clone(),
                            message: format!(
                                "runs {first} and {index} are the same run ({} seed {seed}{}): a grid key lists a value twice?",
                                base.file.display(),
                                settings
                                    .iter()
                                    .map(|(k, v)| format!(", {k} = {v}"))
                                    .collect::<String>()
                            ),
                        });
                    }
                    runs.push(PlannedRun {
                        index,
                        id,
                        scenario_file: base.file.clone(),
                        name: scenario.name.clone(),
                        seed,
                        seeds: base.seeds.to_string(),
                        cells: self.cells,
                        settings: settings.clone(),
                        scenario,
                    });
                }
            }
        }
        Ok(runs)
    }

    /// The grid's combinations, the last key varying fastest; one empty combination without
    /// a grid.
    fn combinations(&self) -> Vec<Vec<(String, toml::Value)>> {
        let mut combos: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
        for (key, values) in &self.grid {
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    values.iter().map(move |v| {
                        let mut c = c.clone();
                        c.push((key.clone(), v.clone()));
                        c
                    })
                })
                .collect();
        }
        combos
    }
}

/// A plan folder read back: its info and its runs, checked against this program.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The folder.
    pub dir: PathBuf,
    /// `plan.json`.
    pub info: PlanInfo,
    /// `manifest.jsonl`, in index order.
    pub runs: Vec<PlannedRun>,
}

impl Plan {
    /// Writes `dir/plan.json` and `dir/manifest.jsonl` (each whole, through a temporary file);
    /// a run folder `dir/runs/` already there is kept, so a re-plan with the same inputs
    /// resumes.
    pub fn write(dir: &Path, file: &SweepFile, runs: &[PlannedRun]) -> Result<Self, PlanError> {
        let io = |path: PathBuf| move |error| PlanError::Io { path, error };
        std::fs::create_dir_all(dir).map_err(io(dir.into()))?;
        let info = PlanInfo {
            format: PLAN_FORMAT.into(),
            program: program_version(),
            sweep_file: std::path::absolute(&file.path).unwrap_or(file.path.clone()),
            runs: runs.len(),
            grid: file.grid.iter().map(|(k, _)| k.clone()).collect(),
        };
        let mut manifest = String::new();
        for r in runs {
            manifest.push_str(&serde_json::to_string(r).expect("a run serialises"));
            manifest.push('\n');
        }
        let path = dir.join("manifest.jsonl");
        crate::atomic::write_atomic(&path, manifest.as_bytes()).map_err(io(path))?;
        let path = dir.join("plan.json");
        let json = serde_json::to_string_pretty(&info).expect("serialises") + "\n";
        crate::atomic::write_atomic(&path, json.as_bytes()).map_err(io(path))?;
        Ok(Self {
            dir: dir.into(),
            info,
            runs: runs.to_vec(),
        })
    }

    /// Reads a plan folder; refuses one made by another program version, and a manifest line
    /// whose id does not match what it runs.
    pub fn load(dir: &Path) -> Result<Self, PlanError> {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read_to_string(&path).map_err(|error| PlanError::Io { path, error })
        };
        let info_path = dir.join("plan.json");
        let bad = |path: &Path, message: String| PlanError::Plan {
            path: path.into(),
            message,
        };
        let info: PlanInfo = serde_json::from_str(&read("plan.json")?)
            .map_err(|e| bad(&info_path, format!("not a sweep plan: {e}")))?;
        if info.format != PLAN_FORMAT {
            return Err(bad(
                &info_path,
                format!(
                    "format {:?}; this program reads {PLAN_FORMAT:?}",
                    info.format
                ),
            ));
        }
        if info.program != program_version() {
            return Err(bad(
                &info_path,
                format!(
                    "planned by {}, this is {}: make the plan again with this program (`imitate sweep plan`)",
                    info.program,
                    program_version()
                ),
            ));
        }
        let manifest_path = dir.join("manifest.jsonl");
        let mut runs = Vec::new();
        for (i, line) in read("manifest.jsonl")?.lines().enumerate() {
            let at = |m: String| bad(&manifest_path, format!("line {}: {m}", i + 1));
            let run: PlannedRun =
                serde_json::from_str(line).map_err(|e| at(format!("not a planned run: {e}")))?;
            if run.index != i {
                return Err(at(format!("index {} where {i} was expected", run.index)));
            }
            if run.id != run_id(&run.scenario, run.cells) {
                return Err(at(format!(
                    "run {} does not match its id {} (edited by hand?): make the plan again",
                    run.index, run.id
                )));
            }
            runs.push(run);
        }
        if runs.len() != info.runs {
            return Err(bad(
                &manifest_path,
                format!("{} runs where plan.json says {}", runs.len(), info.runs),
            ));
        }
        Ok(Self {
            dir: dir.into(),
            info,
            runs,
        })
    }

    /// The folder of run `id`'s result.
    pub fn run_dir(&self, id: &str) -> PathBuf {
        self.dir.join("runs").join(id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dotted_keys_set_tables_and_list_entries() {
        let mut t: toml::Table =
            toml::from_str("a = 1\n[b]\nc = 2\n[[d]]\ne = 3\n[[d]]\ne = 4\n").unwrap();
        set_path(&mut t, "b.c", toml::Value::Integer(5)).unwrap();
        set_path(&mut t, "x.y", toml::Value::Integer(6)).unwrap();
        set_path(&mut t, "d.1.e", toml::Value::Integer(7)).unwrap();
        assert_eq!(t["b"]["c"].as_integer(), Some(5));
        assert_eq!(t["x"]["y"].as_integer(), Some(6));
        assert_eq!(t["d"][1]["e"].as_integer(), Some(7));
        assert_eq!(t["d"][0]["e"].as_integer(), Some(3));
        assert!(
            set_path(&mut t, "d.5.e", toml::Value::Integer(1))
                .unwrap_err()
                .contains("beyond")
        );
        assert!(
            set_path(&mut t, "a.b", toml::Value::Integer(1))
                .unwrap_err()
                .contains("not a table")
        );
        assert!(set_path(&mut t, "b..c", toml::Value::Integer(1)).is_err());
    }

    #[test]
    fn keys_are_found_on_their_line() {
        let text = "seeds = \"1..4\"\n[grid]\n\"learning.covariance\" = [\"linear\"]\n[grid.demonstrations]\nsamples = [55]\n";
        assert_eq!(line_of_key(text, "seeds"), 1);
        assert_eq!(line_of_key(text, "learning.covariance"), 3);
        assert_eq!(line_of_key(text, "demonstrations.samples"), 5);
        assert_eq!(line_of_key(text, "nothing.here"), 0);
    }
}
