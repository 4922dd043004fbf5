//! The reachability reference of a context, independent of the learned weights: whether some
//! collision-free posture inside the joint limits puts the point a reproduction steers (the
//! hand point, or the held object's centre) where the task needs it at the end, and how far the
//! best such posture misses.

use super::CollisionChecker;
use super::{dynamic, fixed};
use crate::robot::{Arm, Chain, IkParams, dls_step_at};
use crate::scene::SceneLayout;
use nalgebra::{DVector, SVector, Vector3};

/// Settings of [`reach`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReachParams {
    /// A target counts as reached within this distance (m, default 0.005): half the 10 mm
    /// that reproductions over the map are judged by, so that a reachable cell leaves a
    /// reproduction room, and below the vision system's 5.8 mm per axis that located the
    /// demonstrations' own ends. At the sugar task's end the hand is a few millimetres from the
    /// face: a tolerance of 1 mm declares the demonstrated head pose itself out of reach.
    pub tolerance_m: f64,
    /// Starting postures of the search besides the caller's guesses (default 32).
    pub starts: usize,
    /// Largest number of IK steps from one start (default 150).
    pub iterations: usize,
}

impl Default for ReachParams {
    fn default() -> Self {
        Self {
            tolerance_m: 0.005,
            starts: 32,
            iterations: 150,
        }
    }
}

/// What the search found.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// A collision-free posture inside the joint limits puts the hand within
    /// `tolerance_m` of the target.
    pub reachable: bool,
    /// The distance from the target of the posture the search settled on (m): when reachable,
    /// the first collision-free one within `tolerance_m` (not the least miss possible);
    /// otherwise the closest collision-free one found, infinite when every posture tried
    /// collides.
    pub error: f64,
    /// That posture (rad, or m for a prismatic joint).
    pub posture: DVector<f64>,
}

/// The first primes, one Halton base per joint.
const PRIMES: [usize; crate::robot::MAX_DOFS] = [2, 3, 5, 7, 11, 13, 17, 19];

/// The `i`-th point of the Halton sequence in bases 2, 3, 5, 7, ... (the first N primes):
/// low-discrepancy points of the unit N-cube, the same on every run.
fn halton<const N: usize>(i: usize) -> [f64; N] {
    let radical = |mut n: usize, base: usize| {
        let (mut f, mut r) = (1.0, 0.0);
        while n > 0 {
            f /= base as f64;
            r += f * (n % base) as f64;
            n /= base;
        }
        r
    };
    std::array::from_fn(|k| radical(i + 1, PRIMES[k]))
}

/// Multi-start damped least-squares IK ([`dls_step`], the joint limits as a box) of `chain`'s
/// tip (the arm's chain, or one whose tip holds an object, [`super::HeldPoint`]) towards
/// `target` (world frame, m), each final posture tested with the collision checker against the
/// layout's scene and the robot's body. The starts are `guesses` (clamped into the limits),
/// then `p.starts` Halton points over the joint box; each pulls its null space towards itself,
/// so that the starts explore different branches. The search stops at the first
/// collision-free posture within `p.tolerance_m`.
pub fn reach(
    arm: &Arm,
    chain: &Chain,
    checker: &CollisionChecker,
    layout: &SceneLayout,
    target: &Vector3<f64>,
    guesses: &[DVector<f64>],
    p: &ReachParams,
) -> Reach {
    crate::with_dofs!(arm.dofs(), N => {
        reach_fixed::<N>(arm, chain, checker, layout, target, guesses, p)
    })
}

