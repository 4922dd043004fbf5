#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod atomic;
pub mod data;
pub mod learn;
pub mod pipeline;
pub mod progress;
pub mod qp;
pub mod record;
pub mod report;
pub mod reproduce;
pub mod robot;
pub mod scenario;
pub mod scene;
pub mod seed;
pub mod sim;
pub mod sweep;
pub mod task;
pub mod teach;
