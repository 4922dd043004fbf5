use super::{Context, Reproduction};
use crate::progress::Progress;
use crate::robot::Arm;
use crate::sim::{Frame, SceneWatch, SimError, World, WorldParams};
use nalgebra::{DVector, Vector3};
use rayon::prelude::*;
use serde::Serialize;

/// The timing and grip a replay takes from the demonstrations.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspPlan {
    /// Replay duration (s): the demonstrations' mean.
    pub duration_s: f64,
    /// Normalised time of the grasp: the demonstrations' mean.
    pub at: f64,
    /// Where the gripper holds the object's centre in the hand frame (m): the demonstrations'
    /// mean; `None` keeps it where it is when the gripper closes.
    pub offset_m: Option<[f64; 3]>,
    /// The gripper closes only if the object's centre is within this distance (m) of where the
    /// demonstrators held it (`offset_m`, in the hand frame; without it, of the hand point): its
    /// capture range. The miss at the grasp is reported.
    pub tolerance_m: f64,
}

/// What happened when a reproduced joint trajectory was run on the simulated robot.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PhysicsOutcome {
    /// Whether the gripper closed on the object.
    pub grasped: bool,
    /// Distance of the moved object's centre from the goal at the end (m), as the task's
    /// `[outcome] distance` measures it.
    pub object_error_m: f64,
    /// Whether an obstacle moved by more than 1 mm.
    pub obstacles_moved: bool,
    /// The obstacle that moved farthest (by its task name; `None` for a task without
    /// obstacles) and how far it moved (m).
    pub most_moved_obstacle: Option<String>,
    /// How far [`Self::most_moved_obstacle`] moved (m; 0 without obstacles).
    pub most_moved_m: f64,
    /// Hand-point-to-object-centre distance when the gripper closed (or at the closest approach
    /// in the grasp window if it did not) (m).
    pub grasp_distance_m: f64,
    /// How far the object's centre was from where the demonstrators held it, in the hand frame,
    /// when the gripper closed (or at the closest approach if it did not) (m).
    pub grasp_miss_m: f64,
    /// The capture range the miss is judged against (m): the gripper closes only within it
    /// (`[reproduction] grasp_tolerance_m`).
    pub grasp_tolerance_m: f64,
    /// Physics steps in which an arm link touched anything but the moved object (a fixture, an
    /// obstacle).
    pub contact_steps: u64,
    /// Replay duration (s).
    pub duration_s: f64,
    /// The world at 15 Hz through the replay and the settling after it (for the recording).
    #[serde(skip)]
    pub frames: Vec<Frame>,
}

/// A reproduction and, for the methods replayed in physics, how its replay went.
#[derive(Debug, Clone)]
pub struct Reproduced {
    /// The kinematic reproduction.
    pub reproduction: Reproduction,
    /// Its physics replay (`None` for the baselines, or without `[reproduction] physics`).
    pub physics: Option<PhysicsOutcome>,
}

impl std::borrow::Borrow<Reproduction> for Reproduced {
    fn borrow(&self) -> &Reproduction {
        &self.reproduction
    }
}

/// Rate at which a replay keeps the world state for the recording (Hz), the vision system's.
const FRAME_RATE_HZ: f64 = 15.0;