/// [`reach`] for a chain of N joints.
fn reach_fixed<const N: usize>(
    arm: &Arm,
    chain: &Chain,
    checker: &CollisionChecker,
    layout: &SceneLayout,
    target: &Vector3<f64>,
    guesses: &[DVector<f64>],
    p: &ReachParams,
) -> Reach {
    let target_base = arm.to_base(target);
    let ik = IkParams::default();
    let limits = chain.limits();
    let inner = |i: usize| {
        let m = ik.limit_margin_rad;
        [limits[i][0] + m, limits[i][1] - m]
    };
    let starts = guesses
        .iter()
        .map(|g| {
            let g = fixed::<N>(g);
            SVector::<f64, N>::from_fn(|i, _| g[i].clamp(inner(i)[0], inner(i)[1]))
        })
        .chain((0..p.starts).map(|s| {
            let u = halton::<N>(s);
            SVector::<f64, N>::from_fn(|i, _| {
                let [lo, hi] = inner(i);
                lo + (hi - lo) * u[i]
            })
        }));
    let poser = layout.poser(arm);
    let collides = |q: &SVector<f64, N>| {
        let poses = poser.link_poses(q.as_slice());
        !checker.check(0, &poses).is_empty()
    };
    // Keeps `q` as the best posture if it is collision-free; true when it also reaches.
    let accept = |best: &mut Reach, q: &[f64], left: f64| {
        let v = SVector::<f64, N>::from_column_slice(q);
        if collides(&v) {
            return false;
        }
        *best = Reach {
            reachable: left <= p.tolerance_m,
            error: left,
            posture: dynamic(&v),
        };
        best.reachable
    };
    let miss = |tip: &Vector3<f64>| (tip - target_base).norm();
    let mut best = Reach {
        reachable: false,
        error: f64::INFINITY,
        posture: DVector::zeros(N),
    };
    for start in starts {
        let rest: Vec<f64> = start.iter().copied().collect();
        let mut q = rest.clone();
        // The tip and its Jacobian at q: the miss, and the next step's linearisation.
        let mut at = chain.position_jacobian_fixed::<N>(&q);
        let mut left = miss(&at.0);
        let mut stalled = 0;
        let mut checked_inside = false;
        for _ in 0..p.iterations {
            if left < p.tolerance_m * 1e-3 || stalled >= 10 {
                break;
            }
            q = dls_step_at(chain, &q, &at, &target_base, &rest, &ik, None);
            at = chain.position_jacobian_fixed(&q);
            let now = miss(&at.0);
            // Progress below a micrometre per step for 10 steps: a limit or a singularity holds it.
            stalled = if left - now < 1e-6 { stalled + 1 } else { 0 };
            left = now;
            // The first posture inside the tolerance is tested at once: going on towards the
            // exact point may press the hand into the face or the table.
            if left <= p.tolerance_m && !checked_inside {
                checked_inside = true;
                if accept(&mut best, &q, left) {
                    return best;
                }
            }
        }
        if left < best.error && accept(&mut best, &q, left) {
            return best;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::chess_scene as setup;

    #[allow(unused_imports)]
    use nalgebra::{DMatrix, DVector, Matrix3x4, Matrix4, Vector4};

    #[test]
    fn halton_points_fill_the_cube_evenly() {
        // Every eighth of [0, 1] along each axis gets 16 +- 2 of the first 128 points.
        for axis in 0..4 {
            let mut bins = [0; 8];
            for i in 0..128 {
                bins[(halton::<4>(i)[axis] * 8.0) as usize] += 1;
            }
            assert!(
                bins.iter().all(|b| (14..=18).contains(b)),
                "{axis}: {bins:?}"
            );
        }
    }

    #[test]
    fn a_point_the_arm_was_at_is_reachable_and_one_beyond_its_length_is_not() {
        let (arm, layout) = setup();
        let chain = &arm.chain;
        let checker = CollisionChecker::new(&arm, &layout);
        // A collision-free posture in front of the robot, above the board.
        let q = Vector4::new(0.9, -0.3, -0.2, -1.0);
        let poses = layout.link_poses(&arm, q.as_slice());
        assert!(checker.check(0, &poses).is_empty());
        let at = arm.to_world(&chain.position(q.as_slice()));
        // From far-off starts only (no guess), the search finds a posture that puts the hand there.
        let r = reach(
            &arm,
            chain,
            &checker,
            &layout,
            &at,
            &[],
            &ReachParams::default(),
        );
        assert!(r.reachable && r.error <= 0.005, "{r:?}");
        let hand = arm.to_world(&chain.position(r.posture.as_slice()));
        assert!((hand - at).norm() <= 0.005);
        // 0.5 m beyond the upper arm's frame is far beyond the arm (0.201 m from the shoulder
        // joint to the hand point, the joint a few centimetres from that frame): the best miss
        // is at least the difference, less that offset.
        let shoulder = layout.link_poses(&arm, q.as_slice())
            [arm.robot.link_index("rarm_upper_arm").unwrap()]
        .translation
        .vector;
        // With an object held 15 mm from the hand point, the search puts the object's centre
        // (the held chain's tip) there, not the hand point.
        let held = chain.with_tip_offset(&Vector3::new(0.006, 0.005, -0.013));
        let at_held = arm.to_world(&held.position(q.as_slice()));
        let r = reach(
            &arm,
            &held,
            &checker,
            &layout,
            &at_held,
            &[],
            &ReachParams::default(),
        );
        assert!(r.reachable, "{r:?}");
        let object = arm.to_world(&held.position(r.posture.as_slice()));
        assert!((object - at_held).norm() <= 0.005);
        let far = shoulder + Vector3::new(0.5, 0.0, 0.0);
        let r = reach(
            &arm,
            chain,
            &checker,
            &layout,
            &far,
            &[],
            &ReachParams::default(),
        );
        assert!(!r.reachable && r.error >= 0.5 - 0.25, "{r:?}");
    }
}
