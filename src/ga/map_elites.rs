//! MAP-Elites (Mouret and Clune 2015, "Illuminating search spaces by mapping elites"): each
//! generation is a batch of `population` children, each bred from two elites drawn uniformly from
//! the archive, and every evaluated individual is offered to its cell.

use rand::Rng;

use super::archive::Archive;
use super::individual::{Evaluated, by_fitness};
use super::search::SearchState;
use super::strategy::{Breeder, Strategy};
use crate::brain::Genome;
use crate::spec::GaSettings;

/// MAP-Elites over the settings' descriptors and grid, a batch of `ga.population` a generation.
pub struct MapElites {
    ga: GaSettings,
    life_steps: usize,
    breeder: Breeder,
}

impl MapElites {
    /// MAP-Elites with the settings' grid and batch over lives of at most `life_steps`, breeding
    /// with `breeder`.
    pub fn new(ga: &GaSettings, life_steps: usize, breeder: Breeder) -> MapElites {
        MapElites { ga: ga.clone(), life_steps, breeder }
    }
}

impl Strategy for MapElites {
    /// A batch by fitness, as the paper's GA ranks a generation.
    fn rank(&self, batch: Vec<Evaluated>) -> Vec<Evaluated> {
        by_fitness(batch)
    }

    fn archive(&self) -> Option<Archive> {
        Some(Archive::new(&self.ga))
    }

    /// The batch offered best first, so that of a batch's equals in a cell the better ranked stays.
    fn keep(&self, archive: &mut Archive, generation: usize, ranked: &[Evaluated]) {
        for e in ranked {
            archive.offer(e, generation, self.life_steps);
        }
    }

    fn breed(
        &self,
        seed: u64,
        generation: usize,
        ranked: &[Evaluated],
        archive: Option<&Archive>,
        _: Option<&mut SearchState>,
    ) -> Vec<Genome> {
        let elites: Vec<&Genome> = match archive {
            Some(a) if !a.is_empty() => a.elites().map(|e| &e.evaluated.genome).collect(),
            _ => ranked.iter().map(|e| &e.genome).collect(),
        };
        (0..self.ga.population)
            .map(|child| {
                self.breeder.child(seed, generation, child, |rng| elites[rng.random_range(0..elites.len())])
            })
            .collect()
    }
}
