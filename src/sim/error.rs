use thiserror::Error;

/// Why the world could not be built.
#[derive(Debug, Error)]
pub enum SimError {
    /// The robot description is not usable.
    #[error(transparent)]
    Robot(#[from] crate::robot::RobotError),
    /// rapier3d-urdf could not load the file.
    #[error("{path}: rapier3d-urdf cannot load it: {message}")]
    Urdf {
        /// The file.
        path: String,
        /// Its message.
        message: String,
    },
    /// A joint the scene turns (a context's) is missing from the URDF.
    #[error("the robot has no {what} `{name}`, which the task's context turns")]
    Missing {
        /// "link" or "joint".
        what: &'static str,
        /// Its name.
        name: String,
    },
}