/// Replays every `(context id, context, reproduction)` of `items` in physics, in parallel,
/// outcomes in the order of `items` whatever the thread count. A replay is a deterministic
/// function of the context and the joint trajectory, so an item whose context id and
/// trajectory equal an earlier item's (the collision-aware reproduction wherever no clearance
/// constraint binds) takes that replay's outcome instead of running it again. `progress`
/// advances once per item: as its replay finishes, or, for a twin, when the outcomes are in.
pub fn replay_distinct(
    arm: &Arm,
    items: &[(usize, &Context, &Reproduction)],
    grasp: &GraspPlan,
    progress: &dyn Progress,
) -> Result<Vec<PhysicsOutcome>, SimError> {
    let twin: Vec<Option<usize>> = (0..items.len())
        .map(|i| (0..i).find(|&j| items[j].0 == items[i].0 && items[j].2.theta == items[i].2.theta))
        .collect();
    let run: Vec<usize> = (0..items.len()).filter(|&i| twin[i].is_none()).collect();
    let outcomes: Vec<PhysicsOutcome> = run
        .par_iter()
        .map(|&i| {
            let (_, ctx, rep) = items[i];
            let outcome = replay(arm, ctx, rep, grasp)?;
            progress.advance();
            Ok(outcome)
        })
        .collect::<Result<_, SimError>>()?;
    // Each item's own replay, or its first twin's (which ran: the earliest equal item is the
    // one found).
    Ok((0..items.len())
        .map(|i| {
            let j = match twin[i] {
                Some(j) => {
                    progress.advance();
                    j
                }
                None => i,
            };
            outcomes[run
                .binary_search(&j)
                .expect("the earliest of equal items ran")]
            .clone()
        })
        .collect())
}

/// Runs `rep`'s joint trajectory in the rapier world of its context: the arm's motors follow
/// theta'(t) linearly interpolated at the world's rate over `duration_s`; in the window
/// the task's grasp window (`[replay] grasp_window`, normalised time around the demonstrations'
/// mean grasp time), the gripper closes when the object is closest to where the demonstrators' grip held it
/// (in the hand frame), if within the plan's capture range, and centres it there;
/// the object is released at the end if the task's script releases it.
pub fn replay(
    arm: &Arm,
    ctx: &Context,
    rep: &Reproduction,
    grasp: &GraspPlan,
) -> Result<PhysicsOutcome, SimError> {
    let duration_s = grasp.duration_s;
    let q0 = &rep.theta[0];
    let rule = &ctx.layout.task.def.replay;
    let mut gripper = Gripper::new(grasp, rule.grasp_window);
    // The world's own check is on the hand-point distance; the plan's capture range is judged
    // by the gripper, against the demonstrated grip.
    let params = WorldParams {
        grasp_tolerance_m: grasp.tolerance_m + gripper.grip.map_or(0.0, |g| g.norm()),
        ..WorldParams::default()
    };
    let mut world = World::new(arm, &ctx.layout, q0.as_slice(), params)?;
    let watch = SceneWatch::start(&world, &ctx.layout);
    let object = watch.object();
    let steps = (duration_s * world.rate_hz()).round().max(1.0) as usize;
    let mut frames = FrameKeeper::new(&world);
    let mut contact_steps = 0;
    for s in 0..steps {
        let u = (s + 1) as f64 / steps as f64;
        let (q, qd) = arm_command(&rep.theta, u, duration_s);
        world.command_arm(q.as_slice(), qd.as_slice());
        gripper.consider(&mut world, object, u, 1.0 / steps as f64);
        let contacts = world.step();
        contact_steps += u64::from(contacts.iter().any(|c| c.object != Some(object)));
        frames.keep(&world);
    }
    if ctx.layout.task.releases() {
        world.open();
    }
    let last = &rep.theta[rep.theta.len() - 1];
    let still = vec![0.0; last.len()];
    let settle_steps = (rule.settle_s * world.rate_hz()).round() as usize;
    for _ in 0..settle_steps {
        world.command_arm(last.as_slice(), &still);
        world.step();
        frames.keep(&world);
    }
    let (grasp_miss_m, grasp_distance_m) = gripper.miss();
    let moved = watch.most_moved_obstacle(&world, &ctx.layout);
    Ok(PhysicsOutcome {
        grasped: gripper.grasped,
        object_error_m: watch.object_error_m(&world, &ctx.goal),
        obstacles_moved: watch.obstacles_moved(&world),
        most_moved_m: moved.as_ref().map_or(0.0, |(_, d)| *d),
        most_moved_obstacle: moved.map(|(n, _)| n),
        grasp_distance_m,
        grasp_miss_m,
        grasp_tolerance_m: grasp.tolerance_m,
        contact_steps,
        duration_s,
        frames: frames.frames,
    })
}

