//! Mutation: random gene resetting (Table 1) and creep mutation.

use rand::Rng;

use crate::brain::Genome;
use crate::rng::SimRng;
use crate::spec::{GaSettings, MutationKind};

/// Changes a child's genes in place, drawing from the child's own stream.
pub trait Mutation: Send + Sync {
    /// Mutates `g` in place.
    fn mutate(&self, g: &mut Genome, rng: &mut SimRng);
}

/// The mutation the settings name, at `probability` per gene (the run's, or a seeded
/// population's own).
pub fn mutation(ga: &GaSettings, probability: f32) -> Box<dyn Mutation> {
    match ga.mutation {
        MutationKind::Reset => Box::new(Reset { probability, min: ga.reset_min, max: ga.reset_max }),
        MutationKind::Creep => Box::new(Creep { probability, step: ga.creep_step }),
    }
}

/// Each gene, with probability `probability`, is replaced by a uniform draw in `[min, max)`.
pub struct Reset {
    /// The chance, per gene, that it is reset.
    pub probability: f32,
    /// The lower end of the reset range (`ga.reset_min`).
    pub min: f32,
    /// The upper end of the reset range, excluded (`ga.reset_max`).
    pub max: f32,
}

impl Mutation for Reset {
    fn mutate(&self, g: &mut Genome, rng: &mut SimRng) {
        for v in &mut g.0 {
            if rng.random::<f32>() < self.probability {
                *v = self.min + rng.random::<f32>() * (self.max - self.min);
            }
        }
    }
}

/// Each gene, with probability `probability`, moves by a uniform step in `[-step, step)`.
pub struct Creep {
    /// The chance, per gene, that it moves.
    pub probability: f32,
    /// The largest move (`ga.creep_step`).
    pub step: f32,
}

impl Mutation for Creep {
    fn mutate(&self, g: &mut Genome, rng: &mut SimRng) {
        for v in &mut g.0 {
            if rng.random::<f32>() < self.probability {
                *v += (rng.random::<f32>() * 2.0 - 1.0) * self.step;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brain::GENOME_LEN;
    use crate::rng::{Stream, stream};

    #[test]
    fn reset_changes_about_p_of_the_genes_to_values_in_range() {
        let mut rng = stream(21, &[Stream::Test as u64]);
        let m = Reset { probability: 0.1, min: -1.0, max: 1.0 };
        let (mut changed, mut negative) = (0, 0);
        for _ in 0..1000 {
            let mut g = Genome(vec![5.0; GENOME_LEN]);
            m.mutate(&mut g, &mut rng);
            for v in g.0 {
                if v != 5.0 {
                    changed += 1;
                    assert!((-1.0..1.0).contains(&v));
                    negative += usize::from(v < 0.0);
                }
            }
        }
        // 18000 genes at p = 0.1: 1800 expected.
        assert!((1600..2000).contains(&changed), "{changed}");
        assert!(negative > changed / 3, "the reset range reaches negative weights");
    }

    #[test]
    fn creep_moves_genes_by_at_most_one_step() {
        let mut rng = stream(22, &[Stream::Test as u64]);
        let m = Creep { probability: 0.5, step: 0.1 };
        let mut changed = 0;
        for _ in 0..1000 {
            let mut g = Genome(vec![0.3; GENOME_LEN]);
            m.mutate(&mut g, &mut rng);
            for v in g.0 {
                assert!((v - 0.3).abs() <= 0.1 + 1e-6);
                changed += usize::from(v != 0.3);
            }
        }
        assert!((8500..9500).contains(&changed), "{changed}");
    }
}
