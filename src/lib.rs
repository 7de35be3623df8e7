//! neurogen: evolves neural controllers for a simulated Khepera robot with a genetic algorithm
//! (the paper's model, `../shared/SPEC.md`), recording every run for the Rerun viewer.

pub mod app;
pub mod brain;
pub mod cli;
pub mod error;
pub mod figures;
pub mod ga;
pub mod log;
pub mod output;
pub mod rng;
pub mod sensors;
pub mod settings;
pub mod sim;
