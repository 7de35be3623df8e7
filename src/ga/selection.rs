//! Parent selection: truncation (Table 1), and the binary tournament NSGA-II breeds with.

use rand::Rng;

use crate::rng::SimRng;

/// Picks a parent from a ranked population.
pub trait Selection: Send + Sync {
    /// A parent's rank (0 = best) among `population` ranked individuals.
    fn select(&self, population: usize, rng: &mut SimRng) -> usize;
}

/// Truncation selection: parents drawn uniformly from the best `fraction` of the population.
pub struct Truncation {
    /// The share of the ranked population parents come from (`ga.truncation`).
    pub fraction: f32,
}

impl Truncation {
    /// How many of `population` ranked individuals parents come from: `fraction` of them, rounded,
    /// at least 1.
    pub fn pool(&self, population: usize) -> usize {
        ((population as f32 * self.fraction).round() as usize).clamp(1, population)
    }
}

impl Selection for Truncation {
    fn select(&self, population: usize, rng: &mut SimRng) -> usize {
        rng.random_range(0..self.pool(population))
    }
}

/// A binary tournament on a ranked population: of two drawn at random, the better ranked.
pub struct Tournament;

impl Selection for Tournament {
    fn select(&self, population: usize, rng: &mut SimRng) -> usize {
        let (a, b) = (rng.random_range(0..population), rng.random_range(0..population));
        a.min(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Stream, stream};

    #[test]
    fn draws_only_and_all_of_the_top_quarter() {
        let mut rng = stream(3, &[Stream::Test as u64]);
        let t = Truncation { fraction: 0.25 };
        let mut counts = [0usize; 100];
        for _ in 0..10_000 {
            counts[t.select(100, &mut rng)] += 1;
        }
        assert!(counts[25..].iter().all(|c| *c == 0));
        // Uniform over 25 ranks: 400 each expected.
        assert!(counts[..25].iter().all(|c| (300..500).contains(c)), "{counts:?}");
    }
}
