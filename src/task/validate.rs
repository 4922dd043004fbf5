//! A task description's names and ranges, checked once it is parsed: every error names the
//! task file, the field, its line and what was expected. [`reach_report`] checks it against a
//! robot (links, joints, the arm's reach).

use super::schema::{
    GripAction, Guide, ObjectDef, PlaceFrame, PointDef, PointFrame, Role, ShapeKind, TaskDef, Vary,
};
use crate::robot::Arm;
use crate::scenario::ScenarioError;
use std::path::Path;

/// The text being checked, to name a field and its line.
struct Fields<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Fields<'_> {
    /// `field` (its line found as `key` in table `table`, the `index`-th of an array of tables)
    /// = `value` is wrong: `expected`.
    fn err(
        &self,
        table: &str,
        index: Option<usize>,
        key: &str,
        field: String,
        value: String,
        expected: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError::OutOfRange {
            path: self.path.into(),
            line: line_in(self.text, table, index, key),
            field,
            value,
            expected: expected.into(),
        }
    }

    fn object(
        &self,
        i: usize,
        key: &str,
        value: String,
        expected: impl Into<String>,
    ) -> ScenarioError {
        self.err(
            "objects",
            Some(i),
            key,
            format!("objects[{i}].{key}"),
            value,
            expected,
        )
    }

    fn phase(
        &self,
        i: usize,
        key: &str,
        value: String,
        expected: impl Into<String>,
    ) -> ScenarioError {
        self.err(
            "phases",
            Some(i),
            key,
            format!("phases[{i}].{key}"),
            value,
            expected,
        )
    }

    fn table(
        &self,
        table: &str,
        key: &str,
        value: String,
        expected: impl Into<String>,
    ) -> ScenarioError {
        let field = if table.is_empty() {
            key.to_string()
        } else {
            format!("{table}.{key}")
        };
        self.err(table, None, key, field, value, expected)
    }
}

/// The 1-based line of `key` in `[table]` (or in the `index`-th `[[table]]`; the header's line
/// when the key is absent there), or 0. Dotted tables (`[context.map]`) count as inside.
pub(crate) fn line_in(text: &str, table: &str, index: Option<usize>, key: &str) -> usize {
    let mut current: String;
    let mut seen = 0usize;
    let mut header = 0;
    let mut inside = table.is_empty();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with("[[") {
            current = l.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            inside = false;
            if current == table {
                if index == Some(seen) {
                    inside = true;
                    header = i + 1;
                }
                seen += 1;
            }
        } else if l.starts_with('[') {
            current = l.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            inside =
                index.is_none() && (current == table || current.starts_with(&format!("{table}.")));
            if inside && current == table {
                header = i + 1;
            }
        } else if inside
            && let Some((k, _)) = l.split_once('=')
            && k.trim() == key
        {
            return i + 1;
        }
    }
    header
}

