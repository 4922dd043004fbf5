//! The task description's tables, as they are written in a task file (docs/tasks.md explains
//! each field with an example).

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A whole task: its scene, its goal frame, what a context varies, the teacher's script and the
/// outcome judged in physics. Nothing about a task is known to the code but this.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskDef {
    /// Short name, in results (`summary.json`'s `task`) and messages.
    pub name: String,
    /// One line for people.
    #[serde(default)]
    pub description: String,
    /// The scene's objects, in the order the physics world inserts them.
    pub objects: Vec<ObjectDef>,
    /// The frame the hand path is encoded relative to (the paper's "relative to the goal").
    pub goal: GoalDef,
    /// What a reproduction context varies (and the cost map's two axes).
    pub context: ContextDef,
    /// The demonstrator's postures and where their hand starts.
    pub teacher: TeacherDef,
    /// How the gripper takes the object the task moves.
    pub grip: GripDef,
    /// The teacher's script, phase by phase.
    pub phases: Vec<PhaseDef>,
    /// How the outcome is measured in physics.
    #[serde(default)]
    pub outcome: OutcomeDef,
    /// How the task is drawn in figures and the recording.
    #[serde(default)]
    pub display: DisplayDef,
    /// How a physics replay grasps and releases the moved object.
    #[serde(default)]
    pub replay: ReplayDef,
    /// Where the description was read from (not part of the TOML).
    #[serde(skip)]
    pub source: PathBuf,
}

/// What an object is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// The object the task moves (exactly one): grasped, carried or pushed to the goal.
    Moved,
    /// A loose object that must stay where it is (touching or moving it fails the task).
    Obstacle,
    /// Fixed scenery the other objects stand on (a table, a board).
    Fixture,
    /// A point on a robot link (no body), which a goal frame can name.
    Marker,
}

/// A solid's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeKind {
    /// `size = [x, y, z]` (m, full sizes).
    Box,
    /// `radius` and `height` (m), upright (along the world's z).
    Cylinder,
    /// `radius` (m).
    Sphere,
}

/// The frame an object's `at` is given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum PlaceFrame {
    /// World [x, y] (m).
    #[default]
    World,
    /// Relative to the goal frame's [x, y] in the demonstrated layout.
    Goal,
}

/// One object of the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectDef {
    /// Unique name (entity paths, contact reports, results).
    pub name: String,
    /// What it is for.
    pub role: Role,
    /// Its solid (none for a marker).
    #[serde(default)]
    pub shape: Option<ShapeKind>,
    /// A box's full sizes [x, y, z] (m).
    #[serde(default)]
    pub size: Option<[f64; 3]>,
    /// A cylinder's or sphere's radius (m).
    #[serde(default)]
    pub radius: Option<f64>,
    /// A cylinder's height (m).
    #[serde(default)]
    pub height: Option<f64>,
    /// Centre [x, y] (m), in the frame `relative_to` names.
    #[serde(default)]
    pub at: [f64; 2],
    /// `world` (default) or `goal`.
    #[serde(default)]
    pub relative_to: PlaceFrame,
    /// Whether it moves with the goal when a context moves the goal (default: when placed
    /// relative to the goal). A demonstration's placement moves everything placed relative to
    /// the goal, as when the board is set down anew.
    #[serde(default)]
    pub follows_goal: Option<bool>,
    /// The object it stands on (its bottom on that one's top); absent: `top_m`, or the floor.
    #[serde(default)]
    pub on: Option<String>,
    /// The height of its top above the floor (m), for a fixture standing on the floor.
    #[serde(default)]
    pub top_m: Option<f64>,
    /// A marker's robot link: the marker is that link's origin.
    #[serde(default)]
    pub link: Option<String>,
    /// Coulomb friction coefficient (default 0.5).
    #[serde(default = "default_friction")]
    pub friction: f64,
    /// Density (kg/m^3; mass = density x volume; default 1000). Fixtures are fixed.
    #[serde(default = "default_density")]
    pub density_kg_m3: f64,
    /// RGB colour in the recording (default grey).
    #[serde(default = "default_color")]
    pub color: [u8; 3],
}

fn default_friction() -> f64 {
    0.5
}

fn default_density() -> f64 {
    1000.0
}

fn default_color() -> [u8; 3] {
    [150, 150, 150]
}

impl ObjectDef {
    /// Whether a context that moves the goal moves this object.
    pub fn follows_goal(&self) -> bool {
        self.follows_goal
            .unwrap_or(self.relative_to == PlaceFrame::Goal)
    }

    /// Its height (m): a box's z size, a cylinder's height, a sphere's diameter; 0 for a marker.
    pub fn height_m(&self) -> f64 {
        match self.shape {
            Some(ShapeKind::Box) => self.size.map_or(0.0, |s| s[2]),
            Some(ShapeKind::Cylinder) => self.height.unwrap_or(0.0),
            Some(ShapeKind::Sphere) => 2.0 * self.radius.unwrap_or(0.0),
            None => 0.0,
        }
    }

