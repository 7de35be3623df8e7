//! One unit's report (an experiment in one grid cell) from its runs: fitness at the report's
//! generations over the runs, the figures, the best individual tested over fresh lives.

use std::path::Path;

use super::runs::{RunFiles, best_run};
use crate::app::study::{Study, Unit};
use neurogen::brain::Genome;
use neurogen::error::InputError;
use neurogen::ga::mean_sd;
use neurogen::ga::{self, Evaluated, GenerationStats, Pareto};
use neurogen::rng::{Stream, stream};
use neurogen::run;
use neurogen::sim::{KillCause, LifeOutcome};

/// What the report says of one unit (an experiment in one grid cell).
pub struct ExperimentReport {
    pub name: String,
    pub title: String,
    pub runs: usize,
    /// (generation, best mean, best sd, average mean, average sd) over the runs.
    pub at: Vec<(usize, f64, f64, f64, f64)>,
    /// Each run's best and average at the last generation of `at` (the comparison figure's).
    pub last_by_run: Vec<(f64, f64)>,
    pub best_run: usize,
    pub test_lives: usize,
    pub test_mean_fitness: f64,
    pub test_kills: usize,
    pub test_collisions: usize,
    pub test_recharges: usize,
    /// The runs' own wall times, added up.
    pub wall_secs: f64,
    /// The best individual's genes (what a later experiment may seed from).
    pub best_genome: Option<Genome>,
    /// The experiment it was seeded from.
    pub seeded_from: Option<String>,
    /// With NSGA-II: the best run's last generation in objective space.
    pub pareto: Option<Pareto>,
}

/// Statistics over runs at each reported generation a run has.
pub fn at_generations(
    runs: &[Vec<GenerationStats>],
    generations: &[usize],
) -> Vec<(usize, f64, f64, f64, f64)> {
    generations
        .iter()
        .filter(|g| runs.iter().all(|r| r.len() > **g))
        .map(|&g| {
            let best: Vec<f64> = runs.iter().map(|r| r[g].best).collect();
            let avg: Vec<f64> = runs.iter().map(|r| r[g].mean).collect();
            let (bm, bs) = mean_sd(&best);
            let (am, asd) = mean_sd(&avg);
            (g, bm, bs, am, asd)
        })
        .collect()
}

/// The study's report generations the runs reached and, when the runs end before the study's
/// last one (`--generations` for a quicker look), the runs' last generation too: the table always
/// shows where the runs ended.
fn reported_generations(asked: &[usize], runs: &[Vec<GenerationStats>]) -> Vec<usize> {
    let last = runs.iter().map(Vec::len).min().unwrap_or(0).checked_sub(1);
    let mut generations: Vec<usize> =
        asked.iter().copied().filter(|g| last.is_some_and(|l| *g <= l)).collect();
    if let Some(l) = last
        && !generations.contains(&l)
    {
        generations.push(l);
    }
    generations
}

/// Individual `index` of a generation with `genome`, to be relived as it was evaluated there.
fn individual(genome: Genome, index: usize) -> Evaluated {
    let start = neurogen::sim::Pose { x_mm: 0.0, y_mm: 0.0, heading_rad: 0.0 };
    Evaluated { genome, start, outcome: LifeOutcome::default(), index }
}

/// The report of one unit from its runs' files, with its figures in `figures`.
pub fn experiment_report(
    study: &Study,
    unit: &Unit,
    runs: &[RunFiles],
    figures: &Path,
) -> anyhow::Result<ExperimentReport> {
    let (file, name) = (&study.file, &unit.name);
    let histories: Vec<Vec<GenerationStats>> = runs.iter().map(|r| r.history.clone()).collect();
    // The best individual of the runs (the paper tests it).
    let best_run = best_run(runs);
    let fitness_title = format!("{}: (a) fitness", unit.title);
    neurogen::figures::fitness(&figures.join(format!("{name}-a-fitness")), &fitness_title, &histories)?;
    let at = at_generations(&histories, &reported_generations(&file.report_generations, &histories));
    let last_by_run = at.last().map_or_else(Vec::new, |(g, ..)| {
        histories.iter().filter_map(|h| h.get(*g)).map(|s| (s.best, s.mean)).collect()
    });
    let mut report = ExperimentReport {
        name: name.clone(),
        title: unit.title.clone(),
        runs: runs.len(),
        at,
        last_by_run,
        best_run: best_run + 1,
        test_lives: file.test_lives,
        test_mean_fitness: 0.0,
        test_kills: 0,
        test_collisions: 0,
        test_recharges: 0,
        wall_secs: runs.iter().map(|r| r.record.wall_secs).sum(),
        best_genome: None,
        seeded_from: unit.seed_from.map(|u| study.units[u].experiment.name.clone()),
        pareto: None,
    };
    if let Some(best) = runs.get(best_run) {
        path_figures(best, best_run, name, figures)?;
        test_best(&mut report, best, study, unit)?;
    }
    if let Some(p) = &report.pareto {
        let title = format!("{name}: (d) the last generation");
        neurogen::figures::pareto(&figures.join(format!("{name}-d-pareto")), &title, p)?;
    }
    Ok(report)
}

