use super::{MinimumJerk, Tremor, quantize_encoder, vision_sample};
use crate::data::{Modality, Sequence};
use crate::robot::{Chain, IkParams, Robot, RobotError, dls_step, solve_position};
use crate::scenario::{Scenario, Sensors, Task};
use crate::scene::{ObjectKind, SceneLayout, to_base, to_world};
use crate::seed;
use crate::sim::{Contact, Frame, SceneWatch, SimError, World, WorldParams};
use nalgebra::Vector3;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;
use thiserror::Error;

/// Why demonstrations could not be produced.
#[derive(Debug, Error)]
pub enum TeachError {
    /// The robot file.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The world.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The script could not grasp the object (the layout puts it out of reach).
    #[error(
        "demonstration {index}: the hand did not get within the grasp tolerance of the {object} ({distance_m:.4} m away); move it within the arm's reach"
    )]
    GraspFailed {
        /// Demonstration number (1-based).
        index: usize,
        /// The object.
        object: &'static str,
        /// Hand-to-object distance at the grasp.
        distance_m: f64,
    },
}

/// The nominal "ready" posture the start postures spread around (rad): arm forward and down
/// above the table, elbow bent.
const READY_DEG: [f64; 4] = [55.0, -25.0, 0.0, -70.0];
/// Rest posture the IK's null-space pull keeps the arm near (deg).
const REST_DEG: [f64; 4] = [40.0, -25.0, -10.0, -80.0];
/// Posture near which the mouth marker is reached (deg; the HOAP-2 figures (robots/hoap2.urdf)): the null-space
/// pull steers the arm to this branch while it brings the sugar up.
const MOUTH_DEG: [f64; 4] = [-38.0, -17.0, -87.0, -113.0];

/// How high the sugar is lifted off the table before it is brought to the mouth.
/// How quickly the demonstrator settles the arm's redundant posture (the elbow's swivel) on the
/// one they prefer (s): the time constant of the null-space pull, about a human arm's corrective
/// movement time. A faster pull snaps the elbow across whenever the preferred posture's branch
/// changes (measured before: 8.5 rad/s swings, over the robot's 6 rad/s), which no one moving
/// a robot's arm by hand does.
const POSTURE_TIME_S: f64 = 0.2;
/// IK steps per millisecond of the teacher's loop.
const IK_CALLS_PER_STEP: usize = 2;
const LIFT_M: Vector3<f64> = Vector3::new(0.0, 0.0, 0.05);

/// A point the script takes the arm through, with the rest posture (deg) there.
enum Waypoint {
    /// The hand point at a place (world frame).
    Hand(Vector3<f64>, [f64; 4]),
    /// The hand point where it grasps, and the object's centre then.
    Grasp(Vector3<f64>, Vector3<f64>, [f64; 4]),
    /// The held object's centre at a place.
    Object(Vector3<f64>, [f64; 4]),
}

impl Waypoint {
    fn point_and_rest(&self) -> (Vector3<f64>, [f64; 4]) {
        match self {
            Self::Hand(p, r) | Self::Grasp(p, _, r) | Self::Object(p, r) => (*p, *r),
        }
    }
}

/// How the demonstrator takes hold of the task's object.
struct Grip {
    /// The object.
    object: ObjectKind,
    /// Hand point relative to the object's centre when holding it (m, world axes).
    grasp_offset: Vector3<f64>,
    /// Where the hand comes from before it closes, relative to the grasp point (m).
    pre_offset: Vector3<f64>,
}

/// A contact during a demonstration, aggregated per (link, other) pair.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ContactSpan {
    /// Arm link.
    pub link: String,
    /// What it touched.
    pub other: String,
    /// The movable object it touched, if it was one.
    #[serde(skip)]
    pub object: Option<ObjectKind>,
    /// First time (s).
    pub first_s: f64,
    /// Physics steps in contact.
    pub steps: u64,
}

