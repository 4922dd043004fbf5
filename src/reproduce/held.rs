//! The point the collision-aware reproduction steers once the gripper holds the object: the
//! object's centre, not the hand point.
//!
//! The hand path x(t) of the demonstrations is the hand point's. While the hand carries an
//! object, the object sits at an offset `o` in the hand's frame, and where it ends is
//! `x + R(theta) o`: with a 4-joint arm, which cannot keep the hand's orientation, a context
//! that turns the hand carries the object away from where the hand point lands (a cube held
//! 15 mm from the hand point ended 16-21 mm off the cube it was set on at a cost map's edge:
//! docs/findings.md, "The held object's point"). After the grasp the collision-aware method
//! therefore minimises eq. 2 with x the held object's centre, and x_d(t) where the
//! demonstrated context's metric carries it: `x_d(t) + R(theta*(t)) o`, theta*(t) the minimum
//! of H(t) there ([`super::Optima`]). Where the hand keeps the orientation theta*(t) gives it
//! (the demonstrated context, to first order), the two are the same problem.

use super::Desired;
use crate::robot::{Arm, Chain};
use nalgebra::{DVector, Point3, Vector3};

/// The held object's centre as the point a reproduction steers after the grasp.
#[derive(Debug, Clone)]
pub struct HeldPoint {
    /// The first time step at or after the grasp (`Desired::grasp_at`).
    pub from: usize,
    /// The arm's chain with its tip at the held object's centre.
    pub chain: Chain,
    /// Where the held object's centre should be relative to the goal at each time step from
    /// `from` on (m): `x_d(t) + R(theta*(t)) o`, R the hand's orientation in the world.
    pub x_d: Vec<Vector3<f64>>,
}

impl HeldPoint {
    /// The held point of `desired` on `arm`, with theta*(t) `optima` of the demonstrated
    /// context; `None` when the desired trajectories say nothing of a grasp (no grasp time or
    /// no grip offset) or the grasp comes after the last time step.
    pub fn new(arm: &Arm, desired: &Desired, optima: &[DVector<f64>]) -> Option<Self> {
        let at = desired.grasp_at?;
        let offset = desired.held_offset_m?;
        let from = desired.times.iter().position(|&t| t >= at)?;
        // The grip is given in the hand link's frame; the chain's tip is the hand point.
        let local = arm
            .hand_point
            .inverse_transform_point(&Point3::from(offset))
            .coords;
        let x_d = (from..desired.len())
            .map(|k| {
                let tip = arm.chain.tip_pose(optima[k].as_slice());
                desired.x[k] + arm.base_pose.rotation * (tip.rotation * local)
            })
            .collect();
        Some(Self {
            from,
            chain: arm.chain.with_tip_offset(&local),
            x_d,
        })
    }

    /// The chain whose tip is steered at time step `k` and where it should be relative to the
    /// goal, if `k` is at or after the grasp.
    pub fn at(&self, k: usize) -> Option<(&Chain, &Vector3<f64>)> {
        k.checked_sub(self.from)
            .and_then(|i| self.x_d.get(i))
            .map(|x| (&self.chain, x))
    }

    /// The chain whose tip a reproduction steers at time step `k` of `desired`, and where that
    /// tip should be relative to the goal: the held object's centre once `held` has its grasp,
    /// else the hand point at x_d(t).
    pub fn steered<'a>(
        held: Option<&'a Self>,
        arm: &'a Arm,
        desired: &Desired,
        k: usize,
    ) -> (&'a Chain, Vector3<f64>) {
        match held.and_then(|h| h.at(k)) {
            Some((chain, x_d)) => (chain, *x_d),
            None => (&arm.chain, desired.x[k]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chess scene's desired trajectories with a grasp half-way and a grip offset.
    fn held(offset: Vector3<f64>) -> (Arm, crate::scene::SceneLayout, Desired, Vec<DVector<f64>>) {
        let (arm, layout) = crate::reproduce::chess_scene();
        let n = arm.dofs();
        let steps = 11;
        let theta: Vec<DVector<f64>> = (0..steps)
            .map(|k| DVector::from_fn(n, |i, _| 0.1 * (i + 1) as f64 * k as f64 / 10.0))
            .collect();
        let desired = Desired {
            times: (0..steps).map(|k| k as f64 / 10.0).collect(),
            w_theta: vec![nalgebra::DMatrix::identity(n, n); steps],
            x: (0..steps)
                .map(|k| Vector3::new(0.01 * k as f64, 0.0, 0.0))
                .collect(),
            w_x: vec![nalgebra::Matrix3::identity(); steps],
            theta: theta.clone(),
            duration_s: None,
            grasp_at: Some(0.45),
            held_offset_m: Some(offset),
            optima: None,
        };
        (arm, layout, desired, theta)
    }

    #[test]
    fn the_held_point_is_where_the_grip_puts_the_object_at_the_optimum() {
        // At theta*(t) the held chain's tip, moved to the goal's frame, is the hand point plus
        // the grip offset turned by the hand link's orientation: where the physics world's
        // fixed joint holds the object (hand link pose times the offset).
        let offset = Vector3::new(-0.007, 0.002, 0.013);
        let (arm, layout, desired, optima) = held(offset);
        let h = HeldPoint::new(&arm, &desired, &optima).expect("a grasp");
        let poser = layout.poser(&arm);
        assert_eq!(h.from, 5, "the first time at or after 0.45");
        assert_eq!(h.x_d.len(), 6);
        assert!(h.at(4).is_none());
        for (k, q) in optima.iter().enumerate().skip(5) {
            let q = q.as_slice();
            let hand_link = poser.link_poses(q)[arm.hand_link];
            let object = (hand_link * Point3::from(offset)).coords;
            let (chain, x_d) = h.at(k).expect("after the grasp");
            let tip = arm.to_world(&chain.position(q));
            assert!((tip - object).norm() < 1e-12, "{tip} vs {object}");
            // x_d(t) + R o: the object's offset from the hand point, added to x_d.
            let from_hand = object - arm.hand_world(q);
            assert!((x_d - (desired.x[k] + from_hand)).norm() < 1e-12);
        }
    }

    #[test]
    fn no_grasp_time_or_grip_means_no_held_point() {
        let (arm, _, mut desired, optima) = held(Vector3::zeros());
        desired.grasp_at = None;
        assert!(HeldPoint::new(&arm, &desired, &optima).is_none());
        let (arm, _, mut desired, optima) = held(Vector3::zeros());
        desired.held_offset_m = None;
        assert!(HeldPoint::new(&arm, &desired, &optima).is_none());
        let (arm, _, mut desired, optima) = held(Vector3::zeros());
        desired.grasp_at = Some(1.5);
        assert!(HeldPoint::new(&arm, &desired, &optima).is_none());
    }
}