    /// Whether it has a body in the physics world (every role but a marker).
    pub fn is_solid(&self) -> bool {
        self.role != Role::Marker
    }
}

/// The goal frame: a point of the scene or of a robot link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalDef {
    /// A point of the scene: the support the moved object is brought onto, the goal at the
    /// height its centre rests at there.
    #[serde(default)]
    pub on: Option<String>,
    /// The goal's [x, y] in the demonstrated layout (m, world), with `on`.
    #[serde(default)]
    pub at: Option<[f64; 2]>,
    /// A point of a robot link: the marker object (role `marker`) it is.
    #[serde(default)]
    pub marker: Option<String>,
}

/// What a context varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Vary {
    /// The goal frame's [x, y] on its support (the objects that follow the goal with it).
    Goal,
    /// Two joints outside the arm's chain (e.g. the head's pan and tilt, which move a marker).
    Joints,
}

/// What a reproduction context varies, by name, and the cost map over it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContextDef {
    /// The key a scenario's `[[contexts]]` entry sets (`goal = [x, y]`, `head = [pan, tilt]`).
    pub name: String,
    /// `goal` or `joints`.
    pub vary: Vary,
    /// The two joints (`vary = "joints"`), by URDF name.
    #[serde(default)]
    pub joints: Vec<String>,
    /// The joints' values in the demonstrated layout (`vary = "joints"`; default [0, 0]).
    #[serde(default)]
    pub at: Option<[f64; 2]>,
    /// Standard deviation of each coordinate between demonstrations (m or rad): the board set
    /// down anew, the head not in the same pose each time. A scenario may override it
    /// (`[demonstrations] context_spread`).
    pub spread: f64,
    /// The cost map's two coordinates as CSV column names.
    pub columns: [String; 2],
    /// The cost map's two coordinates as axis labels, with units.
    pub labels: [String; 2],
    /// The cost map's range.
    #[serde(default)]
    pub map: MapDef,
}

/// The cost map's range of contexts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct MapDef {
    /// Explicit ranges [[lo, hi], [lo, hi]] of the two coordinates.
    #[serde(default)]
    pub range: Option<[[f64; 2]; 2]>,
    /// `vary = "goal"`: the goals that keep every object following the goal on this support,
    /// each object's centre at least `margin_m` inside the support's edges.
    #[serde(default)]
    pub keep_on: Option<String>,
    /// See `keep_on` (m, default 0).
    #[serde(default)]
    pub margin_m: f64,
}

/// Where the demonstrator's hand starts (the postures are the robot's: its arm file's
/// `ready_deg` and `rest_deg`, or found from the task).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeacherDef {
    /// A start posture is redrawn until its hand point lies strictly inside this box (task
    /// frame, m; a far bound such as 10 m for no limit): lower corner.
    pub start_min_m: [f64; 3],
    /// Upper corner of the start box.
    pub start_max_m: [f64; 3],
}

/// How the gripper takes the moved object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripDef {
    /// The object taken (role `moved`).
    pub object: String,
    /// The grasp point's jitter between demonstrations, in units of `[demonstrations]
    /// grasp_jitter_m` (absent: none drawn).
    #[serde(default)]
    pub jitter: Option<f64>,
    /// Where the hand comes from before it closes, relative to the grasp point (m): the point
    /// `pre_grasp`.
    pub approach_offset_m: [f64; 3],
    /// The pre-grasp point's jitter, in units of `grasp_jitter_m`.
    #[serde(default)]
    pub approach_jitter: Option<f64>,
}

/// What follows a phase's path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Guide {
    /// The hand point.
    Hand,
    /// The held object's centre (the teacher watches the object).
    Object,
}

/// What the gripper does at a phase's start or end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GripAction {
    /// Close on the moved object (it must be within the grasp tolerance of the hand point).
    Close,
    /// Release what is held.
    Open,
}

/// The frame a script point is given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PointFrame {
    /// The world.
    World,
    /// An object's centre where it rests in the layout: the moved object's, or the one the
    /// point names (`object = "..."`).
    Object,
    /// The goal frame.
    Goal,
    /// The grasp point (the robot's `grasp_offset_m` from the object, with its jitter).
    Grasp,
    /// The pre-grasp point (`[grip] approach_offset_m` from the grasp point, with its jitter).
    PreGrasp,
}

/// A point of the script.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointDef {
    /// The frame.
    pub frame: PointFrame,
    /// With `frame = "object"`: the object whose centre it is (default the moved object).
    #[serde(default)]
    pub object: Option<String>,
    /// Offset from the frame's origin (m, world axes).
    #[serde(default)]
    pub offset: [f64; 3],
    /// Jitter between demonstrations in units of `[demonstrations] grasp_jitter_m` (absent:
    /// none drawn).
    #[serde(default)]
    pub jitter: Option<f64>,
    /// Which axes the jitter moves (default [1, 1, 1]; [1, 1, 0] keeps it on a surface).
    #[serde(default = "all_axes")]
    pub jitter_axes: [f64; 3],
}

