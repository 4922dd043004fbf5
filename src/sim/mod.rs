//! The rapier3d world: the HOAP-2 as a multibody loaded by rapier3d-urdf, fixed at its waist,
//! every joint held by a position motor and the right arm driven along a commanded trajectory;
//! the table, the chessboard with the white queen, black knight and bishop, or the sugar cube
//! (laid out by [`crate::scene`]). Stepping at [`WorldParams::dt_s`] (1000 Hz), grasping by a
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
