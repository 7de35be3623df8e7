//! The steady-state GA of evorobotpy2 (`sss.py`, Nolfi): every generation the whole population is
//! evaluated again and ranked; its better half stays, and each of its worse half is replaced by a
//! copy of one of the better half with Gaussian noise added to every gene. docs/model.md names
//! each choice.

use super::archive::Archive;
use super::individual::{Evaluated, by_fitness};
use super::search::SearchState;
use super::strategy::Strategy;
use crate::brain::Genome;
use crate::rng::{Stream, standard_normal, stream};
use crate::spec::{GaSettings, MAX_GENE};

/// The steady-state GA over `ga.population` individuals (even).
pub struct Sss {
    mutation: f32,
    population: usize,
}

impl Sss {
    /// The steady-state GA of the settings' population and `ga.sss.mutation`.
    pub fn new(ga: &GaSettings) -> Sss {
        Sss { mutation: ga.sss.mutation, population: ga.population }
    }

    /// `parent` with the mutation's Gaussian noise added to every gene, child `child` of
    /// `generation` from its own stream.
    fn mutant(&self, seed: u64, generation: usize, child: usize, parent: &Genome) -> Genome {
        let mut rng = stream(seed, &[Stream::Breed as u64, generation as u64, child as u64]);
        Genome(
            parent
                .0
                .iter()
                .map(|g| (g + self.mutation * standard_normal(&mut rng)).clamp(-MAX_GENE, MAX_GENE))
                .collect(),
        )
    }
}

impl Strategy for Sss {
    /// Best first, as evorobotpy sorts (ties by place in the population).
    fn rank(&self, evaluated: Vec<Evaluated>) -> Vec<Evaluated> {
        by_fitness(evaluated)
    }

    /// As evorobotpy starts: every individual a copy of the task's first genome (the paper's
    /// random genes, Kheperax's initial MLP). The first generation's lives tell them apart.
    fn start(&self, _seed: u64, drawn: Vec<Genome>) -> (Vec<Genome>, Option<SearchState>) {
        let first = drawn.first().cloned().unwrap_or(Genome(Vec::new()));
        (vec![first; self.population], None)
    }

    /// The better half in rank order, then their mutants in the same order: the worse half's
    /// places taken by the better half's copies, as evorobotpy replaces them.
    fn breed(
        &self,
        seed: u64,
        generation: usize,
        ranked: &[Evaluated],
        _: Option<&Archive>,
        _: Option<&mut SearchState>,
    ) -> Vec<Genome> {
        let half = self.population / 2;
        let better: Vec<&Genome> = ranked.iter().take(half).map(|e| &e.genome).collect();
        let mutants = better.iter().enumerate().map(|(i, g)| self.mutant(seed, generation, half + i, g));
        better.iter().map(|g| (*g).clone()).chain(mutants).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{LifeOutcome, Pose};
    use crate::spec::{Algorithm, Settings};

    #[test]
    fn the_better_half_stays_and_its_mutants_replace_the_worse() {
        let mut ga = Settings::defaults().unwrap().ga;
        (ga.algorithm, ga.population, ga.sss.mutation) = (Algorithm::Sss, 6, 0.5);
        let sss = Sss::new(&ga);
        let (first, search) = sss.start(1, vec![Genome(vec![0.1, 0.2]), Genome(vec![9.0, 9.0])]);
        assert!(search.is_none() && first.len() == 6 && first.iter().all(|g| g.0 == [0.1, 0.2]));
        let origin = Pose { x_mm: 0.0, y_mm: 0.0, heading_rad: 0.0 };
        let pop: Vec<Evaluated> = [0.5, 0.9, 0.1, 0.7, 0.3, 0.2]
            .iter()
            .enumerate()
            .map(|(index, &f)| Evaluated {
                genome: Genome(vec![index as f32, -(index as f32)]),
                start: origin,
                outcome: LifeOutcome { fitness: f, ..LifeOutcome::default() },
                index,
            })
            .collect();
        let ranked = sss.rank(pop);
        let next = sss.breed(4, 2, &ranked, None, None);
        // Ranked 1 (0.9), 3 (0.7), 0 (0.5) stay, in that order; children 3, 4, 5 are their mutants.
        assert_eq!(next[..3].iter().map(|g| g.0[0]).collect::<Vec<_>>(), [1.0, 3.0, 0.0]);
        for (child, parent) in [(3usize, 1.0f32), (4, 3.0), (5, 0.0)] {
            let mut rng = stream(4, &[Stream::Breed as u64, 2, child as u64]);
            let want = [parent + 0.5 * standard_normal(&mut rng), -parent + 0.5 * standard_normal(&mut rng)];
            assert_eq!(next[child].0, want, "child {child}");
        }
    }
}