fn positive(v: Option<f64>) -> bool {
    v.is_some_and(|v| v.is_finite() && v > 0.0)
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl TaskDef {
    /// Checks names, references and ranges, in file order.
    pub(super) fn validate(&self, text: &str) -> Result<(), ScenarioError> {
        let f = Fields {
            path: &self.source,
            text,
        };
        if self.name.is_empty() {
            return Err(f.table("", "name", "\"\"".into(), "a non-empty name"));
        }
        self.validate_objects(&f)?;
        self.validate_goal(&f)?;
        self.validate_context(&f)?;
        self.validate_teacher(&f)?;
        self.validate_grip(&f)?;
        self.validate_phases(&f)?;
        self.validate_display(&f)?;
        self.validate_replay(&f)
    }

    fn names(&self) -> String {
        self.objects
            .iter()
            .map(|o| format!("`{}`", o.name))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// `name` is an object of the given roles (any when `roles` is empty), or the error.
    fn refers(
        &self,
        name: &str,
        roles: &[Role],
        err: impl Fn(String) -> ScenarioError,
    ) -> Result<usize, ScenarioError> {
        match self.object_index(name) {
            None => Err(err(format!(
                "no object of this task is named `{name}` (it has {})",
                self.names()
            ))),
            Some(i) if !roles.is_empty() && !roles.contains(&self.objects[i].role) => {
                Err(err(format!(
                    "`{name}` is a {}, where a {} is expected",
                    crate::report::shown(&self.objects[i].role).trim_matches('"'),
                    roles
                        .iter()
                        .map(|r| format!("{r:?}").to_lowercase())
                        .collect::<Vec<_>>()
                        .join(" or ")
                )
                .to_lowercase()))
            }
            Some(i) => Ok(i),
        }
    }

    fn validate_objects(&self, f: &Fields) -> Result<(), ScenarioError> {
        if self.objects.is_empty() {
            return Err(f.table(
                "",
                "objects",
                "[]".into(),
                "at least the object the task moves",
            ));
        }
        for (i, o) in self.objects.iter().enumerate() {
            if o.name.is_empty() || o.name.contains(['/', ' ']) {
                return Err(f.object(
                    i,
                    "name",
                    crate::report::shown(&o.name),
                    "a name without spaces or slashes",
                ));
            }
            if let Some(j) = self.objects[..i].iter().position(|p| p.name == o.name) {
                return Err(f.object(
                    i,
                    "name",
                    crate::report::shown(&o.name),
                    format!("a name of its own (objects[{j}] has it already)"),
                ));
            }
            self.validate_shape(f, i, o)?;
            if !finite(&o.at) {
                return Err(f.object(i, "at", crate::report::shown(&o.at), "[x, y] in m"));
            }
            if !(o.friction.is_finite() && o.friction >= 0.0) {
                return Err(f.object(
                    i,
                    "friction",
                    o.friction.to_string(),
                    "a coefficient of at least 0",
                ));
            }
            if !(o.density_kg_m3.is_finite() && o.density_kg_m3 > 0.0) {
                return Err(f.object(
                    i,
                    "density_kg_m3",
                    o.density_kg_m3.to_string(),
                    "a positive density (kg/m^3)",
                ));
            }
            if let Some(s) = &o.on {
                let s_i = self.refers(s, &[Role::Fixture, Role::Obstacle, Role::Moved], |e| {
                    f.object(i, "on", format!("{s:?}"), e)
                })?;
                // Supports must not loop back to this object.
                let mut at = s_i;
                for _ in 0..self.objects.len() {
                    if at == i {
                        return Err(f.object(
                            i,
                            "on",
                            format!("{s:?}"),
                            "a support that does not stand on this object (the supports loop)",
                        ));
                    }
                    match self.objects[at]
                        .on
                        .as_ref()
                        .and_then(|n| self.object_index(n))
                    {
                        Some(next) => at = next,
                        None => break,
                    }
                }
                if o.top_m.is_some() {
                    return Err(f.object(
                        i,
                        "top_m",
                        "given".into(),
                        "either `on` or `top_m`, not both",
                    ));
                }
            }
            if let Some(t) = o.top_m
                && !(t.is_finite() && t > 0.0)
            {
                return Err(f.object(i, "top_m", t.to_string(), "a height above the floor (m)"));
            }
            if o.relative_to == PlaceFrame::Goal && self.goal.at.is_none() {
                return Err(f.object(
                    i,
                    "relative_to",
                    "\"goal\"".into(),
                    "a goal that is a point of the scene (`[goal] on` and `at`)",
                ));
            }
        }
        let moved: Vec<usize> = (0..self.objects.len())
            .filter(|&i| self.objects[i].role == Role::Moved)
            .collect();
        if moved.len() != 1 {
            let at = moved.get(1).copied().unwrap_or(0);
            return Err(f.object(
                at,
                "role",
                format!("{} objects with role \"moved\"", moved.len()),
                "exactly one object the task moves",
            ));
        }
        Ok(())
    }

    fn validate_shape(&self, f: &Fields, i: usize, o: &ObjectDef) -> Result<(), ScenarioError> {
        if o.role == Role::Marker {
            if o.shape.is_some() {
                return Err(f.object(
                    i,
                    "shape",
                    crate::report::shown(&o.shape),
                    "no shape for a marker (a point of a robot link)",
                ));
            }
            if o.link.is_none() {
                return Err(f.object(
                    i,
                    "link",
                    "absent".into(),
                    "the robot link a marker is the origin of",
                ));
            }
            return Ok(());
        }
        if o.link.is_some() {
            return Err(f.object(
                i,
                "link",
                crate::report::shown(&o.link),
                "`link` only for a marker",
            ));
        }
        let dims_ok = match o.shape {
            None => {
                return Err(f.object(
                    i,
                    "shape",
                    "absent".into(),
                    "\"box\", \"cylinder\" or \"sphere\"",
                ));
            }
            Some(ShapeKind::Box) => {
                let ok = o
                    .size
                    .is_some_and(|s| s.iter().all(|v| v.is_finite() && *v > 0.0));
                if !ok {
                    return Err(f.object(
                        i,
                        "size",
                        crate::report::shown(&o.size),
                        "a box's full sizes [x, y, z], each positive (m)",
                    ));
                }
                o.radius.is_none() && o.height.is_none()
            }
            Some(ShapeKind::Cylinder) => {
                if !positive(o.radius) || !positive(o.height) {
                    return Err(f.object(
                        i,
                        if positive(o.radius) {
                            "height"
                        } else {
                            "radius"
                        },
                        format!(
                            "radius {}, height {}",
                            crate::report::shown(&o.radius),
                            crate::report::shown(&o.height)
                        ),
                        "a cylinder's positive `radius` and `height` (m)",
                    ));
                }
                o.size.is_none()
            }
            Some(ShapeKind::Sphere) => {
                if !positive(o.radius) {
                    return Err(f.object(
                        i,
                        "radius",
                        crate::report::shown(&o.radius),
                        "a sphere's positive radius (m)",
                    ));
                }
                o.size.is_none() && o.height.is_none()
            }
        };
        if !dims_ok {
            return Err(f.object(
                i,
                "shape",
                crate::report::shown(&o.shape.expect("checked")),
                "only its own sizes: a box `size`, a cylinder `radius` and `height`, a sphere `radius`",
            ));
        }
        Ok(())
    }

    fn validate_goal(&self, f: &Fields) -> Result<(), ScenarioError> {
        let g = &self.goal;
        match (&g.on, g.at, &g.marker) {
            (Some(on), Some(at), None) => {
                self.refers(on, &[Role::Fixture, Role::Obstacle], |e| {
                    f.table("goal", "on", format!("{on:?}"), e)
                })?;
                if !finite(&at) {
                    return Err(f.table("goal", "at", format!("{at:?}"), "[x, y] in m"));
                }
                Ok(())
            }
            (None, None, Some(m)) => {
                self.refers(m, &[Role::Marker], |e| f.table("goal", "marker", format!("{m:?}"), e))?;
                Ok(())
            }
            _ => Err(f.table(
                "goal",
                if g.marker.is_some() { "marker" } else { "on" },
                format!("on {}, at {}, marker {}", crate::report::shown(&g.on), crate::report::shown(&g.at), crate::report::shown(&g.marker)),
                "either a point of the scene (`on` a support and `at` = [x, y]) or a robot link's marker (`marker`)",
            )),
        }
    }

    fn validate_context(&self, f: &Fields) -> Result<(), ScenarioError> {
        let c = &self.context;
        let err =
            |key: &str, value: String, expected: &str| f.table("context", key, value, expected);
        if c.name.is_empty() || c.name == "name" {
            return Err(err(
                "name",
                crate::report::shown(&c.name),
                "the key a scenario's contexts set (e.g. \"goal\")",
            ));
        }
        if !(c.spread.is_finite() && c.spread >= 0.0) {
            return Err(err(
                "spread",
                c.spread.to_string(),
                "a standard deviation of at least 0",
            ));
        }
        match c.vary {
            Vary::Goal => {
                if self.goal.at.is_none() {
                    return Err(err(
                        "vary",
                        "\"goal\"".into(),
                        "a goal that is a point of the scene to move (`[goal] on` and `at`)",
                    ));
                }
                if !c.joints.is_empty() || c.at.is_some() {
                    return Err(err(
                        "joints",
                        crate::report::shown(&c.joints),
                        "no `joints` or `at` when the goal is varied (its `at` is the goal's)",
                    ));
                }
                if c.map.range.is_none() && c.map.keep_on.is_none() {
                    return Err(f.table(
                        "context.map",
                        "keep_on",
                        "absent".into(),
                        "`range` or `keep_on` (a support the goal moves on)",
                    ));
                }
            }
            Vary::Joints => {
                if c.joints.len() != 2 || c.joints[0] == c.joints[1] {
                    return Err(err(
                        "joints",
                        crate::report::shown(&c.joints),
                        "two different joints' URDF names",
                    ));
                }
                if c.at.is_some_and(|a| !finite(&a)) {
                    return Err(err(
                        "at",
                        crate::report::shown(&c.at),
                        "the joints' values [a, b] (rad)",
                    ));
                }
                if c.map.keep_on.is_some() {
                    return Err(f.table("context.map", "keep_on", crate::report::shown(&c.map.keep_on), "no `keep_on` when joints are varied (the map spans their limits, or `range`)"));
                }
            }
        }
        if let Some(s) = &c.map.keep_on {
            self.refers(s, &[Role::Fixture], |e| {
                f.table("context.map", "keep_on", format!("{s:?}"), e)
            })?;
        }
        if let Some(r) = c.map.range
            && r.iter()
                .any(|[lo, hi]| !(lo.is_finite() && hi.is_finite() && lo < hi))
        {
            return Err(f.table(
                "context.map",
                "range",
                format!("{r:?}"),
                "[[lo, hi], [lo, hi]] with lo < hi",
            ));
        }
        if !(c.map.margin_m.is_finite() && c.map.margin_m >= 0.0) {
            return Err(f.table(
                "context.map",
                "margin_m",
                c.map.margin_m.to_string(),
                "a distance of at least 0",
            ));
        }
        Ok(())
    }

    fn validate_teacher(&self, f: &Fields) -> Result<(), ScenarioError> {
        let t = &self.teacher;
        if !finite(&t.start_min_m)
            || !finite(&t.start_max_m)
            || (0..3).any(|k| t.start_min_m[k] >= t.start_max_m[k])
        {
            return Err(f.table(
                "teacher",
                "start_max_m",
                crate::report::shown(&t.start_max_m),
                "finite corners (m), above `start_min_m` on every axis",
            ));
        }
        Ok(())
    }

    fn validate_grip(&self, f: &Fields) -> Result<(), ScenarioError> {
        let g = &self.grip;
        self.refers(&g.object, &[Role::Moved], |e| {
            f.table("grip", "object", crate::report::shown(&g.object), e)
        })?;
        for (key, v) in [("approach_offset_m", &g.approach_offset_m)] {
            if !finite(v) || v.iter().any(|x| x.abs() > 1.0) {
                return Err(f.table("grip", key, format!("{v:?}"), "[x, y, z] within 1 m (m)"));
            }
        }
        for (key, v) in [("jitter", g.jitter), ("approach_jitter", g.approach_jitter)] {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return Err(f.table("grip", key, v.to_string(), "a multiple of at least 0"));
            }
        }
        Ok(())
    }

    fn validate_point(
        &self,
        f: &Fields,
        i: usize,
        key: &str,
        p: &PointDef,
    ) -> Result<(), ScenarioError> {
        if let Some(o) = &p.object {
            if p.frame != PointFrame::Object {
                return Err(f.phase(
                    i,
                    key,
                    format!("object {o:?}"),
                    "`object` only with `frame = \"object\"`",
                ));
            }
            self.refers(o, &[Role::Moved, Role::Obstacle, Role::Fixture], |e| {
                f.phase(i, key, format!("object {o:?}"), e)
            })?;
        }
        if !finite(&p.offset) || !finite(&p.jitter_axes) {
            return Err(f.phase(
                i,
                key,
                crate::report::shown(&p.offset),
                "finite offsets (m) and jitter axes",
            ));
        }
        if let Some(j) = p.jitter
            && !(j.is_finite() && j >= 0.0)
        {
            return Err(f.phase(i, key, j.to_string(), "a jitter multiple of at least 0"));
        }
        Ok(())
    }

    fn validate_phases(&self, f: &Fields) -> Result<(), ScenarioError> {
        if self.phases.is_empty() {
            return Err(f.table("", "phases", "[]".into(), "at least one phase"));
        }
        let mut holding = false;
        let mut closed = false;
        for (i, p) in self.phases.iter().enumerate() {
            if !(p.duration_s.is_finite() && p.duration_s > 0.0 && p.duration_s <= 60.0) {
                return Err(f.phase(
                    i,
                    "duration_s",
                    p.duration_s.to_string(),
                    "between 0 and 60 s",
                ));
            }
            match (p.hold, &p.to) {
                (true, Some(_)) => {
                    return Err(f.phase(i, "to", "given".into(), "no `to` in a phase that holds"));
                }
                (false, None) => {
                    return Err(f.phase(
                        i,
                        "to",
                        "absent".into(),
                        "the point the path ends at (or `hold = true`)",
                    ));
                }
                (true, None) if i == 0 => {
                    return Err(f.phase(
                        i,
                        "hold",
                        "true".into(),
                        "a first phase that moves (there is nothing to hold yet)",
                    ));
                }
                _ => {}
            }
            if p.hold && p.from.is_some() {
                return Err(f.phase(i, "from", "given".into(), "no `from` in a phase that holds"));
            }
            for (key, pt) in [("from", &p.from), ("to", &p.to)] {
                if let Some(pt) = pt {
                    self.validate_point(f, i, key, pt)?;
                    if matches!(pt.frame, PointFrame::Grasp | PointFrame::PreGrasp)
                        && p.guide == Guide::Object
                    {
                        return Err(f.phase(
                            i,
                            key,
                            crate::report::shown(&pt.frame),
                            "the object's or the goal's frame for a path the object follows",
                        ));
                    }
                }
            }
            if let Some(d) = p.detour
                && !(d.is_finite() && d >= 0.0)
            {
                return Err(f.phase(i, "detour", d.to_string(), "a multiple of at least 0"));
            }
            if !finite(&p.raise_m) {
                return Err(f.phase(
                    i,
                    "raise_m",
                    crate::report::shown(&p.raise_m),
                    "[x, y, z] in m",
                ));
            }
            if p.at_start == Some(GripAction::Close) {
                if closed {
                    return Err(f.phase(
                        i,
                        "at_start",
                        "\"close\"".into(),
                        "one close in the script",
                    ));
                }
                if i == 0 {
                    return Err(f.phase(
                        i,
                        "at_start",
                        "\"close\"".into(),
                        "a close after the hand has moved to the object",
                    ));
                }
                holding = true;
                closed = true;
            }
            if p.at_end == Some(GripAction::Close) {
                return Err(f.phase(
                    i,
                    "at_end",
                    "\"close\"".into(),
                    "`close` at a phase's start (the phase then holds while it closes)",
                ));
            }
            if p.at_start == Some(GripAction::Open) {
                holding = false;
            }
            if p.guide == Guide::Object && !holding {
                return Err(f.phase(i, "guide", "\"object\"".into(), "\"hand\" while nothing is held (the object follows a path only between `close` and `open`)"));
            }
            if p.at_end == Some(GripAction::Open) {
                holding = false;
            }
        }
        if !closed {
            return Err(f.table(
                "",
                "phases",
                format!("{} phases", self.phases.len()),
                "a phase with `at_start = \"close\"` (the grasp)",
            ));
        }
        Ok(())
    }

    fn validate_display(&self, f: &Fields) -> Result<(), ScenarioError> {
        let d = &self.display;
        match (d.map_origin, d.map_axes) {
            (Some(o), Some(a)) if finite(&o) && a.iter().all(|v| finite(v)) => Ok(()),
            (None, None) if self.context.vary == Vary::Goal => Ok(()),
            _ => {
                let given = |v: Option<String>| v.unwrap_or_else(|| "not given".into());
                Err(f.table(
                    "display",
                    "map_origin",
                    format!(
                        "{}, map_axes {}",
                        given(d.map_origin.map(|o| crate::report::numbers(&o))),
                        given(d.map_axes.map(|a| {
                            let rows: Vec<String> =
                                a.iter().map(|r| crate::report::numbers(r)).collect();
                            format!("[{}]", rows.join(", "))
                        })),
                    ),
                    "both `map_origin` and `map_axes`, finite (needed when joints are varied)",
                ))
            }
        }
    }

    fn validate_replay(&self, f: &Fields) -> Result<(), ScenarioError> {
        let r = &self.replay;
        let [a, b] = r.grasp_window;
        if !(a.is_finite() && b.is_finite() && a <= 0.0 && b >= 0.0 && b - a <= 1.0) {
            return Err(f.table(
                "replay",
                "grasp_window",
                crate::report::numbers(&r.grasp_window),
                "[before, after] in normalised time around the demonstrations' grasp time: \
                 before <= 0 <= after, at most 1 apart",
            ));
        }
        if !(r.settle_s.is_finite() && (0.0..=10.0).contains(&r.settle_s)) {
            return Err(f.table(
                "replay",
                "settle_s",
                r.settle_s.to_string(),
                "a time between 0 and 10 s the scene settles before the outcome is measured",
            ));
        }
        Ok(())
    }
}

/// What [`reach_report`] found: how far the task's points are from the arm's first joint.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachReport {
    /// The chain's reach: the farthest its tip gets from the first controlled joint inside the
    /// joint limits (m; [`crate::robot::Chain::reach_within_limits`]).
    pub reach_m: f64,
    /// (what, distance from the first joint (m)) for the moved object's grasp point and the
    /// goal in the demonstrated layout.
    pub points: Vec<(String, f64)>,
}