/// What a demonstration achieved.
#[derive(Debug, Clone, Serialize)]
pub struct DemoSummary {
    /// 1-based number.
    pub index: usize,
    /// Length of the recording (s).
    pub duration_s: f64,
    /// Samples at the vision rate.
    pub samples: usize,
    /// Chess: horizontal distance of the queen's centre from the goal square's centre; sugar:
    /// distance of the sugar's centre from the mouth (m), at the end.
    pub final_error_m: f64,
    /// Whether the arm touched the knight or the bishop.
    pub obstacle_contact: bool,
    /// Whether the knight or the bishop moved by more than 1 mm.
    pub obstacles_moved: bool,
    /// Every contact of the arm with the scene.
    pub contacts: Vec<ContactSpan>,
    /// Largest |hand - script target| over the run (m): how well the arm followed.
    pub max_tracking_error_m: f64,
    /// When the gripper closed (s from the start).
    pub grasp_s: f64,
    /// Where the object's centre was in the hand link's frame when the gripper closed (m).
    pub grasp_offset_m: [f64; 3],
    /// How many times the teacher redid this demonstration because an attempt did not meet the
    /// task (`[demonstrations] success_error_m`, obstacles untouched); 0 for most.
    pub redone: usize,
}

/// One demonstration: the two recorded modalities at the sensor rate, in seconds, and the frames.
#[derive(Debug, Clone)]
pub struct Demonstration {
    /// 1-based number.
    pub index: usize,
    /// Encoders: `theta1..theta4` (rad) at the sensor rate, t in seconds from the start.
    pub joints: Sequence,
    /// Vision: `x1..x3`, the hand relative to the goal marker (m), same times.
    pub hand: Sequence,
    /// World state at the same times.
    pub frames: Vec<Frame>,
    /// The goal marker (chess: the queen's centre on the goal square; sugar: the mouth), world frame.
    pub goal_marker: [f64; 3],
    /// Outcome.
    pub summary: DemoSummary,
}

impl Demonstration {
    /// The recording of modality `m` at the sensor rate, t in seconds.
    pub fn signals(&self, m: Modality) -> &Sequence {
        match m {
            Modality::Theta => &self.joints,
            Modality::X => &self.hand,
        }
    }

    /// Modality `m` with time normalised to [0, 1]: at the sensors' own samples when `samples`
    /// is `None`, else interpolated to `samples` evenly spaced points. What learning sees.
    pub fn normalized(&self, m: Modality, samples: Option<usize>) -> Sequence {
        let seq = self.signals(m);
        match samples {
            None => seq.normalized_time(),
            Some(t) => seq.resampled(t),
        }
    }
}

/// What the script asks the arm to follow during one phase.
#[derive(Debug, Clone)]
enum Guide {
    /// The hand point follows the path.
    Hand(MinimumJerk),
    /// The held object's centre follows the path (the teacher watches the object).
    Object(MinimumJerk, ObjectKind),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Action {
    None,
    Close(ObjectKind),
    Open,
}

#[derive(Debug, Clone)]
struct Phase {
    guide: Guide,
    at_start: Action,
    at_end: Action,
    /// Posture (deg) the IK's null space pulls towards in this phase.
    rest_deg: [f64; 4],
}

impl Phase {
    /// The hand point moves from `from` to `to` (detour `bump`) in `duration_s`.
    fn hand(from: Vector3<f64>, to: Vector3<f64>, bump: Vector3<f64>, duration_s: f64) -> Self {
        Self {
            guide: Guide::Hand(MinimumJerk {
                from,
                to,
                bump,
                duration_s,
            }),
            at_start: Action::None,
            at_end: Action::None,
            rest_deg: REST_DEG,
        }
    }

    /// The held object's centre moves from `from` to `to` (detour `bump`) in `duration_s`.
    fn object(
        kind: ObjectKind,
        from: Vector3<f64>,
        to: Vector3<f64>,
        bump: Vector3<f64>,
        duration_s: f64,
    ) -> Self {
        Self {
            guide: Guide::Object(
                MinimumJerk {
                    from,
                    to,
                    bump,
                    duration_s,
                },
                kind,
            ),
            ..Self::hand(from, to, bump, duration_s)
        }
    }

    fn starting_with(self, at_start: Action) -> Self {
        Self { at_start, ..self }
    }

    fn ending_with(self, at_end: Action) -> Self {
        Self { at_end, ..self }
    }

    fn resting_near(self, rest_deg: [f64; 4]) -> Self {
        Self { rest_deg, ..self }
    }

