//! One interface for an evolutionary algorithm: how it orders a generation, what it keeps of it
//! across generations (an archive), how it breeds the next, and which are candidates for the final
//! best; an evolution strategy also carries its search distribution. The paper's GA (`paper.rs`),
//! NSGA-II (`nsga2.rs`), MAP-Elites (`map_elites.rs`), OpenAI-ES (`openai_es.rs`), CMA-ES
//! (`cma_es.rs`) and the steady-state GA (`sss.rs`) are each one;
//! another algorithm is one more module and one line in `algorithm.rs`.

use super::archive::Archive;
use super::crossover::{Crossover, crossover};
use super::individual::{Evaluated, Pareto};
use super::mutation::{Mutation, mutation};
use super::search::SearchState;
use crate::brain::Genome;
use crate::rng::{SimRng, Stream, stream};
use crate::spec::{GaSettings, MAX_GENE};

/// An evolutionary algorithm: how it ranks a generation and breeds the next.
pub trait Strategy: Send + Sync {
    /// A generation's evaluated individuals in this algorithm's order, best first.
    fn rank(&self, evaluated: Vec<Evaluated>) -> Vec<Evaluated>;

    /// The empty archive this algorithm keeps across generations, if it keeps one.
    fn archive(&self) -> Option<Archive> {
        None
    }

    /// Generation `generation`, ranked, offered to the archive.
    fn keep(&self, _archive: &mut Archive, _generation: usize, _ranked: &[Evaluated]) {}

    /// Generation 0 and the search distribution it was drawn from, given the task's own first
    /// genomes `drawn` (the paper's random genes, Kheperax's initial MLPs): `drawn` itself and no
    /// distribution, but for an evolution strategy.
    fn start(&self, _seed: u64, drawn: Vec<Genome>) -> (Vec<Genome>, Option<SearchState>) {
        (drawn, None)
    }

    /// The genomes of generation `generation + 1`, bred from generation `generation` ranked and,
    /// for an algorithm that keeps one, the archive after it; an evolution strategy updates its
    /// `search` distribution by the generation and samples the next from it.
    fn breed(
        &self,
        seed: u64,
        generation: usize,
        ranked: &[Evaluated],
        archive: Option<&Archive>,
        search: Option<&mut SearchState>,
    ) -> Vec<Genome>;

    /// Refuses a checkpoint's search state (`search`) that this algorithm could not have left for
    /// a genome of `genes` under `ga`, saying what it expected.
    fn check_search(
        &self,
        search: Option<&SearchState>,
        _ga: &GaSettings,
        _genes: usize,
    ) -> Result<(), String> {
        match search {
            None => Ok(()),
            Some(_) => Err("no search state: the run's algorithm keeps none".into()),
        }
    }

    /// How many of the ranked last generation (best first) are candidates for the final best,
    /// when the settings ask for `wanted`.
    fn final_candidates(&self, _ranked: &[Evaluated], wanted: usize) -> usize {
        wanted
    }

    /// The ranked generation in objective space, for an algorithm that selects by several.
    fn pareto(&self, _ranked: &[Evaluated]) -> Option<Pareto> {
        None
    }
}

/// What every algorithm here breeds a child with: the run's crossover and mutation, each child
/// from its own stream `(seed, breed, generation, child)`, its genes kept within `±MAX_GENE`.
pub struct Breeder {
    crossover: Box<dyn Crossover>,
    mutation: Box<dyn Mutation>,
}

impl Breeder {
    /// The breeder of the settings' crossover and mutation (at `ga.mutation_probability`).
    pub fn new(ga: &GaSettings) -> Breeder {
        Breeder { crossover: crossover(ga), mutation: mutation(ga, ga.mutation_probability) }
    }

    /// Child `child` bred after `generation`: two parents picked by `parent` from its stream,
    /// crossed, mutated.
    pub fn child<'g>(
        &self,
        seed: u64,
        generation: usize,
        child: usize,
        mut parent: impl FnMut(&mut SimRng) -> &'g Genome,
    ) -> Genome {
        let mut rng = stream(seed, &[Stream::Breed as u64, generation as u64, child as u64]);
        let (x, y) = (parent(&mut rng), parent(&mut rng));
        let mut z = self.crossover.cross(x, y, &mut rng);
        self.mutation.mutate(&mut z, &mut rng);
        // Variation that widens each generation (a large iso-line step) would otherwise grow genes
        // past f32 into inf and NaN; no net here needs a weight this large.
        for g in &mut z.0 {
            *g = g.clamp(-MAX_GENE, MAX_GENE);
        }
        z
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::{CrossoverKind, Settings};

    #[test]
    fn a_child_keeps_finite_genes_whatever_the_variation() {
        let mut ga = Settings::defaults().unwrap().ga;
        (ga.crossover, ga.line_sigma, ga.mutation_probability) = (CrossoverKind::IsoLine, 1.0e30, 0.0);
        let breeder = Breeder::new(&ga);
        let (x, y) = (Genome(vec![0.0; 18]), Genome(vec![1.0; 18]));
        let mut parents = [&x, &y].into_iter().cycle();
        for child in 0..50 {
            let z = breeder.child(1, 0, child, |_| parents.next().unwrap_or(&x));
            assert!(z.0.iter().all(|g| g.is_finite() && g.abs() <= MAX_GENE), "{z:?}");
        }
    }
}
