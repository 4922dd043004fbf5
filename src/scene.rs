//! The scene as data: where the table, the board, the pieces, the sugar and the robot's waist
//! are in each context, and the solid shapes the physics world and the collision checker are
//! both built from. Pure geometry: no physics engine here (that is [`crate::sim`]).

use crate::robot::Robot;
use crate::scenario::{Scene, Task};
use nalgebra::{Isometry3, Point3, Vector3};

/// Height of the waist (the robot's root) above the floor (m), from the HOAP-2 figures (robots/hoap2.urdf).
pub const WAIST_HEIGHT_M: f64 = 0.29;

/// The robot's root (the waist) in the world frame: standing on the floor, facing +x.
#[inline]
pub fn base_pose() -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, WAIST_HEIGHT_M)
}

/// A point given in the robot's base (waist) frame, as the arm chain gives the hand, in the
/// world frame.
#[inline]
pub fn to_world(p_base: &Vector3<f64>) -> Vector3<f64> {
    (base_pose() * Point3::from(*p_base)).coords
}

/// A world-frame point in the robot's base (waist) frame, the arm chain's.
#[inline]
pub fn to_base(p_world: &Vector3<f64>) -> Vector3<f64> {
    (base_pose().inverse() * Point3::from(*p_world)).coords
}

/// The standing posture of the HOAP-2: straight legs, left arm down, right arm down (deg):
/// [+90, -10, +10, -25] for joints 1..4 (the HOAP-2 figures (robots/hoap2.urdf)).
pub fn standing_posture(robot: &Robot) -> Vec<f64> {
    let d = std::f64::consts::PI / 180.0;
    let mut q = robot.zero_positions();
    for (i, j) in robot.joints.iter().enumerate() {
        q[i] = match j.name.as_str() {
            "rarm_joint_1" | "larm_joint_1" => 90.0 * d,
            "rarm_joint_2" => -10.0 * d,
            "larm_joint_2" => 10.0 * d,
            "rarm_joint_3" => 10.0 * d,
            "larm_joint_3" => -10.0 * d,
            "rarm_joint_4" | "larm_joint_4" => -25.0 * d,
            _ => 0.0,
        };
    }
    q
}

/// The movable objects of the scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ObjectKind {
    /// The white queen (pushed to the goal).
    Queen,
    /// The black knight (an obstacle on one side of the goal).
    Knight,
    /// The black bishop (an obstacle on the other side).
    Bishop,
    /// The sugar cube.
    Sugar,
}

impl ObjectKind {
    /// Lower-case name used in files and entity paths.
    pub fn name(self) -> &'static str {
        match self {
            Self::Queen => "queen",
            Self::Knight => "knight",
            Self::Bishop => "bishop",
            Self::Sugar => "sugar",
        }
    }

    /// Whether the arm must leave it in place (the knight and the bishop beside the goal).
    pub fn is_obstacle(self) -> bool {
        matches!(self, Self::Knight | Self::Bishop)
    }
}

/// Board thickness (m).
pub const BOARD_THICKNESS_M: f64 = 0.005;
/// Chess piece radius (m).
pub const PIECE_RADIUS_M: f64 = 0.008;
/// Queen height (m).
pub const QUEEN_HEIGHT_M: f64 = 0.04;
/// Knight and bishop height (m).
pub const MINOR_HEIGHT_M: f64 = 0.032;
/// Sugar cube side (m).
pub const SUGAR_SIDE_M: f64 = 0.012;
/// Table thickness (m).
pub const TABLE_THICKNESS_M: f64 = 0.02;

/// Where everything is, in the world frame (x forward, y left, z up, m), for one context.
///
/// In a chess context the goal square moves on the board and the queen, knight and bishop move
/// with it (a translation on the board, since the hand path is encoded relative to the goal).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneLayout {
    /// The task.
    pub task: Task,
    /// Table top height.
    pub table_height_m: f64,
    /// Table centre [x, y] and half size [x, y].
    pub table_center: [f64; 2],
    /// Table half extents [x, y].
    pub table_half: [f64; 2],
    /// Board centre [x, y] (chess).
    pub board_center: [f64; 2],
    /// Square side.
    pub square_m: f64,
    /// Goal square centre [x, y] (chess).
    pub goal: [f64; 2],
    /// Queen start [x, y].
    pub queen: [f64; 2],
    /// Knight [x, y].
    pub knight: [f64; 2],
    /// Bishop [x, y].
    pub bishop: [f64; 2],
    /// Sugar [x, y].
    pub sugar: [f64; 2],
    /// Head pan and tilt (rad): moves the mouth (sugar goal).
    pub head: [f64; 2],
}

