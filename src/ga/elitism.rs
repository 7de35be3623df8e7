//! Elitism (Table 1): "Copy the best individual to the next generation population without change".

use super::individual::Evaluated;
use crate::brain::Genome;

/// The best `count` of a ranked generation, carried over unchanged.
pub struct Elitism {
    /// How many are carried over (`ga.elitism`).
    pub count: usize,
}

impl Elitism {
    /// The genomes of the first `count` of `ranked` (best first), unchanged.
    pub fn elites(&self, ranked: &[Evaluated]) -> Vec<Genome> {
        ranked.iter().take(self.count).map(|e| e.genome.clone()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{LifeOutcome, Pose};

    #[test]
    fn the_best_are_kept_in_rank_order() {
        let ranked: Vec<Evaluated> = (0..5)
            .map(|i| Evaluated {
                genome: Genome(vec![i as f32]),
                start: Pose { x_mm: 0.0, y_mm: 0.0, heading_rad: 0.0 },
                outcome: LifeOutcome::default(),
                index: 4 - i,
            })
            .collect();
        assert_eq!(Elitism { count: 2 }.elites(&ranked), vec![Genome(vec![0.0]), Genome(vec![1.0])]);
        assert!(Elitism { count: 0 }.elites(&ranked).is_empty());
        assert_eq!(Elitism { count: 9 }.elites(&ranked).len(), 5);
    }
}