fn all_axes() -> [f64; 3] {
    [1.0, 1.0, 1.0]
}

/// One phase of the teacher's script.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseDef {
    /// Name, for people.
    pub name: String,
    /// What follows the path: `hand` or `object`.
    pub guide: Guide,
    /// Start of the path (default: where the previous phase ended; the hand's start for the
    /// first).
    #[serde(default)]
    pub from: Option<PointDef>,
    /// End of the path (absent with `hold`).
    #[serde(default)]
    pub to: Option<PointDef>,
    /// Stay where the previous phase ended.
    #[serde(default)]
    pub hold: bool,
    /// Nominal duration (s).
    pub duration_s: f64,
    /// Whether the duration varies between demonstrations (`[demonstrations]
    /// duration_spread`; default true).
    #[serde(default = "yes")]
    pub vary_duration: bool,
    /// A detour of the path in units of `[demonstrations] approach_jitter_m`, never downwards
    /// (absent: straight).
    #[serde(default)]
    pub detour: Option<f64>,
    /// Added to both ends of the path (m): a pushed object's path 1 mm above its resting
    /// height, so it slides rather than being pressed into its support.
    #[serde(default)]
    pub raise_m: [f64; 3],
    /// `close` or `open` at the start.
    #[serde(default)]
    pub at_start: Option<GripAction>,
    /// `close` or `open` at the end.
    #[serde(default)]
    pub at_end: Option<GripAction>,
    /// Pull towards the posture that reaches this phase's end instead of the robot's rest
    /// posture (found with the rest posture as the preference), when the layout's check found
    /// one.
    #[serde(default)]
    pub rest_reached: bool,
}

fn yes() -> bool {
    true
}

/// How the moved object's final distance from the goal is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Distance {
    /// In 3-D.
    #[default]
    Full,
    /// In the horizontal plane (a pushed piece's centre from the square's).
    Horizontal,
}

/// The outcome judged in physics: the moved object's final distance from the goal; the
/// obstacles must not move.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct OutcomeDef {
    /// `full` (default) or `horizontal`.
    #[serde(default)]
    pub distance: Distance,
}

/// How a physics replay of a reproduction grasps and releases the moved object: the replay does
/// not run the teacher's script, so the gripper closes by a rule of its own (docs/reference.md,
/// "The replay's grasp rule and release").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReplayDef {
    /// The grasp window, in normalised time relative to the demonstrations' mean grasp time g:
    /// the gripper may close from g + `grasp_window[0]` to g + `grasp_window[1]`.
    pub grasp_window: [f64; 2],
    /// How long (s) the arm is held still after the trajectory (and the release, if the task
    /// releases) before the outcome is measured: the time the scene has to settle.
    pub settle_s: f64,
}

impl Default for ReplayDef {
    fn default() -> Self {
        Self {
            grasp_window: [-0.15, 0.1],
            settle_s: 0.1,
        }
    }
}

/// A plane of the world, for drawing paths.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    /// Seen from above.
    #[default]
    Xy,
    /// Seen from the side.
    Xz,
    /// Seen from the front.
    Yz,
}

/// How the task is drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DisplayDef {
    /// The cost map figure's title.
    pub map_title: String,
    /// The plane the example hand paths are drawn in.
    pub path_plane: Plane,
    /// Where the recording draws the map's cells: `origin + a * axes[0] + b * axes[1]` (world,
    /// m) for map coordinates (a, b). Default: at the goal positions on the goal's support
    /// (`vary = "goal"`).
    pub map_origin: Option<[f64; 3]>,
    /// See `map_origin`.
    pub map_axes: Option<[[f64; 3]; 2]>,
}

impl Default for DisplayDef {
    fn default() -> Self {
        Self {
            map_title: "Cost H over contexts".into(),
            path_plane: Plane::Xy,
            map_origin: None,
            map_axes: None,
        }
    }
}

impl Plane {
    /// The point's two coordinates in this plane.
    pub fn project(self, p: &nalgebra::Vector3<f64>) -> (f64, f64) {
        match self {
            Self::Xy => (p.x, p.y),
            Self::Xz => (p.x, p.z),
            Self::Yz => (p.y, p.z),
        }
    }

    /// The axis labels of [`Self::project`].
    pub fn labels(self) -> [&'static str; 2] {
        match self {
            Self::Xy => ["x (m)", "y (m)"],
            Self::Xz => ["x (m)", "z (m)"],
            Self::Yz => ["y (m)", "z (m)"],
        }
    }
}