impl SceneLayout {
    /// The layout of the demonstrations.
    pub fn demonstrated(task: Task, s: &Scene) -> Self {
        let sq = s.square_m;
        // The goal square is the one just nearer the robot than the board's centre (fifth rank):
        // with the queen two ranks nearer and the knight and bishop one rank beyond, goals can
        // move two squares in every direction on the board.
        let board_center = [s.goal[0] + 0.5 * sq, s.goal[1] + 0.5 * sq];
        Self {
            task,
            table_height_m: s.table_height_m,
            table_center: [0.195, -0.05],
            table_half: [0.16, 0.22],
            board_center,
            square_m: sq,
            goal: s.goal,
            queen: [s.goal[0] + s.queen_offset[0], s.goal[1] + s.queen_offset[1]],
            // One square to either side of the goal, one rank beyond it: the goal square lies
            // between them, and the hand, which trails behind the queen it pushes, passes clear.
            knight: [s.goal[0] + sq, s.goal[1] + sq],
            bishop: [s.goal[0] + sq, s.goal[1] - sq],
            sugar: s.sugar,
            head: s.head,
        }
    }

    /// The same layout with the goal square (and the pieces with it) at `goal`.
    pub fn with_goal(&self, goal: [f64; 2]) -> Self {
        let d = [goal[0] - self.goal[0], goal[1] - self.goal[1]];
        let mv = |p: [f64; 2]| [p[0] + d[0], p[1] + d[1]];
        Self {
            goal,
            queen: mv(self.queen),
            knight: mv(self.knight),
            bishop: mv(self.bishop),
            ..self.clone()
        }
    }

    /// The whole chess set-up (board, goal, pieces) translated by `d` = [dx, dy] on the table, as
    /// when the board is set down anew.
    pub fn shifted(&self, d: [f64; 2]) -> Self {
        let mut l = self.with_goal([self.goal[0] + d[0], self.goal[1] + d[1]]);
        l.board_center = [self.board_center[0] + d[0], self.board_center[1] + d[1]];
        l
    }

    /// What a context of this task varies, the cost map's coordinates of this layout: the goal
    /// square's centre (chess) or the head's pan and tilt (sugar).
    pub fn context_coords(&self) -> [f64; 2] {
        match self.task {
            Task::Chess => self.goal,
            Task::Sugar => self.head,
        }
    }

    /// The same layout with what a context varies at `coords` ([`Self::context_coords`]): the
    /// goal moved there (chess) or the head turned there (sugar).
    pub fn with_context_coords(&self, coords: [f64; 2]) -> Self {
        match self.task {
            Task::Chess => self.with_goal(coords),
            Task::Sugar => self.with_head(coords),
        }
    }

    /// The same layout with the head at `head` = [pan, tilt].
    pub fn with_head(&self, head: [f64; 2]) -> Self {
        Self {
            head,
            ..self.clone()
        }
    }

    /// Height of the board's top surface.
    pub fn board_top(&self) -> f64 {
        self.table_height_m + BOARD_THICKNESS_M
    }

    /// Centre of an object at rest in this layout.
    pub fn object_center(&self, kind: ObjectKind) -> Vector3<f64> {
        let z = self.board_top();
        match kind {
            ObjectKind::Queen => {
                Vector3::new(self.queen[0], self.queen[1], z + QUEEN_HEIGHT_M / 2.0)
            }
            ObjectKind::Knight => {
                Vector3::new(self.knight[0], self.knight[1], z + MINOR_HEIGHT_M / 2.0)
            }
            ObjectKind::Bishop => {
                Vector3::new(self.bishop[0], self.bishop[1], z + MINOR_HEIGHT_M / 2.0)
            }
            ObjectKind::Sugar => Vector3::new(
                self.sugar[0],
                self.sugar[1],
                self.table_height_m + SUGAR_SIDE_M / 2.0,
            ),
        }
    }

    /// The goal point for the object: the queen's centre on the goal square (chess).
    pub fn chess_goal(&self) -> Vector3<f64> {
        Vector3::new(
            self.goal[0],
            self.goal[1],
            self.board_top() + QUEEN_HEIGHT_M / 2.0,
        )
    }

    /// The object the task moves: the queen (chess) or the sugar.
    pub fn task_object(&self) -> ObjectKind {
        match self.task {
            Task::Chess => ObjectKind::Queen,
            Task::Sugar => ObjectKind::Sugar,
        }
    }

    /// The objects present in this task's scene.
    pub fn objects(&self) -> &'static [ObjectKind] {
        match self.task {
            Task::Chess => &[ObjectKind::Queen, ObjectKind::Knight, ObjectKind::Bishop],
            Task::Sugar => &[ObjectKind::Sugar],
        }
    }
}

impl SceneLayout {
    /// The marker the vision system tracks, world frame: chess, the queen's centre on the goal
    /// square; sugar, the mouth marker on the lips at the layout's head pan and tilt.
    pub fn goal_marker(&self, robot: &Robot) -> Vector3<f64> {
        match self.task {
            Task::Chess => self.chess_goal(),
            Task::Sugar => {
                // The arm does not move the mouth: the standing posture's will do.
                let poses = self.link_poses(robot, &[]);
                robot
                    .link_index("mouth_marker")
                    .map_or_else(|_| Vector3::zeros(), |i| poses[i].translation.vector)
            }
        }
    }

    /// The world pose of every robot link, standing in this layout with the right arm at `arm`.
    #[inline]
    pub fn link_poses(&self, robot: &Robot, arm: &[f64]) -> Vec<Isometry3<f64>> {
        robot.link_poses(&base_pose(), &self.posture(robot, arm))
    }

