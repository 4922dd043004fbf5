//! The robot as kinematics: URDF loading (urdf-rs), kinematic chains between named links,
//! forward kinematics, the 3 x n position Jacobian and joint limits, in f64; collision meshes
//! as their convex hulls.

mod arm;
mod chain;
mod error;
mod ik;
mod mesh;
mod model;

pub use arm::{Arm, ArmError, ArmLoadError, ArmSpec, KeepAxisSpec, TeacherPostures};
pub use chain::{CONTINUOUS_RANGE_RAD, Chain};
pub use error::RobotError;
pub use ik::{IkParams, KeepAxis, dls_step, dls_step_at, dls_step_keeping, solve_position};
pub use mesh::{ConvexHull, MeshPaths, load_convex_hull};
pub use model::{Geometry, Joint, JointKind, Link, Robot, Shape};

/// The most controlled joints a chain may have: the numeric kernels (the reproduction's step,
/// the QPs, the IK) are built for every size from 1 to this, on the stack ([`with_dofs!`]).
pub const MAX_DOFS: usize = 8;

/// Evaluates `$body` with the const `$N` equal to `$dofs` (1 to [`MAX_DOFS`]): how a stage
/// written for a fixed number of joints (`SVector<f64, N>`, no allocation in its hot loops) is
/// run for the chain at hand.
///
/// # Panics
/// When `$dofs` is 0 or above [`MAX_DOFS`]; a [`Chain`] never has such a count.
#[macro_export]
macro_rules! with_dofs {
    ($dofs:expr, $N:ident => $body:expr) => {
        match $dofs {
            1 => {
                const $N: usize = 1;
                $body
            }
            2 => {
                const $N: usize = 2;
                $body
            }
            3 => {
                const $N: usize = 3;
                $body
            }
            4 => {
                const $N: usize = 4;
                $body
            }
            5 => {
                const $N: usize = 5;
                $body
            }
            6 => {
                const $N: usize = 6;
                $body
            }
            7 => {
                const $N: usize = 7;
                $body
            }
            8 => {
                const $N: usize = 8;
                $body
            }
            n => panic!(
                "a chain of {n} controlled joints: 1 to {} are supported",
                $crate::robot::MAX_DOFS
            ),
        }
    };
}

/// The (at most) three of `names` nearest `name` by [`edit_distance`], quoted and
/// comma-separated: how an error suggests what was meant.
pub fn nearest_names<'a>(name: &str, names: impl IntoIterator<Item = &'a str>) -> String {
    let mut by: Vec<(usize, &str)> = names
        .into_iter()
        .map(|n| (edit_distance(name, n), n))
        .collect();
    by.sort();
    by.iter()
        .take(3)
        .map(|(_, n)| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Levenshtein distance between two names: how the nearest link or joint names are found for
/// an error message.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}
