//! The demonstrator's postures for a robot whose file gives none: found by inverse kinematics
//! from the task, so that one task file serves every arm. The ready posture puts the hand above
//! where the script begins (the task's pre-grasp point, raised into the start box), inside the
//! joint limits with a margin, in a branch of the arm's postures from which the script reaches
//! every waypoint; the rest posture the IK's null space keeps the arm near is the same posture.

use crate::robot::{Arm, IkParams, TeacherPostures, solve_position};
use crate::scene::SceneLayout;
use crate::task::Task;
use nalgebra::Vector3;

/// How far inside each joint's limits the found posture stays (rad), where the range allows.
const LIMIT_MARGIN_RAD: f64 = 0.1;

/// Where the found ready posture puts the hand (world, m): the demonstrated layout's pre-grasp
/// point, raised above it by twice the approach's length and at least to the start box's floor
/// by as much, its x and y moved inside the start box.
pub fn ready_target(task: &Task, arm: &Arm, layout: &SceneLayout) -> Vector3<f64> {
    let def = &task.def;
    let approach = Vector3::from(def.grip.approach_offset_m);
    let pre = layout.object_center(task.moved) + arm.grasp_offset_m + approach;
    let rise = 2.0 * approach.norm().max(1e-3);
    let (lo, hi) = (def.teacher.start_min_m, def.teacher.start_max_m);
    let inside = |k: usize, v: f64| {
        let pad = (0.1 * (hi[k] - lo[k])).min(rise);
        v.clamp(lo[k] + pad, hi[k] - pad)
    };
    Vector3::new(
        inside(0, pre.x),
        inside(1, pre.y),
        (pre.z + rise).max(lo[2] + rise),
    )
}

/// Starts of the search for a ready posture: the middle of the joints' ranges (each wrapped to
/// [-pi, pi]), a quarter and a half of the way to either end, then [`HALTON_STARTS`] points of a
/// Halton sequence over the ranges (deterministic, spread evenly: no seed is needed).
fn starts(limits: &[[f64; 2]]) -> Vec<Vec<f64>> {
    let pi = std::f64::consts::PI;
    let span = |[lo, hi]: [f64; 2]| (lo.max(-pi), hi.min(pi));
    let mut out: Vec<Vec<f64>> = [0.0, 0.25, -0.25, 0.5, -0.5]
        .iter()
        .map(|shift| {
            limits
                .iter()
                .map(|&l| {
                    let (lo, hi) = span(l);
                    0.5 * (lo + hi) + shift * 0.5 * (hi - lo)
                })
                .collect()
        })
        .collect();
    const PRIMES: [u32; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];
    for i in 1..=HALTON_STARTS {
        out.push(
            limits
                .iter()
                .enumerate()
                .map(|(k, &l)| {
                    let (lo, hi) = span(l);
                    lo + (hi - lo) * halton(i, PRIMES[k % PRIMES.len()])
                })
                .collect(),
        );
    }
    out
}

/// Points of the Halton sequence tried after the structured starts.
const HALTON_STARTS: u32 = 24;

/// The `i`-th element of the van der Corput sequence in `base`, in [0, 1).
fn halton(mut i: u32, base: u32) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= base as f64;
        r += f * (i % base) as f64;
        i /= base;
    }
    r
}

/// The hand within this distance of [`ready_target`] (m) makes a candidate ready posture.
const READY_TOLERANCE_M: f64 = 0.005;