    /// [`Self::link_poses`] for many arm postures in this layout: the standing posture with
    /// the head turned, and where the right arm's joints sit in it, found once.
    pub fn poser<'a>(&self, robot: &'a Robot) -> Poser<'a> {
        let arm = crate::robot::RIGHT_ARM.map(|name| robot.joint_index(name).ok());
        let posture = self.posture(robot, &[]);
        // The joints the arm's angles move: the arm's own and every joint below them (joints
        // are stored parent-before-child).
        let mut moved = vec![false; robot.links.len()];
        let mut below_arm = Vec::new();
        for (i, j) in robot.joints.iter().enumerate() {
            if arm.contains(&Some(i)) || moved[j.parent] {
                moved[j.child] = true;
                below_arm.push(i);
            }
        }
        Poser {
            robot,
            standing: robot.link_poses(&base_pose(), &posture),
            posture,
            arm,
            below_arm,
        }
    }

    /// Every joint at the standing posture, the head at this layout's angles and the right arm
    /// at `arm` (the full joint vector for [`Robot::link_poses`]).
    pub fn posture(&self, robot: &Robot, arm: &[f64]) -> Vec<f64> {
        let mut q = standing_posture(robot);
        for (name, v) in [
            ("head_joint_1", self.head[0]),
            ("head_joint_2", self.head[1]),
        ] {
            if let Ok(j) = robot.joint_index(name) {
                q[j] = v;
            }
        }
        for (name, v) in crate::robot::RIGHT_ARM.iter().zip(arm) {
            if let Ok(j) = robot.joint_index(name) {
                q[j] = *v;
            }
        }
        q
    }
}

/// The world pose of every robot link in one layout, for any right-arm posture
/// ([`SceneLayout::poser`]): the collision queries' hot path, which would otherwise rebuild the
/// standing posture by joint names at every step.
pub struct Poser<'a> {
    robot: &'a Robot,
    /// The layout's posture (the right arm at its standing angles).
    posture: Vec<f64>,
    /// Every link's world pose at `posture`.
    standing: Vec<Isometry3<f64>>,
    /// The right arm's joints in the robot's joint list.
    arm: [Option<usize>; 4],
    /// The joints whose child link the arm's angles move, parent before child.
    below_arm: Vec<usize>,
}

impl Poser<'_> {
    /// Every link's world pose with the right arm at `arm` (as [`SceneLayout::link_poses`],
    /// the same numbers): the links the arm does not move are the standing ones, the others
    /// are composed down from them as [`Robot::link_poses`] does.
    pub fn link_poses(&self, arm: &[f64]) -> Vec<Isometry3<f64>> {
        let mut q = self.posture.clone();
        for (j, v) in self.arm.iter().zip(arm) {
            if let Some(j) = j {
                q[*j] = *v;
            }
        }
        let mut poses = self.standing.clone();
        for &i in &self.below_arm {
            let j = &self.robot.joints[i];
            poses[j.child] = poses[j.parent] * j.transform(q[i]);
        }
        poses
    }
}

/// The scene's solid shapes at rest: name, world pose, shape (cylinders along their local z).
/// The one description both the physics world and the collision checker are built from.
pub fn scene_shapes(layout: &SceneLayout) -> Vec<(String, Isometry3<f64>, crate::robot::Shape)> {
    use crate::robot::Shape;
    let mut out = vec![(
        "table".to_string(),
        Isometry3::translation(
            layout.table_center[0],
            layout.table_center[1],
            layout.table_height_m - TABLE_THICKNESS_M / 2.0,
        ),
        Shape::Box {
            half_extents: Vector3::new(
                layout.table_half[0],
                layout.table_half[1],
                TABLE_THICKNESS_M / 2.0,
            ),
        },
    )];
    if layout.task == Task::Chess {
        let half = 4.0 * layout.square_m;
        out.push((
            "board".into(),
            Isometry3::translation(
                layout.board_center[0],
                layout.board_center[1],
                layout.table_height_m + BOARD_THICKNESS_M / 2.0,
            ),
            Shape::Box {
                half_extents: Vector3::new(half, half, BOARD_THICKNESS_M / 2.0),
            },
        ));
    }
    for &kind in layout.objects() {
        let c = layout.object_center(kind);
        let shape = match kind {
            ObjectKind::Queen => Shape::Cylinder {
                radius: PIECE_RADIUS_M,
                half_length: QUEEN_HEIGHT_M / 2.0,
            },
            ObjectKind::Knight | ObjectKind::Bishop => Shape::Cylinder {
                radius: PIECE_RADIUS_M,
                half_length: MINOR_HEIGHT_M / 2.0,
            },
            ObjectKind::Sugar => Shape::Box {
                half_extents: Vector3::repeat(SUGAR_SIDE_M / 2.0),
            },
        };
        out.push((
            kind.name().to_string(),
            Isometry3::translation(c.x, c.y, c.z),
            shape,
        ));
    }
    out
}
