//! The robot as kinematics: URDF loading (urdf-rs), kinematic chains between named links,
//! forward kinematics, the 3 x n position Jacobian and joint limits, in f64.

mod chain;
mod error;
mod ik;
mod model;

pub use chain::Chain;
pub use error::RobotError;
pub use ik::{IkParams, dls_step, dls_step_at, solve_position};
pub use model::{Geometry, Joint, JointKind, Link, Robot, Shape};

/// The four controlled joints of the right arm (paper section IV-A).
pub const RIGHT_ARM: [&str; 4] = [
    "rarm_joint_1",
    "rarm_joint_2",
    "rarm_joint_3",
    "rarm_joint_4",
];