/// Checks `task` against `robot` and its arm `chain`, in the demonstrated `layout`: every link
/// and joint it names exists, the context joints are off the chain, the postures have one
/// angle per arm joint, and the moved object's grasp point and the goal are within the arm's
/// reach (the error says by how much they are not). The task file is read again only to name
/// the line of an error (every teacher runs this check, once per seed of a sweep).
pub fn reach_report(
    task: &super::Task,
    arm: &Arm,
    layout: &crate::scene::SceneLayout,
) -> Result<ReachReport, ScenarioError> {
    let path = &task.def.source;
    let unlined = Fields { path, text: "" };
    reach_checks(task, arm, layout, &unlined).map_err(|e| {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        let f = Fields { path, text: &text };
        reach_checks(task, arm, layout, &f).err().unwrap_or(e)
    })
}

/// [`reach_report`]'s checks, their errors' lines found in `f`'s text.
fn reach_checks(
    task: &super::Task,
    arm: &Arm,
    layout: &crate::scene::SceneLayout,
    f: &Fields,
) -> Result<ReachReport, ScenarioError> {
    let (robot, chain) = (&arm.robot, &arm.chain);
    let def = &task.def;
    for (i, o) in def.objects.iter().enumerate() {
        if let Some(l) = &o.link
            && robot.link_index(l).is_err()
        {
            let links = robot.links.iter().map(|k| k.name.as_str());
            return Err(f.object(
                i,
                "link",
                format!("{l:?}"),
                format!(
                    "a link of the robot {} (nearest: {})",
                    robot.name,
                    crate::robot::nearest_names(l, links)
                ),
            ));
        }
    }
    if def.context.vary == Vary::Joints {
        for j in &def.context.joints {
            if robot.joint_index(j).is_err() {
                let joints = robot.joints.iter().map(|k| k.name.as_str());
                return Err(f.table(
                    "context",
                    "joints",
                    format!("{j:?}"),
                    format!(
                        "a joint of the robot {} (nearest: {})",
                        robot.name,
                        crate::robot::nearest_names(j, joints)
                    ),
                ));
            }
            if chain.names().iter().any(|n| n == j) {
                return Err(f.table(
                    "context",
                    "joints",
                    format!("{j:?}"),
                    "a joint off the arm's chain (the reproduction moves the chain's)",
                ));
            }
        }
    }
    // The first controlled joint's position, in the world, and the chain's reach from it.
    let (shoulder, reach_m) = chain.reach_within_limits();
    let shoulder = arm.to_world(&shoulder);
    let object = layout.object_center(task.moved) + arm.grasp_offset_m;
    let goal = layout.goal_marker(arm);
    let mut points = Vec::new();
    for (what, p, table, key) in [
        (
            format!("the grasp point on `{}`", task.moved_name()),
            object,
            "objects",
            "at",
        ),
        ("the goal".to_string(), goal, "goal", "at"),
    ] {
        let d = (p - shoulder).norm();
        if d > reach_m {
            let expected = format!(
                "{what} within the arm's reach: it is {d:.3} m from the first joint, {:.0} mm beyond the arm's {reach_m:.3} m",
                (d - reach_m) * 1000.0
            );
            return Err(if table == "objects" {
                let at = crate::report::shown(&def.objects[task.moved].at);
                f.object(task.moved, key, at, expected)
            } else {
                let at = crate::report::shown(&def.goal.at.unwrap_or([p.x, p.y]));
                f.table(table, key, at, expected)
            });
        }
        points.push((what, d));
    }
    Ok(ReachReport { reach_m, points })
}

