//! The paper's GA (Table 1, Figure 2): ranked by fitness, the best carried over unchanged
//! (elitism), every other child bred from two parents drawn from the best `truncation` of the
//! population.

use super::archive::Archive;
use super::elitism::Elitism;
use super::individual::{Evaluated, by_fitness};
use super::search::SearchState;
use super::selection::{Selection, Truncation};
use super::strategy::{Breeder, Strategy};
use crate::brain::Genome;
use crate::spec::GaSettings;

/// The paper's GA: fitness ranking, elitism and truncation selection.
pub struct PaperGa {
    elitism: Elitism,
    selection: Truncation,
    population: usize,
    breeder: Breeder,
}

impl PaperGa {
    /// The paper's GA with the settings' elitism, truncation and population size, breeding with
    /// `breeder`.
    pub fn new(ga: &GaSettings, breeder: Breeder) -> PaperGa {
        PaperGa {
            elitism: Elitism { count: ga.elitism },
            selection: Truncation { fraction: ga.truncation },
            population: ga.population,
            breeder,
        }
    }
}

impl Strategy for PaperGa {
    /// Best first; ties keep population order.
    fn rank(&self, pop: Vec<Evaluated>) -> Vec<Evaluated> {
        by_fitness(pop)
    }

    fn breed(
        &self,
        seed: u64,
        generation: usize,
        ranked: &[Evaluated],
        _: Option<&Archive>,
        _: Option<&mut SearchState>,
    ) -> Vec<Genome> {
        let mut next = self.elitism.elites(ranked);
        for child in next.len()..self.population {
            let z = self.breeder.child(seed, generation, child, |rng| {
                &ranked[self.selection.select(ranked.len(), rng)].genome
            });
            next.push(z);
        }
        next
    }
}