    fn duration(&self) -> f64 {
        match &self.guide {
            Guide::Hand(m) | Guide::Object(m, _) => m.duration_s,
        }
    }
}

/// The scripted kinesthetic teacher of one scenario.
pub struct Teacher {
    scenario: Scenario,
    urdf: PathBuf,
    robot: Robot,
    chain: Chain,
    layout: SceneLayout,
}

impl Teacher {
    /// Loads the robot and lays out the demonstrated scene.
    pub fn new(scenario: &Scenario) -> Result<Self, TeachError> {
        let urdf = scenario.robot_path();
        let robot = Robot::from_file(&urdf)?;
        let chain = Chain::right_arm(&robot)?;
        let layout = SceneLayout::demonstrated(scenario.task, &scenario.scene);
        Ok(Self {
            scenario: scenario.clone(),
            urdf,
            robot,
            chain,
            layout,
        })
    }

    /// The scenario it teaches.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The demonstrated layout.
    pub fn layout(&self) -> &SceneLayout {
        &self.layout
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The arm chain (waist to hand point).
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// All demonstrations, in parallel; demonstration i uses the random stream ("teach", i), so
    /// the result does not depend on the thread count.
    pub fn demonstrate_all(&self) -> Result<Vec<Demonstration>, TeachError> {
        (1..=self.scenario.demonstrations.count)
            .into_par_iter()
            .map(|i| self.demonstrate(i))
            .collect()
    }

    /// The start posture of demonstration `index`: the ready posture plus Gaussian spread,
    /// redrawn until the hand is clear above the table and in front of the body.
    fn start_posture(&self, rng: &mut ChaCha8Rng) -> [f64; 4] {
        let spread = Normal::new(
            0.0,
            self.scenario.demonstrations.start_spread_rad.max(1e-12),
        )
        .expect("valid");
        let clear_z = self.layout.board_top() + 0.08;
        for _ in 0..1000 {
            let mut q = [0.0; 4];
            for k in 0..4 {
                let [lo, hi] = self.chain.limits()[k];
                q[k] = (READY_DEG[k].to_radians() + spread.sample(rng)).clamp(lo + 0.05, hi - 0.05);
            }
            let p = to_world(&self.chain.position(&q));
            if p.z > clear_z && p.x > 0.03 && p.y < 0.0 {
                return q;
            }
        }
        READY_DEG.map(f64::to_radians)
    }

    fn jitter(rng: &mut ChaCha8Rng, sd: f64) -> Vector3<f64> {
        let n = Normal::new(0.0, sd.max(1e-12)).expect("valid");
        Vector3::new(n.sample(rng), n.sample(rng), n.sample(rng))
    }

    /// How the demonstrator takes hold of the task's object.
    fn grip(&self) -> Grip {
        match self.scenario.task {
            Task::Chess => Grip {
                object: ObjectKind::Queen,
                grasp_offset: Vector3::new(-0.011, 0.0, 0.015),
                pre_offset: Vector3::new(0.0, 0.0, 0.03),
            },
            Task::Sugar => Grip {
                object: ObjectKind::Sugar,
                grasp_offset: Vector3::new(-0.007, 0.0, 0.012),
                pre_offset: Vector3::new(0.0, 0.0, 0.03),
            },
        }
    }

    /// The points the script takes the arm through in `layout` (world frame, no jitter), each
    /// with the posture the IK's null space pulls towards there: the hand above the object and
    /// at the grasp, then the held object's centre at the goal (chess), or lifted and at the
    /// mouth (sugar).
    fn waypoints(&self, layout: &SceneLayout) -> Vec<Waypoint> {
        let g = self.grip();
        let c = layout.object_center(g.object);
        let grasp = c + g.grasp_offset;
        let mut out = vec![
            Waypoint::Hand(grasp + g.pre_offset, REST_DEG),
            Waypoint::Grasp(grasp, c, REST_DEG),
        ];
        match self.scenario.task {
            Task::Chess => out.push(Waypoint::Object(layout.chess_goal(), REST_DEG)),
            Task::Sugar => {
                out.push(Waypoint::Object(c + LIFT_M, REST_DEG));
                out.push(Waypoint::Object(layout.goal_marker(&self.robot), MOUTH_DEG));
            }
        }
        out
    }

    /// Whether the arm can take its hand through every waypoint of `layout` in the script's
    /// order, inside its joint limits ([`Self::reach_postures`]).
    pub fn reachable(&self, layout: &SceneLayout) -> bool {
        self.reach_postures(layout).is_some()
    }

    /// The postures (rad) that take the arm through every waypoint of `layout` in the script's
    /// order, inside the joint limits, or `None` if one is out of reach: damped least-squares IK
    /// from the ready posture to the first waypoint, then from each solution to the next (as the
    /// arm moves it stays in the branch it came from), each within 0.5 mm, with the waypoint's
    /// rest posture. Once grasped, the point brought to the goal is the object's centre, held
    /// where the grasp put it in the hand: it turns with the hand, which a 4-joint arm cannot
    /// keep level. A demonstrator sets the task up where the robot can do it, and knows how the
    /// arm gets there.
    pub fn reach_postures(&self, layout: &SceneLayout) -> Option<Vec<[f64; 4]>> {
        let ik = IkParams::default();
        let mut q = READY_DEG.map(f64::to_radians).to_vec();
        let mut holding: Option<Chain> = None;
        let mut out = Vec::new();
        for w in self.waypoints(layout) {
            let (point, rest_deg) = w.point_and_rest();
            let chain = match (&w, &holding) {
                (Waypoint::Object(..), Some(held)) => held,
                _ => &self.chain,
            };
            let rest = rest_deg.map(f64::to_radians);
            let target = to_base(&point);
            let (solved, left) = solve_position(chain, &q, &target, &rest, &ik, 3000);
            if left >= 5e-4 {
                return None;
            }
            q = solved;
            if let Waypoint::Grasp(hand, object, _) = w {
                // The object's centre in the tip frame at the grasp (the base only translates).
                let tip = self.chain.tip_pose(&q);
                holding = Some(
                    self.chain
                        .with_tip_offset(&(tip.rotation.inverse() * (object - hand))),
                );
            }
            out.push([q[0], q[1], q[2], q[3]]);
        }
        Some(out)
    }

    /// The script: task-space phases from the start hand position. Near the mouth the null
    /// space pulls towards the posture that reaches it (`reach`, from [`Self::reach_postures`];
    /// without one, the HOAP-2 figures' mouth posture).
    fn script(
        &self,
        layout: &SceneLayout,
        start: Vector3<f64>,
        reach: Option<&[[f64; 4]]>,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Phase> {
        let d = &self.scenario.demonstrations;
        let mut rng2 = seed::stream(self.scenario.seed, "teach-jitter", rng.random::<u64>());
        let mut dur =
            |base: f64| base * (1.0 + d.duration_spread * (2.0 * rng.random::<f64>() - 1.0));
        let Grip {
            object,
            grasp_offset,
            pre_offset,
        } = self.grip();
        // The demonstrator pauses while the gripper closes: longer on the sugar, which is picked
        // up, than on the queen, which is pushed on.
        let pause = match self.scenario.task {
            Task::Chess => 0.3,
            Task::Sugar => 0.6,
        };
        let (d_approach, d_descend, d_grasp) = (dur(1.3), dur(0.55), dur(pause));
        let c = layout.object_center(object);
        let grasp = c + grasp_offset + Self::jitter(&mut rng2, d.grasp_jitter_m);
        let pre = grasp + pre_offset + Self::jitter(&mut rng2, d.grasp_jitter_m * 3.0);
        let mut bump = Self::jitter(&mut rng2, d.approach_jitter_m);
        bump.z = bump.z.abs();
        let z = Vector3::zeros();
        let mut phases = vec![
            Phase::hand(start, pre, bump, d_approach),
            Phase::hand(pre, grasp, z, d_descend),
            Phase::hand(grasp, grasp, z, d_grasp).starting_with(Action::Close(object)),
        ];
        match self.scenario.task {
            Task::Chess => {
                // Pushed along the board: the queen's path stays 1 mm above its resting height,
                // so that it slides on its felt instead of being pressed into the board when the
                // hand's orientation changes (a 4-DOF arm cannot keep it).
                let skim = Vector3::new(0.0, 0.0, 0.001);
                let goal = layout.chess_goal()
                    + skim
                    + Self::jitter(&mut rng2, d.grasp_jitter_m)
                        .component_mul(&Vector3::new(1.0, 1.0, 0.0));
                phases.push(Phase::object(object, c + skim, goal, z, dur(1.3)));
                phases.push(Phase::object(object, goal, goal, z, 0.25).ending_with(Action::Open));
            }
            Task::Sugar => {
                let lift = c + LIFT_M;
                let mouth = layout.goal_marker(&self.robot);
                let near = mouth + Self::jitter(&mut rng2, d.grasp_jitter_m);
                let mut bring_bump = Self::jitter(&mut rng2, d.approach_jitter_m * 0.3);
                bring_bump.z = bring_bump.z.abs();
                phases.push(Phase::object(object, c, lift, z, dur(0.6)));
                let at_mouth = reach
                    .and_then(|p| p.last())
                    .map_or(MOUTH_DEG, |q| q.map(f64::to_degrees));
                phases.push(
                    Phase::object(object, lift, near, bring_bump, dur(1.3)).resting_near(at_mouth),
                );
                phases.push(Phase::object(object, near, near, z, 0.5).resting_near(at_mouth));
            }
        }
        phases
    }

    /// The layout of one demonstration: the demonstrated one with the goal (chess) or the head
    /// (sugar) placed with the scenario's spread, drawn again (up to 100 times, then the
    /// demonstrated layout itself) until the robot can reach every waypoint of the task
    /// ([`Self::reachable`]).
    fn demonstration_layout(&self, rng: &mut ChaCha8Rng) -> (SceneLayout, Option<Vec<[f64; 4]>>) {
        for _ in 0..100 {
            let layout = self.draw_layout(rng);
            if let Some(p) = self.reach_postures(&layout) {
                return (layout, Some(p));
            }
        }
        let p = self.reach_postures(&self.layout);
        (self.layout.clone(), p)
    }

    /// One draw of the demonstration's goal (chess) or head (sugar) placement.
    fn draw_layout(&self, rng: &mut ChaCha8Rng) -> SceneLayout {
        let d = &self.scenario.demonstrations;
        match self.scenario.task {
            Task::Chess => {
                let n = Normal::new(0.0, d.goal_spread_m.max(1e-12)).expect("valid");
                self.layout.shifted([n.sample(rng), n.sample(rng)])
            }
            Task::Sugar => {
                let n = Normal::new(0.0, d.head_spread_rad.max(1e-12)).expect("valid");
                let h = self.layout.head;
                let pan = self
                    .robot
                    .joint_limits("head_joint_1")
                    .unwrap_or([-1.0, 1.0]);
                let tilt = self
                    .robot
                    .joint_limits("head_joint_2")
                    .unwrap_or([-0.25, 1.0]);
                self.layout.with_head([
                    (h[0] + n.sample(rng)).clamp(pan[0], pan[1]),
                    (h[1] + n.sample(rng)).clamp(tilt[0], tilt[1]),
                ])
            }
        }
    }

    /// The goal marker of the task in the demonstrated layout.
    pub fn goal_marker(&self) -> Vector3<f64> {
        self.layout.goal_marker(&self.robot)
    }

    /// Whether a demonstration met its task: the object within `success_error_m` of its goal
    /// and the knight and bishop neither touched nor moved.
    pub fn met_task(&self, s: &DemoSummary) -> bool {
        s.final_error_m <= self.scenario.demonstrations.success_error_m
            && !s.obstacle_contact
            && !s.obstacles_moved
    }

    /// Demonstration `index` (1-based): the script run in physics and recorded by the sensors.
    /// As a human demonstrator would, the teacher redoes a demonstration that did not meet the
    /// task ([`Self::met_task`], or the hand never reached the object) with a fresh draw of its
    /// variation, up to `[demonstrations] max_redos` times; the count is kept in
    /// `summary.redone`. When every attempt fails, the last one is returned (its summary says
    /// why), or its error if it could not grasp.
    pub fn demonstrate(&self, index: usize) -> Result<Demonstration, TeachError> {
        let redos = self.scenario.demonstrations.max_redos;
        let mut last = None;
        for attempt in 0..=redos {
            match self.attempt(index, attempt) {
                Ok(mut d) => {
                    d.summary.redone = attempt;
                    if self.met_task(&d.summary) {
                        return Ok(d);
                    }
                    last = Some(Ok(d));
                }
                Err(e @ TeachError::GraspFailed { .. }) => last = Some(Err(e)),
                Err(e) => return Err(e),
            }
        }
        last.expect("at least one attempt")
    }

    /// One attempt at demonstration `index`: attempt 0 draws from the streams ("teach", index),
    /// a redo from its own streams; the board (or head) stays where it was for every attempt.
    fn attempt(&self, index: usize, attempt: usize) -> Result<Demonstration, TeachError> {
        let stream = index as u64 + ((attempt as u64) << 32);
        let mut rng = seed::stream(self.scenario.seed, "teach", stream);
        let (layout, reach) = self.demonstration_layout(&mut seed::stream(
            self.scenario.seed,
            "teach-layout",
            index as u64,
        ));
        let q0 = self.start_posture(&mut rng);
        let mut world = World::new(&self.urdf, &self.robot, &layout, q0, WorldParams::default())?;
        let phases = self.script(&layout, world.hand_point(), reach.as_deref(), &mut rng);
        let mut hand = Hand::new(self, &world, &phases, q0, &mut rng);
        let mut rec = Recorder::new(
            &world,
            &layout,
            &self.robot,
            &self.scenario.sensors,
            seed::stream(self.scenario.seed, "vision", stream),
        );
        // The first phase's posture starts where the arm is.
        let mut rest_prev: Vec<f64> = q0.to_vec();
        for phase in &phases {
            match phase.at_start {
                Action::Close(kind) => rec.close(&mut world, kind, index)?,
                Action::Open => world.open(),
                Action::None => {}
            }
            // The posture the null space pulls towards moves smoothly (minimum-jerk in time) from
            // the previous phase's to this one's, so that a change of posture (towards the mouth)
            // is a smooth swing of the elbow, not a jump that throws the hand off its path.
            let rest_to = hand.rest_posture(phase);
            let steps = (phase.duration() / hand.dt).round() as u64;
            for s in 0..steps {
                rec.sample_if_due(&world);
                let t_local = (s + 1) as f64 * hand.dt;
                let blend = MinimumJerk::shape(t_local / phase.duration());
                let rest: Vec<f64> = rest_prev
                    .iter()
                    .zip(&rest_to)
                    .map(|(a, b)| a + (b - a) * blend)
                    .collect();
                let target = hand.target(&world, phase, t_local);
                hand.move_towards(&mut world, &target, &rest);
                rec.step(&mut world);
                hand.track(&world, &target);
            }
            hand.t_phase_start += steps as f64 * hand.dt;
            rest_prev = rest_to;
            if phase.at_end == Action::Open {
                world.open();
            }
        }
        rec.hold_to_last_sample(&mut world, &hand.q_cmd);
        Ok(rec.finish(&world, index, hand.max_tracking))
    }
}

/// The demonstrator's hand on the arm: the script's target with its tremor, followed by damped
/// least squares with a null-space pull towards the posture the demonstrator prefers.
struct Hand<'a> {
    teacher: &'a Teacher,
    tremor: Tremor,
    /// The humeral rotation the demonstrator prefers (rad, added to each rest posture).
    habit: [f64; 4],
    /// The whole script's duration (s).
    total_s: f64,
    /// The teacher's loop period: one physics step (s).
    dt: f64,
    ik: IkParams,
    /// The commanded posture (rad).
    q_cmd: Vec<f64>,
    /// When the current phase started (s).
    t_phase_start: f64,
    /// Largest |hand - script target| so far (m).
    max_tracking: f64,
}

impl<'a> Hand<'a> {
    /// The hand for one attempt, its tremor and habit drawn from `rng`.
    fn new(
        teacher: &'a Teacher,
        world: &World,
        phases: &[Phase],
        q0: [f64; 4],
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let d = &teacher.scenario.demonstrations;
        let tremor = Tremor::new(d.tremor_m, rng);
        let habit = Normal::new(0.0, d.posture_spread_rad.max(1e-12)).expect("valid");
        // The habit is the humeral rotation the demonstrator prefers: the arm's redundant
        // degree of freedom (elbow swivel about the shoulder-hand line).
        let habit: [f64; 4] = [0.0, 0.0, habit.sample(rng), 0.0];
        let dt = world.dt_s();
        // Each call moves the posture by dt / (calls tau) of the way to the rest posture, and
        // no joint faster than its velocity limit.
        let ik = IkParams {
            posture_gain: dt / (IK_CALLS_PER_STEP as f64 * POSTURE_TIME_S),
            step_s: dt / IK_CALLS_PER_STEP as f64,
            ..IkParams::default()
        };
        Self {
            teacher,
            tremor,
            habit,
            total_s: phases.iter().map(Phase::duration).sum(),
            dt,
            ik,
            q_cmd: q0.to_vec(),
            t_phase_start: 0.0,
            max_tracking: 0.0,
        }
    }