/// Checks where `layout` puts the task's objects ([`crate::scene::SceneLayout::faults`]): no
/// two solids overlap and every object's centre is over its support. `context` names the
/// layout in the message (`None`: the demonstrated one). The error names the task file's
/// `objects[i].at` and its line.
pub fn layout_report(
    task: &super::Task,
    layout: &crate::scene::SceneLayout,
    context: Option<&str>,
) -> Result<(), ScenarioError> {
    use crate::scene::LayoutFault;
    let Some(fault) = layout.faults().into_iter().next() else {
        return Ok(());
    };
    let def = &task.def;
    let path = &def.source;
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let f = Fields { path, text: &text };
    let name = |i: usize| def.objects[i].name.as_str();
    let at = |i: usize| crate::report::numbers(&def.objects[i].at);
    let in_layout = match context {
        None => "in the demonstrated layout".to_string(),
        Some(c) => format!("at the named context `{c}`"),
    };
    Err(match fault {
        LayoutFault::Overlap { a, b, depth_m } => f.object(
            b,
            "at",
            at(b),
            format!(
                "a place clear of `{}`: `{}` overlaps it by {:.1} mm {in_layout}; move one of them apart",
                name(a),
                name(b),
                depth_m * 1000.0
            ),
        ),
        LayoutFault::OffSupport {
            object,
            support,
            beyond_m,
        } => f.object(
            object,
            "at",
            at(object),
            format!(
                "a place on `{}`: the centre of `{}` is {:.1} mm beyond its edge {in_layout}, and it would fall; move it onto `{}` or make `{}` larger",
                name(support),
                name(object),
                beyond_m * 1000.0,
                name(support),
                name(support)
            ),
        ),
    })
}