/// Figures (b) and (c): the best run's best of generation 0 and its final best, each its own
/// evaluated life.
fn path_figures(best: &RunFiles, best_run: usize, name: &str, figures: &Path) -> anyhow::Result<()> {
    let sim = &best.sim;
    let (before, after) = replays(best, &format!("run {}: ", best_run + 1));
    let radius = sim.settings.robot.radius_mm;
    for (replay, which, title) in
        [(before, "b-before", "(b) best before evolution"), (after, "c-after", "(c) best after evolution")]
    {
        if let Some(r) = replay {
            let base = figures.join(format!("{name}-{which}"));
            neurogen::figures::path(&base, &format!("{name}: {title}"), &sim.environment, radius, &r.life)?;
        }
    }
    Ok(())
}

/// The best individual of the unit's runs over the study's test lives (the same poses for every
/// unit's, from the study's seed), and with NSGA-II its run's last generation in objective space.
fn test_best(
    report: &mut ExperimentReport,
    best: &RunFiles,
    study: &Study,
    unit: &Unit,
) -> Result<(), InputError> {
    let (Some(genome), Some(champion)) = (&best.champion, &best.record.champion) else { return Ok(()) };
    let file = &study.file;
    let lives: Vec<LifeOutcome> = (0..file.test_lives)
        .map(|life| {
            let mut rng = stream(file.seed, &[Stream::Report as u64, unit.key as u64, life as u64]);
            ga::evaluate(&best.sim, genome, &mut rng, champion.index).outcome
        })
        .collect();
    let n = lives.len().max(1) as f64;
    report.test_mean_fitness = lives.iter().map(|o| o.fitness).sum::<f64>() / n;
    report.test_kills = lives.iter().filter(|o| o.kill.is_some_and(|k| k != KillCause::BatteryEmpty)).count();
    report.test_collisions = lives.iter().map(|o| o.collisions).sum();
    report.test_recharges = lives.iter().map(|o| o.charges).sum();
    report.best_genome = Some(genome.clone());
    report.pareto = last_generation_pareto(best, champion.generation)?;
    Ok(())
}

/// The "before" and "after" replays of a run, from its files: the best of generation 0 and the
/// final best, each its own life as evaluated.
pub fn replays(
    r: &RunFiles,
    prefix: &str,
) -> (Option<neurogen::scene::Replay>, Option<neurogen::scene::Replay>) {
    let before = r.history.first().map(|first| {
        let e = individual(first.best_individual.genome.clone(), r.record.first_best_index);
        run::replay_evaluated(
            &r.sim,
            &e,
            0,
            "before",
            format!("{prefix}best before evolution (generation 0)"),
        )
    });
    let after = match (&r.champion, &r.record.champion) {
        (Some(genome), Some(c)) => {
            let e = individual(genome.clone(), c.index);
            let title =
                format!("{prefix}best after evolution (generation {}, rank {})", c.generation, c.rank);
            Some(run::replay_evaluated(&r.sim, &e, c.generation, "after", title))
        }
        _ => None,
    };
    (before, after)
}

/// With NSGA-II, the run's last generation in objective space, each individual relived as
/// evaluated (population.csv keeps genomes, not objectives); None without its population.
fn last_generation_pareto(r: &RunFiles, generation: usize) -> Result<Option<Pareto>, InputError> {
    if !r.sim.settings.ga.algorithm.is_multi_objective() {
        return Ok(None);
    }
    let Some(text) = run::read_population(&r.dir)? else { return Ok(None) };
    let origin = r.dir.join(run::POPULATION_FILE).display().to_string();
    let rows = run::population_rows(&text, &origin, |g, _| g == generation)?;
    let seed = r.sim.settings.seed;
    let ranked: Vec<Evaluated> = rows
        .iter()
        .map(|row| {
            ga::evaluate(&r.sim, &row.genome, &mut ga::evaluation_rng(seed, generation, row.index), row.index)
        })
        .collect();
    Ok(ga::strategy(&r.sim.settings.ga).pareto(&ranked))
}
