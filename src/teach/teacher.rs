use super::{MinimumJerk, Tremor, quantize_encoder, vision_sample};
use crate::data::{Modality, Sequence};
use crate::robot::{
    Arm, Chain, IkParams, KeepAxis, Robot, RobotError, TeacherPostures, dls_step, dls_step_keeping,
    solve_position,
};
use crate::scenario::{Scenario, ScenarioError, Sensors};
use crate::scene::SceneLayout;
use crate::seed;
use crate::sim::{Contact, Frame, SceneWatch, SimError, World, WorldParams};
use crate::task::{GripAction, PointDef, PointFrame, Task, Vary};
use nalgebra::Vector3;

/// A waypoint counts as reached when the inverse kinematics brings the hand (or the held object)
/// within this distance of it (m).
const REACHED_M: f64 = 5e-4;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::Arc;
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
    /// The task does not fit the robot (a link or joint it names, the arm's reach).
    #[error(transparent)]
    Task(#[from] ScenarioError),
    /// The script could not grasp the object (the layout puts it out of reach).
    #[error(
        "demonstration {index}: the hand did not get within the grasp tolerance of the {object} ({distance_m:.4} m away); move it within the arm's reach"
    )]
    GraspFailed {
        /// Demonstration number (1-based).
        index: usize,
        /// The object.
        object: String,
        /// Hand-to-object distance at the grasp.
        distance_m: f64,
    },
}

/// How quickly the demonstrator settles the arm's redundant posture (the elbow's swivel) on the
/// one they prefer (s): the time constant of the null-space pull, about a human arm's corrective
/// movement time. A faster pull snaps the elbow across whenever the preferred posture's branch
/// changes (measured before: 8.5 rad/s swings, over the robot's 6 rad/s), which no one moving
/// a robot's arm by hand does.
const POSTURE_TIME_S: f64 = 0.2;
/// How much a radian of the kept hand axis's misalignment counts against a metre of the hand
/// point's tracking error in the teacher's IK (m/rad): 1 mm against 10 mrad.
const KEEP_AXIS_WEIGHT_M: f64 = 0.1;
/// IK steps per millisecond of the teacher's loop.
const IK_CALLS_PER_STEP: usize = 2;

/// A point the script takes the arm through, with the rest posture (deg) there.
enum Waypoint {
    /// The hand point at a place (world frame).
    Hand(Vector3<f64>, Vec<f64>),
    /// The hand point where it grasps, and the object's centre then.
    Grasp(Vector3<f64>, Vector3<f64>, Vec<f64>),
    /// The held object's centre at a place.
    Object(Vector3<f64>, Vec<f64>),
}

impl Waypoint {
    fn point_and_rest(&self) -> (Vector3<f64>, &[f64]) {
        match self {
            Self::Hand(p, r) | Self::Grasp(p, _, r) | Self::Object(p, r) => (*p, r),
        }
    }
}

/// How the demonstrator takes hold of the task's object.
struct Grip {
    /// The object (its index in the task's objects).
    object: usize,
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
    /// The loose object it touched (its index in the task's objects), if it was one.
    #[serde(skip)]
    pub object: Option<usize>,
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
    /// Distance of the moved object's centre from the goal at the end (m), as the task's
    /// `[outcome] distance` measures it.
    pub final_error_m: f64,
    /// Whether the arm touched an obstacle.
    pub obstacle_contact: bool,
    /// Whether an obstacle moved by more than 1 mm.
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
    /// Encoders: the arm's joint angles (rad) at the sensor rate, t in seconds from the start.
    pub joints: Sequence,
    /// Vision: `x1..x3`, the hand relative to the goal marker (m), same times.
    pub hand: Sequence,
    /// World state at the same times.
    pub frames: Vec<Frame>,
    /// The goal frame's origin, world frame.
    pub goal_marker: [f64; 3],
    /// Outcome.
    pub summary: DemoSummary,
    /// The arm's joints, the joint angles' signal names.
    pub joint_names: Vec<String>,
}

