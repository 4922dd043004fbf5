//! The scenario's ranges, checked table by table once it is parsed; every error names the
//! file, the field's path, its line and what was expected.

use super::ScenarioError;
use super::schema::{Checks, CostMapConfig, Demonstrations, Reproduction, Scenario, Sensors};
use crate::data::Modality;
use std::path::Path;

/// The scenario text being validated, to name a field and its line in an error.
struct Fields<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Fields<'_> {
    /// `table.key` (`key` at top level for an empty table) = `value` is out of range.
    fn err(&self, table: &str, key: &str, value: String, expected: &str) -> ScenarioError {
        ScenarioError::OutOfRange {
            path: self.path.into(),
            line: line_of(self.text, table, key),
            field: if table.is_empty() {
                key.to_string()
            } else {
                format!("{table}.{key}")
            },
            value,
            expected: expected.into(),
        }
    }
}

/// The 1-based line of `key` inside `[table]` (or at top level for an empty table), or 0.
pub(super) fn line_of(text: &str, table: &str, key: &str) -> usize {
    let mut current = String::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') {
            current = l.trim_matches(|c| c == '[' || c == ']').trim().to_string();
        } else if current == table
            && let Some((k, _)) = l.split_once('=')
            && k.trim() == key
        {
            return i + 1;
        }
    }
    0
}

impl Scenario {
    /// `[placement]`: a finite origin and a positive, finite scale.
    fn validate_placement(&self, f: &Fields) -> Result<(), ScenarioError> {
        let p = &self.placement;
        if !p.at_m.iter().all(|v| v.is_finite()) {
            return Err(f.err(
                "placement",
                "at_m",
                crate::report::numbers(&p.at_m),
                "three finite coordinates (m) of the task frame's origin in the world",
            ));
        }
        if !(p.scale.is_finite() && p.scale > 0.0) {
            return Err(f.err(
                "placement",
                "scale",
                p.scale.to_string(),
                "a positive factor every length of the task is multiplied by (1 keeps it as written)",
            ));
        }
        Ok(())
    }

    /// Checks every table's ranges, in file order; the first field out of range is the error.
    pub(super) fn validate(&self, text: &str) -> Result<(), ScenarioError> {
        let f = Fields {
            path: &self.source,
            text,
        };
        if self.name.is_empty() || self.name.contains(['/', '\\']) || self.name.starts_with('.') {
            return Err(f.err(
                "",
                "name",
                format!("{:?}", self.name),
                "a non-empty folder name without slashes",
            ));
        }
        self.validate_placement(&f)?;
        self.demonstrations.validate(&f)?;
        if let Some(v) = self.demonstrations.context_spread
            && !(v.is_finite() && (0.0..=1.0).contains(&v))
        {
            return Err(f.err(
                "demonstrations",
                "context_spread",
                v.to_string(),
                "a standard deviation between 0 and 1 (m or rad, as the task's context varies)",
            ));
        }
        self.sensors.validate(&f)?;
        self.validate_learning(&f)?;
        self.reproduction.validate(&f)?;
        self.checks.validate(&f)?;
        self.costmap.validate(&f)?;
        self.validate_contexts(&f)
    }

    /// The covariance floors (in rad and m: at most 1, though the learning core takes any) and
    /// the learning settings, by the learning core's own check.
    fn validate_learning(&self, f: &Fields) -> Result<(), ScenarioError> {
        for m in Modality::ALL {
            if let Some(v) = self.learning.min_std(m)
                && !(v.is_finite() && (0.0..=1.0).contains(&v))
            {
                return Err(f.err(
                    "learning",
                    &format!("min_std_{m}"),
                    v.to_string(),
                    "between 0 and 1",
                ));
            }
        }
        for m in Modality::ALL {
            if let Err(e) = self.learn_params(m).check() {
                return Err(f.err("learning", e.name, e.value, &e.expected));
            }
        }
        Ok(())
    }