    /// The rest posture of `phase` with the demonstrator's habit (rad).
    fn rest_posture(&self, phase: &Phase) -> Vec<f64> {
        phase
            .rest_deg
            .iter()
            .zip(&self.habit)
            .map(|(d, h)| d.to_radians() + h)
            .collect()
    }

    /// Where the hand point should be `t_local` into `phase` (world frame): on the phase's path,
    /// or where it puts the held object on it, plus the tremor.
    fn target(&self, world: &World, phase: &Phase, t_local: f64) -> Vector3<f64> {
        let on_path = match &phase.guide {
            Guide::Hand(m) => m.position(t_local),
            Guide::Object(m, kind) => {
                let obj = world
                    .object_pose(*kind)
                    .expect("present")
                    .translation
                    .vector;
                m.position(t_local) - (obj - world.hand_point())
            }
        };
        on_path
            + self
                .tremor
                .offset(self.t_phase_start + t_local, self.total_s)
    }

    /// One loop period: IK steps towards `target` near `rest`, commanded with the velocity
    /// that gets there in one period.
    fn move_towards(&mut self, world: &mut World, target: &Vector3<f64>, rest: &[f64]) {
        let target_base = to_base(target);
        let mut q_new = self.q_cmd.clone();
        for _ in 0..IK_CALLS_PER_STEP {
            q_new = dls_step(&self.teacher.chain, &q_new, &target_base, rest, &self.ik);
        }
        let qd: Vec<f64> = q_new
            .iter()
            .zip(&self.q_cmd)
            .map(|(a, b)| (a - b) / self.dt)
            .collect();
        self.q_cmd = q_new;
        let q = &self.q_cmd;
        world.command_arm([q[0], q[1], q[2], q[3]], [qd[0], qd[1], qd[2], qd[3]]);
    }

