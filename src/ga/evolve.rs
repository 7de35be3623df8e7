//! The generation loop: evaluate in parallel, rank, report, breed.

use std::ops::ControlFlow;

use rand::Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::crossover::{Crossover, Eir, OnePoint};
use super::init::random_genome;
use super::mutation::{Creep, Mutation, Reset};
use super::nsga2;
use super::selection::{Selection, Truncation};
use crate::brain::Genome;
use crate::rng::{SimRng, Stream, stream};
use crate::sim::{Life, LifeOutcome, Pose, Sim};
use crate::spec::{Algorithm, CrossoverKind, GaSettings, MutationKind, Objective, SeedGenome};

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

/// What the loop tells its observer after each generation: the statistics and the whole ranked
/// population (best first).
pub struct GenerationReport<'a> {
    pub stats: &'a GenerationStats,
    pub ranked: &'a [Evaluated],
}

/// The seam between evolution and whatever consumes it (progress bar, files, the Rerun logger).
pub trait Observer {
    fn generation(&mut self, report: &GenerationReport<'_>) -> ControlFlow<()>;

    /// The population bred for `next_generation`, before it is evaluated: what a checkpoint saves.
    fn bred(&mut self, _next_generation: usize, _genomes: &[Genome]) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

pub struct Evolution {
    pub history: Vec<GenerationStats>,
    /// The ranked population of the last generation evaluated.
    pub last: Vec<Evaluated>,
    /// False when the observer stopped the run early.
    pub completed: bool,
}

/// The evaluation generator of individual `index` in `generation`: its start pose and every draw of
/// its life come from it, so results do not depend on which thread runs it.
pub fn evaluation_rng(seed: u64, generation: usize, index: usize) -> SimRng {
    stream(seed, &[Stream::Evaluate as u64, generation as u64, index as u64])
}

/// Lives one life from a random pose drawn from `rng`.
pub fn evaluate(sim: &Sim, genome: &Genome, rng: &mut SimRng, index: usize) -> Evaluated {
    // Sim::new proved a free pose exists; a miss here is astronomically unlikely and scores 0.
    let Some(start) = sim.random_pose(rng) else {
        let outcome = LifeOutcome::default();
        return Evaluated {
            genome: genome.clone(),
            start: Pose { x_mm: 0.0, y_mm: 0.0, heading_rad: 0.0 },
            outcome,
            index,
        };
    };
    let mut life = Life::new(sim, genome, start);
    life.run_to_end(rng);
    let outcome = life.outcome();
    Evaluated { genome: genome.clone(), start, outcome, index }
}

/// Generation 0: random genes (Table 1), or, with `ga.seed_genome`, that genome once and copies of
/// it whose genes are each mutated with `ga.seed_mutation_probability`.
pub fn initial_population(seed: u64, ga: &GaSettings, genome_len: usize) -> Vec<Genome> {
    (0..ga.population)
        .map(|i| {
            let mut rng = stream(seed, &[Stream::Init as u64, i as u64]);
            match &ga.seed_genome {
                Some(SeedGenome::Genes(genes)) => {
                    let mut g = Genome(genes.clone());
                    if i > 0 {
                        mutate_with(ga, ga.seed_mutation_probability, &mut g, &mut rng);
                    }
                    g
                }
                _ => random_genome(genome_len, ga.init_levels, ga.init_divisor, &mut rng),
            }
        })
        .collect()
}

pub fn evaluate_population(sim: &Sim, genomes: &[Genome], generation: usize) -> Vec<Evaluated> {
    let seed = sim.settings.seed;
    genomes
        .par_iter()
        .enumerate()
        // Lives differ in length (a killed one is short): handed out one at a time, so that the
        // threads share out the last of them and finish together.
        .with_max_len(1)
        .map(|(i, g)| evaluate(sim, g, &mut evaluation_rng(seed, generation, i), i))
        .collect()
}

/// Best first; ties keep population order.
pub fn rank(mut pop: Vec<Evaluated>) -> Vec<Evaluated> {
    pop.sort_by(|a, b| b.outcome.fitness.total_cmp(&a.outcome.fitness).then(a.index.cmp(&b.index)));
    pop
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

/// The objectives NSGA-II compares of an individual: those `ga.objectives` names.
pub fn objective_values(ga: &GaSettings, e: &Evaluated) -> Vec<f64> {
    let all = e.outcome.objectives.unwrap_or_default();
    ga.objectives
        .iter()
        .map(|o| {
            f64::from(match o {
                Objective::Navigation => all[0],
                Objective::Clearance => all[1],
                Objective::Energy => all[2],
                Objective::Coverage => all[3],
            })
        })
        .collect()
}

/// NSGA-II's order: by front, then by crowding distance.
fn rank_nsga2(ga: &GaSettings, pop: Vec<Evaluated>) -> Vec<Evaluated> {
    let points: Vec<Vec<f64>> = pop.iter().map(|e| objective_values(ga, e)).collect();
    let (order, _) = nsga2::order(&points);
    let mut slots: Vec<Option<Evaluated>> = pop.into_iter().map(Some).collect();
    order.into_iter().filter_map(|i| slots[i].take()).collect()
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

/// With NSGA-II, a generation in objective space: every individual's objectives in its order.
pub fn pareto(ga: &GaSettings, ranked: &[Evaluated]) -> Option<Pareto> {
    (ga.algorithm == Algorithm::Nsga2).then(|| Pareto {
        names: ga.objectives.iter().map(|o| o.name().to_string()).collect(),
        points: ranked
            .iter()
            .map(|e| objective_values(ga, e).into_iter().map(|v| v as f32).collect())
            .collect(),
        front: first_front(ga, ranked),
    })
}

/// How many of the ranked population are in NSGA-II's first front.
pub fn first_front(ga: &GaSettings, ranked: &[Evaluated]) -> usize {
    let points: Vec<Vec<f64>> = ranked.iter().map(|e| objective_values(ga, e)).collect();
    nsga2::fronts(&points).first().map_or(0, Vec::len)
}

/// NSGA-II's next population: the best `population` of this one survive, and as many children are
/// bred from them, each parent the better of two drawn at random (binary tournament on the order).
fn breed_nsga2(seed: u64, generation: usize, ranked: &[Evaluated], ga: &GaSettings) -> Vec<Genome> {
    let survivors = &ranked[..ga.population.min(ranked.len())];
    let mut next: Vec<Genome> = survivors.iter().map(|e| e.genome.clone()).collect();
    for child in 0..ga.population {
        let mut rng = stream(seed, &[Stream::Breed as u64, generation as u64, child as u64]);
        let parent = |rng: &mut SimRng| {
            let (a, b) = (rng.random_range(0..survivors.len()), rng.random_range(0..survivors.len()));
            &survivors[a.min(b)].genome
        };
        let (x, y) = (parent(&mut rng), parent(&mut rng));
        let mut z = cross(ga, x, y, &mut rng);
        mutate(ga, &mut z, &mut rng);
        next.push(z);
    }
    next
}

fn cross<R: Rng>(ga: &GaSettings, x: &Genome, y: &Genome, rng: &mut R) -> Genome {
    match ga.crossover {
        CrossoverKind::OnePoint => OnePoint { probability: ga.crossover_probability }.cross(x, y, rng),
        CrossoverKind::Eir => {
            Eir { probability: ga.crossover_probability, extension: ga.eir_extension }.cross(x, y, rng)
        }
    }
}

/// The next population: the elites unchanged, then children of truncation-selected parents.
pub fn breed(seed: u64, generation: usize, ranked: &[Evaluated], ga: &GaSettings) -> Vec<Genome> {
    let selection = Truncation { fraction: ga.truncation };
    let mut next: Vec<Genome> = ranked.iter().take(ga.elitism).map(|e| e.genome.clone()).collect();
    for child in next.len()..ga.population {
        let mut rng = stream(seed, &[Stream::Breed as u64, generation as u64, child as u64]);
        let x = &ranked[selection.select(ranked.len(), &mut rng)].genome;
        let y = &ranked[selection.select(ranked.len(), &mut rng)].genome;
        let mut z = cross(ga, x, y, &mut rng);
        mutate(ga, &mut z, &mut rng);
        next.push(z);
    }
    next
}

fn mutate<R: Rng>(ga: &GaSettings, z: &mut Genome, rng: &mut R) {
    mutate_with(ga, ga.mutation_probability, z, rng);
}

/// The run's mutation operator at a probability of its own.
fn mutate_with<R: Rng>(ga: &GaSettings, probability: f32, z: &mut Genome, rng: &mut R) {
    match ga.mutation {
        MutationKind::Reset => Reset { probability, min: ga.reset_min, max: ga.reset_max }.mutate(z, rng),
        MutationKind::Creep => Creep { probability, step: ga.creep_step }.mutate(z, rng),
    }
}

/// Runs generations `0..=ga.generations` (generation 0 is the random population; each later one is
/// bred from the one before), reporting each to `observer`.
pub fn evolve(sim: &Sim, observer: &mut dyn Observer) -> Evolution {
    let s = &sim.settings;
    evolve_from(sim, initial_population(s.seed, &s.ga, s.controller.genome_len()), 0, Vec::new(), observer)
}

/// Continues from `genomes` as generation `first` (a fresh run starts at 0 with the random population).
pub fn evolve_from(
    sim: &Sim,
    mut genomes: Vec<Genome>,
    first: usize,
    mut history: Vec<GenerationStats>,
    observer: &mut dyn Observer,
) -> Evolution {
    let ga = &sim.settings.ga;
    let seed = sim.settings.seed;
    let mut last = Vec::new();
    for generation in first..=ga.generations {
        let evaluated = evaluate_population(sim, &genomes, generation);
        let ranked = match ga.algorithm {
            Algorithm::Paper => rank(evaluated),
            Algorithm::Nsga2 => rank_nsga2(ga, evaluated),
        };
        let stats = statistics(generation, &ranked);
        let flow = observer.generation(&GenerationReport { stats: &stats, ranked: &ranked });
        history.push(stats);
        if flow.is_break() {
            return Evolution { history, last: ranked, completed: generation == ga.generations };
        }
        if generation < ga.generations {
            genomes = match ga.algorithm {
                Algorithm::Paper => breed(seed, generation, &ranked, ga),
                Algorithm::Nsga2 => breed_nsga2(seed, generation, &ranked, ga),
            };
            if observer.bred(generation + 1, &genomes).is_break() {
                return Evolution { history, last: ranked, completed: false };
            }
        }
        last = ranked;
    }
    Evolution { history, last, completed: true }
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

/// One life drawn for testing a genome: test life `life` of a run, the same for every candidate so
/// they are compared on the same start poses.
pub fn test_rng(seed: u64, life: usize) -> SimRng {
    stream(seed, &[Stream::FinalTest as u64, life as u64])
}

/// Re-evaluates the best `candidates` of the last generation over `lives` test lives each and
/// returns the one with the best mean fitness (ties: the better ranked). One life per individual
/// makes the best of a generation partly luck; this keeps what is good from every start.
pub fn select_champion(sim: &Sim, ranked: &[Evaluated], candidates: usize, lives: usize) -> Champion {
    let seed = sim.settings.seed;
    // NSGA-II's candidates are its first front (the best of it, at most `candidates`).
    let candidates = match sim.settings.ga.algorithm {
        Algorithm::Paper => candidates,
        Algorithm::Nsga2 => candidates.min(first_front(&sim.settings.ga, ranked).max(1)),
    };
    let mut tested: Vec<Champion> = ranked
        .par_iter()
        .take(candidates.max(1))
        .enumerate()
        .map(|(rank, e)| {
            let (mut sum, mut kills, mut collisions) = (0.0, 0, 0);
            for life in 0..lives {
                let o = evaluate(sim, &e.genome, &mut test_rng(seed, life), e.index).outcome;
                sum += o.fitness;
                kills += usize::from(o.kill.is_some());
                collisions += o.collisions;
            }
            let mean = if lives == 0 { e.outcome.fitness } else { sum / lives as f64 };
            Champion {
                individual: e.clone(),
                rank,
                test_mean_fitness: mean,
                test_kills: kills,
                test_collisions: collisions,
            }
        })
        .collect();
    let mut best = 0;
    for (i, c) in tested.iter().enumerate().skip(1) {
        if c.test_mean_fitness > tested[best].test_mean_fitness {
            best = i;
        }
    }
    tested.swap_remove(best)
}