    /// Each named context sets what its task varies, by the task's name for it, and nothing
    /// else; names are unique and not "demonstrated".
    fn validate_contexts(&self, f: &Fields) -> Result<(), ScenarioError> {
        let ctx = &self.task.def().context;
        for (i, c) in self.contexts.iter().enumerate() {
            let line = line_of_array(f.text, "contexts", i, "name");
            let fail = |field: String, value: String, expected: String| ScenarioError::OutOfRange {
                path: f.path.into(),
                line,
                field,
                value,
                expected,
            };
            if c.name.is_empty()
                || c.name == crate::reproduce::DEMONSTRATED
                || self.contexts[..i].iter().any(|o| o.name == c.name)
            {
                return Err(fail(
                    format!("contexts[{i}].name"),
                    format!("{:?}", c.name),
                    format!(
                        "a name of its own (not \"{}\", which is always added)",
                        crate::reproduce::DEMONSTRATED
                    ),
                ));
            }
            if let Some(k) = c.set.keys().find(|k| **k != ctx.name) {
                return Err(fail(
                    format!("contexts[{i}].{k}"),
                    format!("{:?}", c.set[k]),
                    format!(
                        "only `{}` = [{}, {}]: the task `{}` varies its {} and has no `{k}`",
                        ctx.name,
                        ctx.columns[0],
                        ctx.columns[1],
                        self.task.def().name,
                        ctx.name
                    ),
                ));
            }
            match c.set.get(&ctx.name) {
                None => {
                    return Err(fail(
                        format!("contexts[{i}]"),
                        c.name.clone(),
                        format!(
                            "`{} = [{}, {}]`, what the task `{}` varies",
                            ctx.name,
                            ctx.columns[0],
                            ctx.columns[1],
                            self.task.def().name
                        ),
                    ));
                }
                Some(v) if v.iter().any(|x| !x.is_finite()) => {
                    return Err(fail(
                        format!("contexts[{i}].{}", ctx.name),
                        format!("{v:?}"),
                        "two finite numbers".into(),
                    ));
                }
                Some(_) => {}
            }
        }
        Ok(())
    }
}

/// The 1-based line of `key` in the `index`-th `[[table]]`, or of its header, or 0.
fn line_of_array(text: &str, table: &str, index: usize, key: &str) -> usize {
    crate::task::line_in(text, table, Some(index), key)
}

impl Demonstrations {
    fn validate(&self, f: &Fields) -> Result<(), ScenarioError> {
        let err = |key: &str, value: String, expected: &str| {
            f.err("demonstrations", key, value, expected)
        };
        if !(2..=100).contains(&self.count) {
            return Err(err("count", self.count.to_string(), "between 2 and 100"));
        }
        if let Some(samples) = self.samples.filter(|t| !(10..=10_000).contains(t)) {
            return Err(err("samples", samples.to_string(), "between 10 and 10000"));
        }
        for (key, v, max) in [
            ("start_spread_rad", self.start_spread_rad, 1.0),
            ("posture_spread_rad", self.posture_spread_rad, 1.0),
            ("approach_jitter_m", self.approach_jitter_m, 0.1),
            ("grasp_jitter_m", self.grasp_jitter_m, 0.01),
            ("tremor_m", self.tremor_m, 0.01),
            ("duration_spread", self.duration_spread, 0.5),
            ("success_error_m", self.success_error_m, 0.1),
            ("grasp_tolerance_m", self.grasp_tolerance_m, 0.2),
        ] {
            if !(v >= 0.0 && v <= max) {
                return Err(err(key, v.to_string(), &format!("between 0 and {max}")));
            }
        }
        if let Some(o) = self.grasp_offset_m
            && !o
                .iter()
                .all(|v| v.is_finite() && v.abs() <= self.grasp_tolerance_m)
        {
            return Err(err(
                "grasp_offset_m",
                crate::report::numbers(&o),
                &format!(
                    "three offsets (m) of the hand point from the object's centre, each within \
                     the gripper's capture range `grasp_tolerance_m` = {}",
                    self.grasp_tolerance_m
                ),
            ));
        }
        if self.max_redos > 20 {
            return Err(err(
                "max_redos",
                self.max_redos.to_string(),
                "between 0 and 20",
            ));
        }
        Ok(())
    }
}

impl Sensors {
    fn validate(&self, f: &Fields) -> Result<(), ScenarioError> {
        let err = |key: &str, value: f64, expected: &str| {
            f.err("sensors", key, value.to_string(), expected)
        };
        let pulses = self.encoder_pulses_per_degree;
        if !(pulses > 0.0 && pulses.is_finite()) {
            return Err(err(
                "encoder_pulses_per_degree",
                pulses,
                "a positive number",
            ));
        }
        if !(self.rate_hz >= 1.0 && self.rate_hz <= 1000.0) {
            return Err(err(
                "rate_hz",
                self.rate_hz,
                "between 1 and 1000 (the encoders run at 1000 Hz)",
            ));
        }
        if !(self.vision_noise_m >= 0.0 && self.vision_noise_m <= 0.1) {
            return Err(err(
                "vision_noise_m",
                self.vision_noise_m,
                "between 0 and 0.1",
            ));
        }
        Ok(())
    }
}

