//! What a recording keeps of the world at one instant.

use super::World;
use serde::Serialize;

/// The world state at one instant (a vision sample of a demonstration, a frame of a replay),
/// for recordings.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Frame {
    /// Time since the demonstration started (s).
    pub t_s: f64,
    /// True right-arm joint angles (rad).
    pub arm: Vec<f64>,
    /// World pose of each object: name, [x, y, z], quaternion [x, y, z, w].
    pub objects: Vec<(String, [f64; 3], [f64; 4])>,
    /// True hand point in the world frame (m).
    pub hand: [f64; 3],
}

impl Frame {
    /// The state of `world` now: time, true arm angles, every object's pose, the hand point.
    pub fn capture(world: &World) -> Self {
        let h = world.hand_point();
        let objects = world
            .object_kinds()
            .into_iter()
            .map(|k| {
                let p = world.object_pose(k).expect("present");
                let r = p.rotation.quaternion();
                (
                    world.object_name(k).to_string(),
                    [p.translation.x, p.translation.y, p.translation.z],
                    [r.i, r.j, r.k, r.w],
                )
            })
            .collect();
        Self {
            t_s: world.time_s(),
            arm: world.arm_positions(),
            objects,
            hand: [h.x, h.y, h.z],
        }
    }
}
