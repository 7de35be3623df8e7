//! What evolution knows of an individual and a generation: the individual after its life, a
//! generation's statistics, a generation in objective space, a run's final best.

use serde::{Deserialize, Serialize};

use crate::brain::Genome;
use crate::sim::{LifeOutcome, Pose};

/// One individual after its life.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluated {
    pub genome: Genome,
    pub start: Pose,
    pub outcome: LifeOutcome,
    /// Its place in the population before ranking.
    pub index: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationStats {
    pub generation: usize,
    pub best: f64,
    pub mean: f64,
    pub worst: f64,
    pub best_individual: Evaluated,
}

/// A generation's individuals in objective space.
#[derive(Debug, Clone, PartialEq)]
pub struct Pareto {
    /// The objectives' names, in the points' order.
    pub names: Vec<String>,
    /// Each individual's objectives, in NSGA-II's order: the first front first.
    pub points: Vec<Vec<f32>>,
    /// How many of `points` are the first front.
    pub front: usize,
}

/// The final best of a run: the candidate with the best mean fitness over test lives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Champion {
    pub individual: Evaluated,
    /// Its rank in the last generation (0 = best single life).
    pub rank: usize,
    pub test_mean_fitness: f64,
    pub test_kills: usize,
    pub test_collisions: usize,
}

/// The generation's fitness: best (the first in rank order to have it), mean and worst. Ranked by
/// fitness (the paper's GA), the best is the first and the worst the last.
pub fn statistics(generation: usize, ranked: &[Evaluated]) -> GenerationStats {
    let n = ranked.len() as f64;
    let sum: f64 = ranked.iter().map(|e| e.outcome.fitness).sum();
    let mut best = &ranked[0];
    let mut worst = ranked[0].outcome.fitness;
    for e in &ranked[1..] {
        if e.outcome.fitness.total_cmp(&best.outcome.fitness).is_gt() {
            best = e;
        }
        if e.outcome.fitness.total_cmp(&worst).is_lt() {
            worst = e.outcome.fitness;
        }
    }
    GenerationStats {
        generation,
        best: best.outcome.fitness,
        mean: sum / n,
        worst,
        best_individual: best.clone(),
    }
}
