//! Tasks as data: the scene's objects and their roles, the goal frame, what a context varies,
//! the teacher's script and the outcome, read from a task file (`scenarios/tasks/*.toml`;
//! docs/tasks.md) and checked before anything runs. The teacher, the scene builder, the
//! outcome, the cost map and the recording read a [`Task`]; none knows a task by name.

mod placement;
mod schema;
mod validate;

pub use placement::Placement;
pub use schema::{
    ContextDef, DisplayDef, Distance, GoalDef, GripAction, GripDef, Guide, MapDef, ObjectDef,
    OutcomeDef, PhaseDef, PlaceFrame, Plane, PointDef, PointFrame, Role, ShapeKind, TaskDef,
    TeacherDef, Vary,
};
pub(crate) use validate::line_in;
pub use validate::{ReachReport, layout_report, reach_report};

use crate::scenario::ScenarioError;
use std::path::Path;

/// A checked task description with what the code derives from it once: which object is moved,
/// which are obstacles, each object's resting height.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// The description as written.
    pub def: TaskDef,
    /// Index of the moved object in `def.objects`.
    pub moved: usize,
    /// Indices of the obstacles.
    pub obstacles: Vec<usize>,
    /// Each object's centre height when at rest (m; a marker's: 0).
    pub center_z: Vec<f64>,
    /// Each object's top height when at rest (m).
    pub top_z: Vec<f64>,
    /// The goal's support (`goal.on`), if the goal is a point of the scene.
    pub goal_support: Option<usize>,
    /// The goal's marker (`goal.marker`), if the goal is a point of a robot link.
    pub goal_marker: Option<usize>,
}

impl TaskDef {
    /// Reads, parses and checks a task file; errors name the file, the field and its line.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        Self::from_str_at(&crate::scenario::read_text(path)?, path)
    }

    /// Parses and checks task text; `path` names it in errors.
    pub fn from_str_at(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let mut t: TaskDef = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: path.into(),
            message: crate::scenario::one_line(&e.to_string()),
        })?;
        t.source = path.into();
        t.validate(text)?;
        Ok(t)
    }

    /// The index of the object named `name`.
    pub fn object_index(&self, name: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.name == name)
    }
}

impl Task {
    /// Derives the indices and resting heights of a checked description.
    pub fn new(def: TaskDef) -> Self {
        let n = def.objects.len();
        let find = |name: &Option<String>| name.as_ref().and_then(|s| def.object_index(s));
        let moved = def
            .objects
            .iter()
            .position(|o| o.role == Role::Moved)
            .expect("a checked task has a moved object");
        let obstacles = (0..n)
            .filter(|&i| def.objects[i].role == Role::Obstacle)
            .collect();
        // Heights from the supports down: an object's bottom is its support's top (checked
        // acyclic), a fixture's top may be given, else it stands on the floor.
        let mut top_z = vec![f64::NAN; n];
        let mut center_z = vec![f64::NAN; n];
        fn settle(def: &TaskDef, i: usize, top: &mut [f64], center: &mut [f64]) {
            if !top[i].is_nan() {
                return;
            }
            let o = &def.objects[i];
            let h = o.height_m();
            if !o.is_solid() {
                top[i] = 0.0;
                center[i] = 0.0;
                return;
            }
            match (&o.on, o.top_m) {
                (Some(s), _) => {
                    let s = def.object_index(s).expect("a checked support");
                    settle(def, s, top, center);
                    center[i] = top[s] + h / 2.0;
                    top[i] = top[s] + h;
                }
                (None, Some(t)) => {
                    center[i] = t - h / 2.0;
                    top[i] = t;
                }
                (None, None) => {
                    center[i] = h / 2.0;
                    top[i] = h;
                }
            }
        }
        for i in 0..n {
            settle(&def, i, &mut top_z, &mut center_z);
        }
        Self {
            moved,
            obstacles,
            center_z,
            top_z,
            goal_support: find(&def.goal.on),
            goal_marker: find(&def.goal.marker),
            def,
        }
    }

    /// The task's name.
    pub fn name(&self) -> &str {
        &self.def.name
    }

    /// The moved object's name.
    pub fn moved_name(&self) -> &str {
        &self.def.objects[self.moved].name
    }

    /// Whether the scene has obstacles the arm must leave in place.
    pub fn has_obstacles(&self) -> bool {
        !self.obstacles.is_empty()
    }

    /// Whether object `i` is an obstacle.
    pub fn is_obstacle(&self, i: usize) -> bool {
        self.def.objects[i].role == Role::Obstacle
    }

    /// Whether the script opens the gripper at some point: a replay then releases the object
    /// at the end of its trajectory, as the demonstrator did.
    pub fn releases(&self) -> bool {
        self.def
            .phases
            .iter()
            .any(|p| p.at_start == Some(GripAction::Open) || p.at_end == Some(GripAction::Open))
    }

    /// The cost map's two coordinates as CSV column names.
    pub fn map_columns(&self) -> [&str; 2] {
        let c = &self.def.context.columns;
        [c[0].as_str(), c[1].as_str()]
    }

    /// The cost map's two coordinates as axis labels.
    pub fn map_axis_labels(&self) -> [&str; 2] {
        let c = &self.def.context.labels;
        [c[0].as_str(), c[1].as_str()]
    }

    /// The cost map figure's title.
    pub fn map_title(&self) -> &str {
        &self.def.display.map_title
    }

