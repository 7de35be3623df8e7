//! The genetic algorithm of Table 1: one module per operator, and the generation loop.

mod crossover;
mod evolve;
mod init;
mod mutation;
mod selection;

pub use crossover::{Crossover, Eir, OnePoint};
pub use evolve::{
    Champion, Evaluated, Evolution, GenerationReport, GenerationStats, Observer, breed, evaluate,
    evaluate_population, evaluation_rng, evolve, evolve_from, initial_population, rank, select_champion,
    statistics, test_rng,
};
pub use init::random_genome;
pub use mutation::{Creep, Mutation, Reset};
pub use selection::{Selection, Truncation};