    /// Notes how far the hand is from where the script wanted it.
    fn track(&mut self, world: &World, target: &Vector3<f64>) {
        self.max_tracking = self.max_tracking.max((world.hand_point() - target).norm());
    }
}

/// What the sensors and the scene record during an attempt: the samples at the sensor rate,
/// every contact, the grasp, and the scene's outcome.
struct Recorder<'a> {
    log: SensorLog,
    spans: Vec<ContactSpan>,
    next_sample: usize,
    marker: Vector3<f64>,
    sensors: &'a Sensors,
    vision_rng: ChaCha8Rng,
    watch: SceneWatch,
    grasp_s: f64,
    grasp_offset: Vector3<f64>,
}

impl<'a> Recorder<'a> {
    fn new(
        world: &World,
        layout: &SceneLayout,
        robot: &Robot,
        sensors: &'a Sensors,
        vision_rng: ChaCha8Rng,
    ) -> Self {
        Self {
            log: SensorLog::default(),
            spans: Vec::new(),
            next_sample: 0,
            marker: layout.goal_marker(robot),
            sensors,
            vision_rng,
            watch: SceneWatch::start(world, layout),
            grasp_s: 0.0,
            grasp_offset: Vector3::zeros(),
        }
    }

    /// The physics step of `world` at which sensor sample `k` is taken.
    fn sample_step(&self, world: &World, k: usize) -> u64 {
        ((k as f64) * world.rate_hz() / self.sensors.rate_hz).round() as u64
    }

