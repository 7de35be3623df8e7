//! The model's tests, which need only the library (`cargo test --no-default-features` runs them
//! too): the simulator's rules, the modular task, the sensor tables and the file readers.
// Tests fail by unwrapping, expecting and panicking, helpers included.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../common/sims.rs"]
mod common;

mod model;
mod modular;
mod reader_properties;
mod sensors;
