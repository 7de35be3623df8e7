//! The genetic algorithm of Table 1: one module per operator, the generation loop, and the
//! population's gene statistics.

mod crossover;
mod evolve;
mod genes;
mod init;
mod mutation;
mod nsga2;
mod selection;

pub use crossover::{Crossover, Eir, OnePoint};
pub use evolve::{
    Champion, Evaluated, Evolution, GenerationReport, GenerationStats, Observer, Pareto, breed, evaluate,
    evaluate_population, evaluation_rng, evolve, evolve_from, first_front, initial_population,
    objective_values, pareto, rank, select_champion, statistics, test_rng,
};
pub use genes::{GeneStats, gene_stats};
pub use init::random_genome;
pub use mutation::{Creep, Mutation, Reset};
pub use nsga2::{crowding, dominates, fronts};
pub use selection::{Selection, Truncation};
