//! neurogen: evolves neural controllers for a simulated Khepera robot with a genetic algorithm
//! (the paper's model, `../shared/SPEC.md`), recording every run for the Rerun viewer.

pub mod brain;
pub mod error;
#[cfg(feature = "viewer")]
pub mod figures;
pub mod ga;
#[cfg(feature = "viewer")]
pub mod log;
pub mod rng;
pub mod run;
#[cfg(feature = "viewer")]
pub mod scene;
pub mod sensors;
pub mod sim;
pub mod spec;
