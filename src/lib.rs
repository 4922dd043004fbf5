#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod atomic;
pub mod data;
pub mod learn;
pub mod seed;