impl Demonstration {
    /// The signal names of modality `m` (CSV columns after `t`).
    pub fn columns(&self, m: Modality) -> Vec<String> {
        m.columns(&self.joint_names)
    }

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
    Object(MinimumJerk, usize),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Action {
    None,
    Close(usize),
    Open,
}

#[derive(Debug, Clone)]
struct Phase {
    guide: Guide,
    at_start: Action,
    at_end: Action,
    /// Posture (deg) the IK's null space pulls towards in this phase.
    rest_deg: Vec<f64>,
}

impl Phase {
    /// The hand point moves from `from` to `to` (detour `bump`) in `duration_s`, the null
    /// space pulling towards `rest_deg`.
    fn hand(
        from: Vector3<f64>,
        to: Vector3<f64>,
        bump: Vector3<f64>,
        duration_s: f64,
        rest_deg: Vec<f64>,
    ) -> Self {
        Self {
            guide: Guide::Hand(MinimumJerk {
                from,
                to,
                bump,
                duration_s,
            }),
            at_start: Action::None,
            at_end: Action::None,
            rest_deg,
        }
    }

    /// The held object's centre moves from `from` to `to` (detour `bump`) in `duration_s`.
    fn object(
        kind: usize,
        from: Vector3<f64>,
        to: Vector3<f64>,
        bump: Vector3<f64>,
        duration_s: f64,
        rest_deg: Vec<f64>,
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
            ..Self::hand(from, to, bump, duration_s, rest_deg)
        }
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
    task: Arc<Task>,
    arm: Arm,
    layout: SceneLayout,
    /// The demonstrator's ready and rest postures: the robot file's, or found from the task.
    postures: TeacherPostures,
}

impl Teacher {
    /// Loads the robot and lays out the demonstrated scene.
    pub fn new(scenario: &Scenario) -> Result<Self, TeachError> {
        Self::with_arm(scenario, scenario.arm()?)
    }

    /// The teacher of `scenario` demonstrating with `arm` (the scenario's robot, as
    /// [`Scenario::arm`] loads it, perhaps changed). Its postures are the robot file's or, when
    /// it gives none, the first of [`super::posture::candidate_postures`] from which the script
    /// reaches every waypoint of the demonstrated layout (else the one that misses least).
    pub fn with_arm(scenario: &Scenario, arm: Arm) -> Result<Self, TeachError> {
        let task = scenario.task();
        let layout = SceneLayout::demonstrated(task.clone());
        crate::task::reach_report(&task, &arm, &layout)?;
        crate::task::layout_report(&task, &layout, None)?;
        let given = arm.postures.clone();
        let candidates = match given {
            Some(p) => vec![p],
            None => super::posture::candidate_postures(&task, &arm, &layout),
        };
        let mut teacher = Self {
            scenario: scenario.clone(),
            task,
            arm,
            layout,
            postures: candidates[0].clone(),
        };
        if candidates.len() > 1 {
            teacher.postures = teacher.first_workable(&candidates).clone();
        }
        Ok(teacher)
    }

