//! The scenario TOML: what to run. Schema, defaults, and validation whose errors name the file,
//! the field path and its line.

mod error;
mod schema;
mod validate;

pub use error::ScenarioError;
pub(crate) use schema::read_text;
pub use schema::{
    Checks, CostMapConfig, Demonstrations, Learning, NamedContext, Reproduction, RobotRef,
    Scenario, Sensors, TaskRef, one_line,
};
