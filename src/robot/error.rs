use std::path::PathBuf;
use thiserror::Error;

/// Why a robot description could not be used.
#[derive(Debug, Error)]
pub enum RobotError {
    /// The file could not be read.
    #[error("{}: cannot read the URDF: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// urdf-rs rejected the XML.
    #[error("{source_name}: not a valid URDF: {message}")]
    Parse {
        /// The file or source name.
        source_name: String,
        /// urdf-rs's message.
        message: String,
    },
    /// An element this crate does not model.
    #[error("{source_name}: {element} `{name}`: {message}")]
    Unsupported {
        /// The file.
        source_name: String,
        /// "joint" or "link".
        element: &'static str,
        /// Its name.
        name: String,
        /// What is unsupported and what to use instead.
        message: String,
    },
    /// The tree structure is broken.
    #[error("{source_name}: {message}")]
    Structure {
        /// The file.
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// A link or joint name that is not in the robot.
    #[error("no {element} named `{name}` in robot `{robot}` (nearest: {nearest})")]
    UnknownName {
        /// "link" or "joint".
        element: &'static str,
        /// The name asked for.
        name: String,
        /// The robot.
        robot: String,
        /// The robot's nearest names of that element ([`super::nearest_names`]).
        nearest: String,
    },
    /// The chain between two links is not a serial path from ancestor to descendant.
    #[error("no serial chain from `{from}` down to `{to}`: {message}")]
    NoChain {
        /// Base link.
        from: String,
        /// Tip link.
        to: String,
        /// Why.
        message: String,
    },
}