    /// Of `candidates` (found ready postures), the first from which the script reaches every
    /// waypoint of the demonstrated layout with the arm clear of the scene and of the robot's
    /// body there and at the ready posture itself; else the one that collides at fewest of
    /// those postures, then misses least.
    fn first_workable<'c>(&mut self, candidates: &'c [TeacherPostures]) -> &'c TeacherPostures {
        let checker = crate::reproduce::CollisionChecker::new(&self.arm, &self.layout);
        let mut best: Option<((bool, usize, f64), usize)> = None;
        for (i, p) in candidates.iter().enumerate() {
            self.postures = p.clone();
            // One walk of the script gives both: each waypoint's posture and its miss.
            let ready: Vec<f64> = p.ready_deg.iter().map(|v| v.to_radians()).collect();
            let (mut postures, mut miss) = (vec![ready], 0.0);
            self.walk_waypoints(&self.layout, |q, left| {
                postures.push(q.to_vec());
                if left > REACHED_M {
                    miss += left;
                }
                true
            });
            let collisions = postures
                .iter()
                .filter(|q| {
                    !checker
                        .check(0, &self.layout.link_poses(&self.arm, q))
                        .is_empty()
                })
                .count();
            let key = (miss > 0.0, collisions, miss);
            if best.as_ref().is_none_or(|(b, _)| key < *b) {
                best = Some((key, i));
            }
            if key == (false, 0, 0.0) {
                break;
            }
        }
        &candidates[best.expect("candidates").1]
    }

    /// The scenario it teaches.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The task it teaches.
    pub fn task(&self) -> &Arc<Task> {
        &self.task
    }

    /// The demonstrated layout.
    pub fn layout(&self) -> &SceneLayout {
        &self.layout
    }

    /// The robot and its arm.
    pub fn arm(&self) -> &Arm {
        &self.arm
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.arm.robot
    }

    /// The arm chain (base link to hand point).
    pub fn chain(&self) -> &Chain {
        &self.arm.chain
    }

    /// All demonstrations, in parallel; demonstration i uses the random stream ("teach", i), so
    /// the result does not depend on the thread count.
    pub fn demonstrate_all(&self) -> Result<Vec<Demonstration>, TeachError> {
        (1..=self.scenario.demonstrations.count)
            .into_par_iter()
            .map(|i| self.demonstrate(i))
            .collect()
    }

    /// The teacher's ready posture (deg).
    fn ready_deg(&self) -> &[f64] {
        &self.postures.ready_deg
    }

    /// The demonstrator's ready and rest postures (deg).
    pub fn postures(&self) -> &TeacherPostures {
        &self.postures
    }

    /// The start posture of demonstration `index`: the ready posture plus Gaussian spread,
    /// redrawn until the hand is inside the task's start box (`[teacher] start_min_m`,
    /// `start_max_m`: clear above the table, in front of the body).
    fn start_posture(&self, rng: &mut ChaCha8Rng) -> Vec<f64> {
        let spread = Normal::new(
            0.0,
            self.scenario.demonstrations.start_spread_rad.max(1e-12),
        )
        .expect("valid");
        let ready = self.ready_deg();
        let (lo_box, hi_box) = (
            self.task.def.teacher.start_min_m,
            self.task.def.teacher.start_max_m,
        );
        let chain = &self.arm.chain;
        for _ in 0..1000 {
            let mut q = vec![0.0; chain.dofs()];
            for (k, v) in q.iter_mut().enumerate() {
                let [lo, hi] = chain.limits()[k];
                *v = (ready[k].to_radians() + spread.sample(rng)).clamp(lo + 0.05, hi - 0.05);
            }
            let p = self.arm.hand_world(&q);
            if (0..3).all(|k| p[k] > lo_box[k] && p[k] < hi_box[k]) {
                return q;
            }
        }
        ready.iter().map(|v| v.to_radians()).collect()
    }

    fn jitter(rng: &mut ChaCha8Rng, sd: f64) -> Vector3<f64> {
        let n = Normal::new(0.0, sd.max(1e-12)).expect("valid");
        Vector3::new(n.sample(rng), n.sample(rng), n.sample(rng))
    }

    /// How the demonstrator takes hold of the task's object (`[grip]`).
    fn grip(&self) -> Grip {
        let g = &self.task.def.grip;
        Grip {
            object: self.task.moved,
            grasp_offset: self.arm.grasp_offset_m,
            pre_offset: Vector3::from(g.approach_offset_m),
        }
    }

    /// The posture (deg) the null space pulls towards by default: the robot's rest posture.
    fn rest_deg(&self) -> Vec<f64> {
        self.postures.rest_deg.clone()
    }

    /// The points the script takes the arm through in `layout` (world frame, no jitter), each
    /// with the posture the IK's null space pulls towards there: the end of every phase that
    /// moves (the grasp point where the gripper closes), in the script's order.
    fn waypoints(&self, layout: &SceneLayout) -> Vec<Waypoint> {
        let g = self.grip();
        let c = layout.object_center(g.object);
        let grasp = c + g.grasp_offset;
        let frames = Frames {
            layout,
            object: c,
            goal: layout.goal_marker(&self.arm),
            grasp,
            pre: grasp + g.pre_offset,
        };
        let mut out: Vec<Waypoint> = Vec::new();
        for phase in &self.task.def.phases {
            if phase.at_start == Some(GripAction::Close)
                && let Some(Waypoint::Hand(hand, rest)) = out.last()
            {
                let (hand, rest) = (*hand, rest.clone());
                *out.last_mut().expect("present") = Waypoint::Grasp(hand, c, rest);
            }
            if let Some(to) = &phase.to {
                let p = point(to, &frames);
                let rest = self.rest_deg();
                out.push(match phase.guide {
                    crate::task::Guide::Hand => Waypoint::Hand(p, rest),
                    crate::task::Guide::Object => Waypoint::Object(p, rest),
                });
            }
        }
        out
    }

    /// For each phase, the index of the waypoint ([`Self::waypoints`]) it ends at: every phase
    /// that moves adds one, a phase that holds ends at the one before it. Depends on the script
    /// alone, not on the layout.
    fn phase_ends(&self) -> Vec<usize> {
        let mut moved = 0usize;
        self.task
            .def
            .phases
            .iter()
            .map(|p| {
                moved += usize::from(p.to.is_some());
                moved.saturating_sub(1)
            })
            .collect()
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
    pub fn reach_postures(&self, layout: &SceneLayout) -> Option<Vec<Vec<f64>>> {
        let mut postures = Vec::new();
        self.walk_waypoints(layout, |q, left| {
            postures.push(q.to_vec());
            left < REACHED_M
        })
        .then_some(postures)
    }

    /// Each waypoint of the script in `layout` ([`Self::waypoints`]) that the arm cannot get
    /// its hand (or the held object) within `tolerance_m` of inside its joint limits, as
    /// [`Self::reach_postures`] tries them: the phase it ends and how far the IK's best posture
    /// misses it (m), each tried from the best posture for the one before.
    pub fn unreachable_waypoints(
        &self,
        layout: &SceneLayout,
        tolerance_m: f64,
    ) -> Vec<(String, f64)> {
        let names: Vec<&str> = self
            .task
            .def
            .phases
            .iter()
            .filter(|p| p.to.is_some())
            .map(|p| p.name.as_str())
            .collect();
        let mut misses = Vec::new();
        let mut k = 0;
        self.walk_waypoints(layout, |_, left| {
            if left > tolerance_m {
                misses.push((names.get(k).copied().unwrap_or("?").to_string(), left));
            }
            k += 1;
            true
        });
        misses
    }

    /// Walks the waypoints of `layout` as [`Self::reach_postures`] describes, calling `each`
    /// with every waypoint's solution and its miss (m); stops, returning false, when `each`
    /// does.
    fn walk_waypoints(
        &self,
        layout: &SceneLayout,
        mut each: impl FnMut(&[f64], f64) -> bool,
    ) -> bool {
        let ik = IkParams::default();
        let mut q: Vec<f64> = self.ready_deg().iter().map(|v| v.to_radians()).collect();
        let mut holding: Option<Chain> = None;
        for w in self.waypoints(layout) {
            let (point, rest_deg) = w.point_and_rest();
            let chain = match (&w, &holding) {
                (Waypoint::Object(..), Some(held)) => held,
                _ => &self.arm.chain,
            };
            let rest: Vec<f64> = rest_deg.iter().map(|v| v.to_radians()).collect();
            let target = self.arm.to_base(&point);
            let (solved, left) = solve_position(chain, &q, &target, &rest, &ik, 3000);
            q = solved;
            if !each(&q, left) {
                return false;
            }
            if let Waypoint::Grasp(hand, object, _) = w {
                // The object's centre in the tip frame at the grasp.
                let tip = self.arm.chain.tip_pose(&q);
                let in_base = self
                    .arm
                    .base_pose
                    .inverse_transform_vector(&(object - hand));
                holding = Some(
                    self.arm
                        .chain
                        .with_tip_offset(&(tip.rotation.inverse() * in_base)),
                );
            }
        }
        true
    }

    /// The script: the task's phases from the start hand position, with this demonstration's
    /// variation. Durations come from `rng` in phase order; the grasp and pre-grasp points'
    /// jitter, then each phase's end-point jitter and detour, from a stream of their own. A
    /// phase with `rest_reached` pulls towards the posture that reaches its end (`reach`,
    /// from [`Self::reach_postures`]; without one, the robot's rest posture).
    fn script(
        &self,
        layout: &SceneLayout,
        start: Vector3<f64>,
        reach: Option<&[Vec<f64>]>,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Phase> {
        let d = &self.scenario.demonstrations;
        let def = &self.task.def;
        let mut rng2 = seed::stream(self.scenario.seed, "teach-jitter", rng.random::<u64>());
        let durations: Vec<f64> = def
            .phases
            .iter()
            .map(|p| {
                if p.vary_duration {
                    p.duration_s * (1.0 + d.duration_spread * (2.0 * rng.random::<f64>() - 1.0))
                } else {
                    p.duration_s
                }
            })
            .collect();
        let Grip {
            object,
            grasp_offset,
            pre_offset,
        } = self.grip();
        let jitter = |rng: &mut ChaCha8Rng, scale: Option<f64>| {
            scale.map(|k| Self::jitter(rng, d.grasp_jitter_m * k))
        };
        let c = layout.object_center(object);
        let grasp = c + grasp_offset;
        let grasp = match jitter(&mut rng2, def.grip.jitter) {
            Some(j) => grasp + j,
            None => grasp,
        };
        let pre = grasp + pre_offset;
        let pre = match jitter(&mut rng2, def.grip.approach_jitter) {
            Some(j) => pre + j,
            None => pre,
        };
        let goal = layout.goal_marker(&self.arm);
        let frames = Frames {
            layout,
            object: c,
            goal,
            grasp,
            pre,
        };
        let ends = self.phase_ends();
        let mut prev = start;
        let mut phases = Vec::with_capacity(def.phases.len());
        for (i, p) in def.phases.iter().enumerate() {
            let raise = Vector3::from(p.raise_m);
            let from = match &p.from {
                Some(f) => point(f, &frames) + raise,
                None => prev,
            };
            let to = match &p.to {
                Some(t) => {
                    let mut to = point(t, &frames) + raise;
                    if let Some(j) = jitter(&mut rng2, t.jitter) {
                        to += j.component_mul(&Vector3::from(t.jitter_axes));
                    }
                    to
                }
                None => from,
            };
            let bump = match p.detour {
                Some(k) => {
                    let mut b = Self::jitter(&mut rng2, d.approach_jitter_m * k);
                    b.z = b.z.abs();
                    b
                }
                None => Vector3::zeros(),
            };
            let rest = match (p.rest_reached, reach.and_then(|r| r.get(ends[i]))) {
                (true, Some(q)) => q.iter().map(|v| v.to_degrees()).collect(),
                _ => self.rest_deg(),
            };
            let mut phase = match p.guide {
                crate::task::Guide::Hand => Phase::hand(from, to, bump, durations[i], rest),
                crate::task::Guide::Object => {
                    Phase::object(object, from, to, bump, durations[i], rest)
                }
            };
            phase.at_start = match p.at_start {
                Some(GripAction::Close) => Action::Close(object),
                Some(GripAction::Open) => Action::Open,
                None => Action::None,
            };
            if p.at_end == Some(GripAction::Open) {
                phase.at_end = Action::Open;
            }
            prev = to;
            phases.push(phase);
        }
        phases
    }

    /// The layout of one demonstration: the demonstrated one with what a context varies placed
    /// with the scenario's spread, drawn again (up to 100 times, then the demonstrated layout
    /// itself) until the robot can reach every waypoint of the task ([`Self::reachable`]).
    fn demonstration_layout(&self, rng: &mut ChaCha8Rng) -> (SceneLayout, Option<Vec<Vec<f64>>>) {
        for _ in 0..100 {
            let layout = self.draw_layout(rng);
            if let Some(p) = self.reach_postures(&layout) {
                return (layout, Some(p));
            }
        }
        let p = self.reach_postures(&self.layout);
        (self.layout.clone(), p)
    }

    /// One draw of the demonstration's placement: the goal with everything placed relative to
    /// it moved by the spread (the board set down anew), or the context's joints turned by it
    /// within their limits.
    fn draw_layout(&self, rng: &mut ChaCha8Rng) -> SceneLayout {
        let n = Normal::new(0.0, self.scenario.context_spread().max(1e-12)).expect("valid");
        let at = self.layout.context_coords();
        match self.task.def.context.vary {
            Vary::Goal => {
                let d = [n.sample(rng), n.sample(rng)];
                self.layout.with_goal_set_anew([at[0] + d[0], at[1] + d[1]])
            }
            Vary::Joints => {
                let joints = &self.task.def.context.joints;
                let limit = |k: usize| {
                    self.arm
                        .robot
                        .joint_limits(&joints[k])
                        .unwrap_or([f64::NEG_INFINITY, f64::INFINITY])
                };
                let (a, b) = (limit(0), limit(1));
                self.layout.with_joints([
                    (at[0] + n.sample(rng)).clamp(a[0], a[1]),
                    (at[1] + n.sample(rng)).clamp(b[0], b[1]),
                ])
            }
        }
    }

    /// The goal marker of the task in the demonstrated layout.
    pub fn goal_marker(&self) -> Vector3<f64> {
        self.layout.goal_marker(&self.arm)
    }

    /// Whether a demonstration met its task: the object within `success_error_m` of its goal
    /// and no obstacle touched or moved.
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
    /// a redo from its own streams; the placement stays what it was for every attempt.
    fn attempt(&self, index: usize, attempt: usize) -> Result<Demonstration, TeachError> {
        let stream = index as u64 + ((attempt as u64) << 32);
        let mut rng = seed::stream(self.scenario.seed, "teach", stream);
        let (layout, reach) = self.demonstration_layout(&mut seed::stream(
            self.scenario.seed,
            "teach-layout",
            index as u64,
        ));
        let q0 = self.start_posture(&mut rng);
        let params = WorldParams {
            grasp_tolerance_m: self.scenario.demonstrations.grasp_tolerance_m,
            ..WorldParams::default()
        };
        let mut world = World::new(&self.arm, &layout, &q0, params)?;
        let phases = self.script(&layout, world.hand_point(), reach.as_deref(), &mut rng);
        let mut hand = Hand::new(self, &world, &phases, &q0, &mut rng);
        let mut rec = Recorder::new(
            &world,
            &layout,
            &self.task,
            &self.arm,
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
    /// The posture the demonstrator prefers (rad, added to each rest posture): a habitual
    /// offset of the arm's redundant joints (`[robot] habit_joints`).
    habit: Vec<f64>,
    /// The hand axis the demonstrator keeps pointing one way (the robot's `keep_axis`).
    keep: Option<KeepAxis>,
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
        q0: &[f64],
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let d = &teacher.scenario.demonstrations;
        let tremor = Tremor::new(d.tremor_m, rng);
        let habit = Normal::new(0.0, d.posture_spread_rad.max(1e-12)).expect("valid");
        // The habit is the posture the demonstrator prefers along the arm's redundant degrees
        // of freedom (the HOAP-2's humeral rotation: the elbow's swivel about the
        // shoulder-hand line), one draw per habit joint in the order `[robot]` names them.
        let mut offsets = vec![0.0; q0.len()];
        for &k in &teacher.arm.habit_joints {
            offsets[k] = habit.sample(rng);
        }
        let habit = offsets;
        let dt = world.dt_s();
        // Each call moves the posture by dt / (calls tau) of the way to the rest posture, and
        // no joint faster than its velocity limit.
        let ik = IkParams {
            posture_gain: dt / (IK_CALLS_PER_STEP as f64 * POSTURE_TIME_S),
            step_s: dt / IK_CALLS_PER_STEP as f64,
            ..IkParams::default()
        };
        let keep = teacher.arm.keep_axis.as_ref().map(|k| KeepAxis {
            local: Vector3::from(k.axis).normalize(),
            towards: teacher
                .arm
                .base_pose
                .inverse_transform_vector(&Vector3::from(k.towards).normalize()),
            weight_m: KEEP_AXIS_WEIGHT_M,
        });
        Self {
            teacher,
            tremor,
            habit,
            keep,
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
        let target_base = self.teacher.arm.to_base(target);
        let mut q_new = self.q_cmd.clone();
        let chain = &self.teacher.arm.chain;
        for _ in 0..IK_CALLS_PER_STEP {
            q_new = match &self.keep {
                Some(keep) => dls_step_keeping(chain, &q_new, &target_base, rest, &self.ik, keep),
                None => dls_step(chain, &q_new, &target_base, rest, &self.ik),
            };
        }
        let qd: Vec<f64> = q_new
            .iter()
            .zip(&self.q_cmd)
            .map(|(a, b)| (a - b) / self.dt)
            .collect();
        self.q_cmd = q_new;
        let q = &self.q_cmd;
        world.command_arm(q, &qd);
    }

    /// Notes how far the hand is from where the script wanted it.
    fn track(&mut self, world: &World, target: &Vector3<f64>) {
        self.max_tracking = self.max_tracking.max((world.hand_point() - target).norm());
    }
}

/// What the sensors and the scene record during an attempt: the samples at the sensor rate,
/// every contact, the grasp, and the scene's outcome.
struct Recorder<'a> {
    task: &'a Task,
    log: SensorLog,
    spans: Vec<ContactSpan>,
    next_sample: usize,
    marker: Vector3<f64>,
    sensors: &'a Sensors,
    vision_rng: ChaCha8Rng,
    watch: SceneWatch,
    grasp_s: f64,
    grasp_offset: Vector3<f64>,
    /// The arm's joints (the joint-angle sequence's columns).
    joint_names: Vec<String>,
}

impl<'a> Recorder<'a> {
    fn new(
        world: &World,
        layout: &SceneLayout,
        task: &'a Task,
        arm: &Arm,
        sensors: &'a Sensors,
        vision_rng: ChaCha8Rng,
    ) -> Self {
        Self {
            joint_names: arm.joint_names().to_vec(),
            task,
            log: SensorLog::default(),
            spans: Vec::new(),
            next_sample: 0,
            marker: layout.goal_marker(arm),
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
    fn close(&mut self, world: &mut World, kind: usize, index: usize) -> Result<(), TeachError> {
        self.grasp_s = world.time_s();
        self.grasp_offset = world.offset_in_hand(kind).unwrap_or_default();
        if world.close(kind) {
            return Ok(());
        }
        let c = world.object_pose(kind).expect("present").translation.vector;
        Err(TeachError::GraspFailed {
            index,
            object: self.task.def.objects[kind].name.clone(),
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
            world.command_arm(q, &vec![0.0; q.len()]);
            self.step(world);
        }
    }

    /// Demonstration `index` as recorded, and what it achieved.
    fn finish(self, world: &World, index: usize, max_tracking_error_m: f64) -> Demonstration {
        let joint_names = self.joint_names.clone();
        let obstacle_contact = self
            .spans
            .iter()
            .any(|s| s.object.is_some_and(|i| self.task.is_obstacle(i)));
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
            joints: Sequence::new(
                format!("theta_{index}"),
                log.times.clone(),
                log.joints,
                self.joint_names.len(),
            ),
            hand: Sequence::new(format!("x_{index}"), log.times, log.hand, 3),
            frames: log.frames,
            goal_marker: [marker.x, marker.y, marker.z],
            summary,
            joint_names,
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

/// The frames a script point can be given in, in one layout: the moved object's resting
/// centre, the goal, the grasp and pre-grasp points, and the layout (for other objects).
struct Frames<'a> {
    layout: &'a SceneLayout,
    object: Vector3<f64>,
    goal: Vector3<f64>,
    grasp: Vector3<f64>,
    pre: Vector3<f64>,
}

/// Where a script point is in the world: its frame's origin in the layout (the moved object's
/// resting centre or the named object's, the goal, the grasp or pre-grasp point) plus its
/// offset.
fn point(p: &PointDef, frames: &Frames) -> Vector3<f64> {
    let Frames {
        layout,
        object: c,
        goal,
        grasp,
        pre,
    } = *frames;
    let named = p
        .object
        .as_deref()
        .and_then(|n| layout.task.def.object_index(n));
    let origin = match p.frame {
        PointFrame::World => Vector3::zeros(),
        PointFrame::Object => named.map_or(c, |i| layout.object_center(i)),
        PointFrame::Goal => goal,
        PointFrame::Grasp => grasp,
        PointFrame::PreGrasp => pre,
    };
    origin + Vector3::from(p.offset)
}