/// Candidate postures found by IK, in the order they are to be tried: from each of [`starts`],
/// a solution that puts the hand within [`READY_TOLERANCE_M`] of [`ready_target`] once moved
/// inside the limits by [`LIMIT_MARGIN_RAD`]. Without one, the single closest. The demonstrator
/// takes the first candidate from which the script reaches every waypoint
/// ([`crate::teach::Teacher::new`]): a demonstrator stands ready in the branch of the arm's
/// postures the task needs.
pub fn candidate_postures(task: &Task, arm: &Arm, layout: &SceneLayout) -> Vec<TeacherPostures> {
    let chain = &arm.chain;
    let target = arm.to_base(&ready_target(task, arm, layout));
    let limits = chain.limits();
    let starts = starts(limits);
    let mid = &starts[0];
    let ik = IkParams::default();
    let inside = |q: &[f64]| -> Vec<f64> {
        q.iter()
            .zip(limits)
            .map(|(v, [lo, hi])| {
                let margin = LIMIT_MARGIN_RAD.min(0.25 * (hi - lo));
                v.clamp(lo + margin, hi - margin)
            })
            .collect()
    };
    let solved: Vec<(Vec<f64>, f64)> = starts
        .iter()
        .map(|start| {
            let (q, _) = solve_position(chain, start, &target, mid, &ik, 3000);
            let q = inside(&q);
            let left = (chain.tip_pose(&q).translation.vector - target).norm();
            (q, left)
        })
        .collect();
    let postures = |q: &[f64]| {
        let deg: Vec<f64> = q.iter().map(|v| v.to_degrees()).collect();
        TeacherPostures {
            ready_deg: deg.clone(),
            rest_deg: deg,
        }
    };
    let at_target: Vec<TeacherPostures> = solved
        .iter()
        .filter(|(_, left)| *left <= READY_TOLERANCE_M)
        .map(|(q, _)| postures(q))
        .collect();
    if !at_target.is_empty() {
        return at_target;
    }
    let closest = solved
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("starts tried");
    vec![postures(&closest.0)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;
    use crate::teach::Teacher;
    use std::path::Path;

    /// A shipped scenario and its robot with the robot file's postures taken away.
    fn without_postures(file: &str) -> (Scenario, Arm) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(file);
        let s = Scenario::from_file(&path).unwrap();
        let mut arm = s.arm().unwrap();
        arm.postures = None;
        (s, arm)
    }

    #[test]
    fn found_postures_put_the_hand_above_the_start_inside_the_limits_in_a_branch_that_does_the_task()
     {
        for file in ["panda_chess.toml", "trials/kinova_chess.toml"] {
            let (s, arm) = without_postures(file);
            let teacher = Teacher::with_arm(&s, arm).unwrap();
            let (task, arm, layout) = (teacher.task(), teacher.arm(), teacher.layout());
            let p = teacher.postures();
            assert_eq!(p.ready_deg, p.rest_deg);
            let q: Vec<f64> = p.ready_deg.iter().map(|v| v.to_radians()).collect();
            for (v, [lo, hi]) in q.iter().zip(arm.chain.limits()) {
                let margin = LIMIT_MARGIN_RAD.min(0.25 * (hi - lo)) - 1e-9;
                assert!(
                    *v >= lo + margin && *v <= hi - margin,
                    "{file}: {v} in [{lo}, {hi}]"
                );
            }
            let target = ready_target(task, arm, layout);
            let hand = arm.hand_world(&q);
            assert!(
                (hand - target).norm() <= READY_TOLERANCE_M,
                "{file}: {hand} vs {target}"
            );
            let (lo, hi) = (task.def.teacher.start_min_m, task.def.teacher.start_max_m);
            assert!(
                (0..3).all(|k| hand[k] > lo[k] && hand[k] < hi[k]),
                "{file}: {hand}"
            );
            assert!(
                teacher.reach_postures(layout).is_some(),
                "{file}: a waypoint out of reach"
            );
        }
    }

    #[test]
    fn a_robot_files_postures_are_taken_as_given() {
        let (s, mut arm) = without_postures("panda_chess.toml");
        let given = TeacherPostures {
            ready_deg: vec![0.0, -45.0, 0.0, -135.0, 0.0, 90.0, 45.0],
            rest_deg: vec![0.0, -40.0, 0.0, -130.0, 0.0, 90.0, 45.0],
        };
        arm.postures = Some(given.clone());
        assert_eq!(Teacher::with_arm(&s, arm).unwrap().postures(), &given);
    }

    #[test]
    fn the_halton_points_are_the_van_der_corput_fractions() {
        let base2: Vec<f64> = (1..=4).map(|i| halton(i, 2)).collect();
        assert_eq!(base2, [0.5, 0.25, 0.75, 0.125]);
        let base3: Vec<f64> = (1..=3).map(|i| halton(i, 3)).collect();
        assert!((base3[0] - 1.0 / 3.0).abs() < 1e-15 && (base3[2] - 1.0 / 9.0).abs() < 1e-15);
    }
}
