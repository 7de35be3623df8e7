//! The integration tests, in one binary: each module drives the library or the `neurogen`
//! binary the way a user would and checks what comes out.
// Tests fail by unwrapping, expecting and panicking, helpers included.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

mod bad_input;
mod beyond;
mod debugger;
mod docpaths;
mod evolve;
mod export;
mod generalise;
mod golden;
mod honest;
mod layers;
mod map_elites;
mod publish;
mod recording;
mod reproduce;
mod resume;
mod robot_log;
mod servers;
mod strategies;
mod studies;
mod trust;
mod web;