    /// Takes the sensors' sample if one is due at this step.
    fn sample_if_due(&mut self, world: &World) {
        if world.steps() == self.sample_step(world, self.next_sample) {
            self.log
                .sample(world, &self.marker, self.sensors, &mut self.vision_rng);
            self.next_sample += 1;
        }
    }

    /// Steps the world, keeping its contacts.
    fn step(&mut self, world: &mut World) {
        for c in world.step() {
            add_contact(&mut self.spans, c);
        }
    }

    /// Closes the gripper on `kind`, noting when and where it held the object.
    fn close(
        &mut self,
        world: &mut World,
        kind: ObjectKind,
        index: usize,
    ) -> Result<(), TeachError> {
        self.grasp_s = world.time_s();
        self.grasp_offset = world.offset_in_hand(kind).unwrap_or_default();
        if world.close(kind) {
            return Ok(());
        }
        let c = world.object_pose(kind).expect("present").translation.vector;
        Err(TeachError::GraspFailed {
            index,
            object: kind.name(),
            distance_m: (c - world.hand_point()).norm(),
        })
    }

    /// Holds the arm still at `q` until the next sensor instant, so the last sample is the
    /// final state.
    fn hold_to_last_sample(&mut self, world: &mut World, q: &[f64]) {
        while world.steps() <= self.sample_step(world, self.next_sample) {
            if world.steps() == self.sample_step(world, self.next_sample) {
                self.log
                    .sample(world, &self.marker, self.sensors, &mut self.vision_rng);
                break;
            }
            world.command_arm([q[0], q[1], q[2], q[3]], [0.0; 4]);
            self.step(world);
        }
    }