impl Reproduction {
    fn validate(&self, f: &Fields) -> Result<(), ScenarioError> {
        let err =
            |key: &str, value: String, expected: &str| f.err("reproduction", key, value, expected);
        if !(2..=10_000).contains(&self.steps) {
            return Err(err("steps", self.steps.to_string(), "between 2 and 10000"));
        }
        if !(1..=1000).contains(&self.iterations) {
            return Err(err(
                "iterations",
                self.iterations.to_string(),
                "between 1 and 1000",
            ));
        }
        let g = self.grasp_tolerance_m;
        if !(g > 0.0 && g <= 0.1) {
            return Err(err("grasp_tolerance_m", g.to_string(), "between 0 and 0.1"));
        }
        if self.method.is_baseline() {
            return Err(err(
                "method",
                format!("\"{}\"", self.method.name()),
                "\"avoid\" or \"metric\" (the baselines are always run beside them)",
            ));
        }
        let m = self.margin_m;
        if !(m.is_finite() && m > 0.0 && m <= 0.2) {
            return Err(err(
                "margin_m",
                m.to_string(),
                "a distance between 0 and 0.2 m",
            ));
        }
        let c = self.clearance_m;
        if !(c.is_finite() && c >= 0.0 && c < m) {
            return Err(err(
                "clearance_m",
                c.to_string(),
                "a distance of at least 0, below `margin_m`",
            ));
        }
        Ok(())
    }
}

impl Checks {
    fn validate(&self, f: &Fields) -> Result<(), ScenarioError> {
        if let Some([lo, hi]) = self.states
            && (lo > hi || lo == 0)
        {
            return Err(f.err(
                "checks",
                "states",
                format!("[{lo}, {hi}]"),
                "[min, max] with 1 <= min <= max",
            ));
        }
        if let Some(r) = self
            .min_x_spread_ratio
            .filter(|r| !(r.is_finite() && *r > 0.0))
        {
            return Err(f.err(
                "checks",
                "min_x_spread_ratio",
                r.to_string(),
                "a positive number",
            ));
        }
        if let Some(by) = &self.recognition_by {
            let mut sorted = by.clone();
            sorted.sort();
            sorted.dedup();
            if by.is_empty() || sorted.len() != by.len() {
                return Err(f.err(
                    "checks",
                    "recognition_by",
                    format!("{by:?}"),
                    "one or both of \"theta\" and \"x\", each once",
                ));
            }
        }
        for (field, table, key, r) in self.rates() {
            if !(0.0..=1.0).contains(&r) {
                return Err(ScenarioError::OutOfRange {
                    path: f.path.into(),
                    line: line_of(f.text, table, &key),
                    field: format!("checks.{field}"),
                    value: r.to_string(),
                    expected: "a rate between 0 and 1".into(),
                });
            }
        }
        Ok(())
    }

    /// Every rate the table gives: (field under `checks`, table, key as written in the file,
    /// rate).
    fn rates(&self) -> impl Iterator<Item = (String, &'static str, String, f64)> + '_ {
        let one = |k: &str, r: Option<f64>| r.map(|r| (k.to_string(), "checks", k.to_string(), r));
        one("min_pass_rate", self.min_pass_rate)
            .into_iter()
            .chain(self.min_pass_rates.iter().map(|(k, r)| {
                (
                    format!("min_pass_rates.\"{k}\""),
                    "checks.min_pass_rates",
                    format!("\"{k}\""),
                    *r,
                )
            }))
            .chain(
                [
                    ("max_redo_rate", self.max_redo_rate),
                    ("map_solved_rate", self.map_solved_rate),
                    ("map_physics_rate", self.map_physics_rate),
                ]
                .into_iter()
                .filter_map(move |(k, r)| one(k, r)),
            )
    }
}

impl CostMapConfig {
    fn validate(&self, f: &Fields) -> Result<(), ScenarioError> {
        if self.physics_cells == 1 || self.physics_cells > 201 {
            return Err(f.err(
                "costmap",
                "physics_cells",
                self.physics_cells.to_string(),
                "0 (none) or between 2 and 201",
            ));
        }
        if !(2..=201).contains(&self.cells) {
            return Err(f.err(
                "costmap",
                "cells",
                self.cells.to_string(),
                "between 2 and 201",
            ));
        }
        if !(self.solved_m > 0.0 && self.solved_m <= 1.0) {
            return Err(f.err(
                "costmap",
                "solved_m",
                self.solved_m.to_string(),
                "a distance above 0 and at most 1 m",
            ));
        }
        Ok(())
    }
}
