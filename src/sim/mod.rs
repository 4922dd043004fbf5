//! The rapier3d world: the HOAP-2 as a multibody loaded by rapier3d-urdf, fixed at its waist,
//! every joint held by a position motor and the right arm driven along a commanded trajectory;
//! the table, the chessboard with the white queen, black knight and bishop, or the sugar cube.
//! Stepping at 1000 Hz, grasping by a fixed joint, contacts reported.

mod error;
mod scene;
mod world;

pub use error::SimError;
pub use scene::{ObjectKind, SceneLayout, scene_shapes};
pub use world::{
    Contact, WAIST_HEIGHT_M, World, WorldParams, base_pose, standing_posture, to_pose,
};
