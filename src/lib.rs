//! neurogen: evolves neural controllers for a simulated Khepera robot with a genetic algorithm
//! (the paper's model, every reading of it in `docs/model.md`), recording every run for the Rerun
//! viewer. This library is the one model behind the `neurogen` program.
//!
//! From the bottom up: [`spec`] (settings and environments, as read from files), [`sensors`]
//! (the sampled IR and light tables), [`brain`] (genomes and the nets they make), [`sim`] (a
//! Khepera's life, step by step), [`task`] (what is evolved: the Khepera's task, Kheperax's
//! mazes), [`ga`] (the algorithms that evolve genomes), [`run`] (a run and
//! its folder); with the `viewer` feature, [`scene`], [`log`] and [`figures`] draw them.
//!
//! Evolve, then evaluate a genome (as `examples/evolve.rs` does):
//!
//! ```no_run
//! # fn main() -> anyhow::Result<()> {
//! let mut settings = neurogen::spec::Settings::defaults()?;
//! settings.ga.generations = 15;
//! let task = neurogen::task::build(settings)?;
//! let evolution = neurogen::ga::evolve(&*task, &mut neurogen::ga::Unobserved);
//! let best = &evolution.last[0];
//! let test = neurogen::ga::final_test(&*task, &best.genome, best.index, 10);
//! println!("{:.3} over 10 test lives, {} killed", test.mean_fitness, test.kills);
//! # Ok(())
//! # }
//! ```
#![warn(missing_docs)]

#[cfg(feature = "viewer")]
mod app;
pub mod brain;
#[cfg(feature = "viewer")]
mod cli;
pub mod colormap;
pub mod error;
#[cfg(feature = "viewer")]
pub mod figures;
pub mod ga;
#[cfg(feature = "viewer")]
pub mod log;
pub mod output;
pub mod page;
pub mod rng;
pub mod run;
#[cfg(feature = "viewer")]
pub mod scene;
pub mod sensors;
pub mod sim;
pub mod spec;
pub mod task;

#[cfg(feature = "viewer")]
pub use app::run_program;