    /// The plane example hand paths are drawn in.
    pub fn path_plane(&self) -> Plane {
        self.def.display.path_plane
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{SceneLayout, scene_shapes};
    use std::sync::Arc;

    const TASKS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/tasks");

    fn shipped(name: &str) -> (String, std::path::PathBuf) {
        let path = Path::new(TASKS).join(format!("{name}.toml"));
        (std::fs::read_to_string(&path).unwrap(), path)
    }

    #[test]
    fn shipped_tasks_read_with_their_heights_from_the_supports() {
        let (text, path) = shipped("chess");
        let t = Task::new(TaskDef::from_str_at(&text, &path).unwrap());
        let i = |n: &str| t.def.object_index(n).unwrap();
        assert_eq!(t.moved, i("queen"));
        assert_eq!(t.obstacles, vec![i("knight"), i("bishop")]);
        // The board stands on the table (top 0.28 m), the queen on the board.
        assert_eq!(t.top_z[i("board")], 0.28 + 0.005);
        assert_eq!(t.center_z[i("queen")], 0.28 + 0.005 + 0.04 / 2.0);
        assert_eq!(t.center_z[i("table")], 0.28 - 0.02 / 2.0);
        assert!(t.releases() && t.has_obstacles());
        let layout = SceneLayout::demonstrated(Arc::new(t.clone()));
        // The queen two squares nearer the robot than the goal, the board's centre half a
        // square beyond and to the left of it.
        assert_eq!(layout.xy[i("queen")], [0.171 - 0.05, -0.10]);
        assert_eq!(layout.xy[i("board")], [0.171 + 0.0125, -0.10 + 0.0125]);
        // A context moves the goal and the pieces, not the board.
        let moved = layout.with_goal([0.196, -0.10]);
        assert!((moved.xy[i("queen")][0] - 0.146).abs() < 1e-15);
        assert_eq!(moved.xy[i("board")], layout.xy[i("board")]);
        // A demonstration's placement moves the board too.
        let anew = layout.with_goal_set_anew([0.196, -0.10]);
        assert!((anew.xy[i("board")][0] - 0.2085).abs() < 1e-15);
        let names: Vec<String> = scene_shapes(&layout).into_iter().map(|s| s.0).collect();
        assert_eq!(names, ["table", "board", "queen", "knight", "bishop"]);

        let (text, path) = shipped("sugar");
        let t = Task::new(TaskDef::from_str_at(&text, &path).unwrap());
        assert!(!t.releases() && !t.has_obstacles());
        assert_eq!(t.goal_marker, t.def.object_index("mouth"));
        let layout = SceneLayout::demonstrated(Arc::new(t));
        // The marker has no solid.
        assert_eq!(scene_shapes(&layout).len(), 2);
        assert_eq!(
            layout.with_context_coords([0.3, 0.0]).context_coords(),
            [0.3, 0.0]
        );
    }

    #[test]
    fn the_task_file_errors_name_the_field_and_its_line() {
        let (text, path) = shipped("chess");
        for (from, to, field) in [
            ("object = \"queen\"", "object = \"knight\"", "grip.object"),
            ("on = \"board\"", "on = \"shelf\"", "goal.on"),
            (
                "duration_s = 0.55",
                "duration_s = -1.0",
                "phases[1].duration_s",
            ),
            (
                "hold = true\nat_start = \"close\"",
                "hold = false\nat_start = \"close\"",
                "phases[2].to",
            ),
            ("radius = 0.008", "radius = 0.0", "objects[2].radius"),
            ("role = \"obstacle\"", "role = \"moved\"", "objects[3].role"),
        ] {
            assert!(text.contains(from), "{from}");
            let bad = text.replacen(from, to, 1);
            let e = TaskDef::from_str_at(&bad, &path).unwrap_err().to_string();
            assert!(e.contains("chess.toml") && e.contains(field), "{from}: {e}");
            assert!(e.contains("line "), "{e}");
        }
    }

    /// Every task file shipped in scenarios/tasks/, by name.
    fn all_shipped() -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(TASKS)
            .unwrap()
            .filter_map(|e| {
                let p = e.ok()?.path();
                let stem = p.file_stem()?.to_string_lossy().into_owned();
                (p.extension()? == "toml").then_some(stem)
            })
            .collect();
        names.sort();
        names
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config::with_cases(400))]
        /// A task file with one line removed, doubled or given another value never panics:
        /// it reads, or the error names the file; what reads lays out its scene.
        #[test]
        fn mutated_task_files_read_or_fail_cleanly(
            which in 0usize..64,
            line in 0usize..400,
            edit in 0usize..3,
            token in proptest::sample::select(vec![
                "\"\"", "-1", "0", "nan", "inf", "1e9", "[1.0]", "[]", "\"x\"", "true",
                "{ frame = \"grasp\" }", "\"box\"", "\"table\"", "[0.1, 0.2, 0.3]",
            ]),
        ) {
            let names = all_shipped();
            let (text, path) = shipped(&names[which % names.len()]);
            let lines: Vec<&str> = text.lines().collect();
            let k = line % lines.len();
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            match edit {
                0 => { out.remove(k); }
                1 => { out.insert(k, lines[k].to_string()); }
                _ => {
                    if let Some((key, _)) = lines[k].split_once('=') {
                        out[k] = format!("{key}= {token}");
                    }
                }
            }
            let bad = out.join("\n");
            match TaskDef::from_str_at(&bad, &path) {
                Ok(def) => {
                    let t = Arc::new(Task::new(def));
                    let layout = SceneLayout::demonstrated(t);
                    let _ = scene_shapes(&layout);
                    let _ = layout.with_context_coords([0.01, 0.02]);
                }
                Err(e) => proptest::prop_assert!(e.to_string().contains(".toml"), "{e}"),
            }
        }
    }
}
