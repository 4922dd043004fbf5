//! The rapier3d world: the robot loaded by rapier3d-urdf (collision meshes as their convex
//! hulls), its root fixed, every joint but the arm's locked at its posture and the arm (a
//! multibody of its own links) driven along a commanded trajectory by position motors;
//! the task's objects (fixtures fixed, the moved object and the obstacles loose; laid out by
//! [`crate::scene`]). Stepping at [`WorldParams::dt_s`] (1000 Hz), grasping by a
//! fixed joint, contacts reported; a run's outcome measured once ([`SceneWatch`]) for the
//! teacher and the replay alike.

mod error;
mod frame;
mod outcome;
mod world;

pub use error::SimError;
pub use frame::Frame;
pub use outcome::{OBSTACLE_MOVED_M, SceneWatch};
pub use world::{Contact, World, WorldParams, to_pose};