    /// Demonstration `index` as recorded, and what it achieved.
    fn finish(self, world: &World, index: usize, max_tracking_error_m: f64) -> Demonstration {
        let obstacle_contact = self
            .spans
            .iter()
            .any(|s| s.object.is_some_and(ObjectKind::is_obstacle));
        let log = self.log;
        let n = log.times.len();
        let summary = DemoSummary {
            index,
            duration_s: log.times[n - 1],
            samples: n,
            final_error_m: self.watch.object_error_m(world, &self.marker),
            obstacle_contact,
            obstacles_moved: self.watch.obstacles_moved(world),
            contacts: self.spans,
            max_tracking_error_m,
            grasp_s: self.grasp_s,
            grasp_offset_m: self.grasp_offset.into(),
            redone: 0,
        };
        let marker = self.marker;
        Demonstration {
            index,
            joints: Sequence::new(format!("theta_{index}"), log.times.clone(), log.joints, 4),
            hand: Sequence::new(format!("x_{index}"), log.times, log.hand, 3),
            frames: log.frames,
            goal_marker: [marker.x, marker.y, marker.z],
            summary,
        }
    }
}

/// What the sensors recorded, one entry per sensor instant.
#[derive(Default)]
struct SensorLog {
    times: Vec<f64>,
    joints: Vec<f64>,
    hand: Vec<f64>,
    frames: Vec<Frame>,
}

impl SensorLog {
    /// Reads the encoders (quantised) and the vision system (hand relative to `marker`, with
    /// noise from `rng`), and keeps the world state for recordings.
    fn sample(
        &mut self,
        world: &World,
        marker: &Vector3<f64>,
        sensors: &Sensors,
        rng: &mut ChaCha8Rng,
    ) {
        let t = world.time_s();
        let q = world.arm_positions();
        self.joints.extend(
            q.iter()
                .map(|v| quantize_encoder(*v, sensors.encoder_pulses_per_degree)),
        );
        let h = world.hand_point();
        self.hand
            .extend(vision_sample(&h, marker, sensors.vision_noise_m, rng).iter());
        self.times.push(t);
        self.frames.push(Frame::capture(world));
    }
}

fn add_contact(spans: &mut Vec<ContactSpan>, c: Contact) {
    match spans
        .iter_mut()
        .find(|s| s.link == c.link && s.other == c.other)
    {
        Some(s) => s.steps += 1,
        None => spans.push(ContactSpan {
            link: c.link,
            other: c.other,
            object: c.object,
            first_s: c.time_s,
            steps: 1,
        }),
    }
}