/// The arm's command at normalised time `u` of a replay lasting `duration_s`: the posture
/// linearly interpolated in `theta` (the reproduction's samples, evenly spaced in time) and its
/// velocity along that segment.
fn arm_command(theta: &[DVector<f64>], u: f64, duration_s: f64) -> (DVector<f64>, DVector<f64>) {
    let n = theta.len();
    let pos = u * (n - 1) as f64;
    let k = (pos.floor() as usize).min(n - 2);
    let w = pos - k as f64;
    let (a, b) = (&theta[k], &theta[k + 1]);
    let q = a + (b - a) * w;
    let qd = (b - a) * ((n - 1) as f64 / duration_s);
    (q, qd)
}

/// The replay's gripper: closes once, in the grasp window, at the closest approach of the
/// object to the demonstrated grip within the capture range.
struct Gripper {
    /// Where the demonstrators held the object's centre in the hand frame.
    grip: Option<Vector3<f64>>,
    tolerance_m: f64,
    /// The grasp window in normalised time.
    window: [f64; 2],
    grasped: bool,
    prev_miss: f64,
    /// (miss, hand distance) at the closest approach so far.
    closest: (f64, f64),
    /// (miss, hand distance) when the gripper closed.
    at_grasp: (f64, f64),
}

impl Gripper {
    /// The gripper of plan `grasp`, closing within `window` (normalised time relative to the
    /// plan's grasp time).
    fn new(grasp: &GraspPlan, window: [f64; 2]) -> Self {
        Self {
            grip: grasp.offset_m.map(Vector3::from),
            tolerance_m: grasp.tolerance_m,
            window: [grasp.at + window[0], grasp.at + window[1]],
            grasped: false,
            prev_miss: f64::INFINITY,
            closest: (f64::INFINITY, f64::NAN),
            at_grasp: (f64::NAN, f64::NAN),
        }
    }

    /// At normalised time `u` (steps of `du`): closes the gripper on `object` as soon as it is
    /// within reach in the window around the demonstrated grasp time (the user's "close" of the
    /// paper's hard-coded gripper), at the closest approach: within reach and no longer getting
    /// closer (or at the window's end).
    fn consider(&mut self, world: &mut World, object: usize, u: f64, du: f64) {
        if self.grasped || u < self.window[0] || u > self.window[1] {
            return;
        }
        let distance = (world
            .object_pose(object)
            .expect("present")
            .translation
            .vector
            - world.hand_point())
        .norm();
        let miss = match self.grip {
            Some(g) => (world.offset_in_hand(object).expect("present") - g).norm(),
            None => distance,
        };
        let last = u + du > self.window[1];
        if miss < self.closest.0 {
            self.closest = (miss, distance);
        }
        if miss < self.tolerance_m && (miss >= self.prev_miss || last) {
            self.grasped = world.close_at(object, self.grip);
            self.at_grasp = (miss, distance);
        }
        self.prev_miss = miss;
    }

    /// (miss, hand distance) when the gripper closed, or at the closest approach if it did not.
    fn miss(&self) -> (f64, f64) {
        if self.grasped {
            self.at_grasp
        } else {
            self.closest
        }
    }
}

/// Keeps the world state at [`FRAME_RATE_HZ`] for the recording.
struct FrameKeeper {
    frames: Vec<Frame>,
}

impl FrameKeeper {
    fn new(world: &World) -> Self {
        Self {
            frames: vec![Frame::capture(world)],
        }
    }

    /// Keeps `world`'s state if a frame is due.
    fn keep(&mut self, world: &World) {
        let due = (self.frames.len() as f64 * world.rate_hz() / FRAME_RATE_HZ).round();
        if world.steps() as f64 >= due {
            self.frames.push(Frame::capture(world));
        }
    }
}
