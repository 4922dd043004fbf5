//! The scripted kinesthetic teacher (paper sections II and IV-A): it moves the simulated right
//! arm through a task's script (its phases, [`crate::task`]) with human-like variation, and the
//! simulated sensors
//! record what the paper's HOAP-2 did: joint encoders at 1000 Hz (the scenario's pulses per degree),
//! downsampled to the 15 Hz of the vision system, which tracks the hand relative to the goal
//! marker with about 10 mm accuracy.

mod demo_set;
mod feasible;
mod motion;
mod posture;
mod sensors;
mod teacher;

pub use demo_set::DemoSet;
pub use feasible::{MapReach, check_layouts, map_reach};
pub use motion::{MinimumJerk, Tremor};
pub use posture::{candidate_postures, ready_target};
pub use sensors::{quantize_encoder, vision_sample};
pub use teacher::{ContactSpan, DemoSummary, Demonstration, TeachError, Teacher};
