//! A unit's recording, made from its runs' files (`report`) or as they run (`reproduce`), laid
//! out one way: every run's fitness series and genes, their mean, the best run's "before" and
//! "after", and what its test found.

use super::runs::RunFiles;
use super::unit::ExperimentReport;
use super::unit::{at_generations, replays};
use crate::app::study::Unit;
use crate::error::InputError;
use crate::ga::{self, Evaluated, GenerationStats};
use crate::log::{LogMsg, Logger, Sinks};
use crate::run;
use crate::scene::ArchiveFrame;
use crate::sim::LifeOutcome;
use crate::task::Task;

/// A unit's recording, opened: its world, and what it is.
pub fn open(sinks: &Sinks, unit: &Unit, runs: usize, sim: &dyn Task) -> anyhow::Result<Logger> {
    let s = sim.settings();
    let series: Vec<String> = (1..=runs).map(|k| format!("run_{k}")).collect();
    let blueprint = crate::scene::evolution_blueprint(&[], &sim.panels(), s, sim.home(), &series);
    let logger = Logger::start(sinks, &unit.name, blueprint)?;
    run::send_world(&logger, sim);
    logger.send(LogMsg::Event {
        generation: None,
        text: format!(
            "{}: {runs} replication{}; {}",
            unit.title,
            if runs == 1 { "" } else { "s" },
            sim.describe()
        ),
    });
    Ok(logger)
}

/// Run `k` (from 0)'s series, from its files: each generation's statistics and genes (the whole
/// population's when the run kept it, else the best's). `last`: the recording's last run.
pub fn send_run(logger: &Logger, k: usize, r: &RunFiles, last: bool) -> Result<(), InputError> {
    let population = run::read_population(&r.dir)?;
    let origin = r.dir.join(run::POPULATION_FILE).display().to_string();
    let rows = match &population {
        Some(text) => run::population_rows(text, &origin, |_, _| true)?,
        None => Vec::new(),
    };
    for stats in &r.history {
        let generation: Vec<Evaluated> = rows
            .iter()
            .filter(|row| row.generation == stats.generation)
            .map(|row| Evaluated {
                genome: row.genome.clone(),
                start: row.start,
                outcome: LifeOutcome { fitness: row.fitness, kill: row.kill, ..Default::default() },
                index: row.index,
            })
            .collect();
        let killed = generation.iter().filter(|e| e.outcome.kill.is_some()).count();
        let genes = ga::gene_stats(if generation.is_empty() {
            std::slice::from_ref(&stats.best_individual)
        } else {
            &generation
        });
        logger.send(LogMsg::Generation {
            series: Some(format!("run_{}", k + 1)),
            stats: Box::new(stats.clone()),
            killed,
            genes,
            pareto: None,
            archive: stats.qd.map(|m| {
                let series = Some(format!("run_{}", k + 1));
                Box::new(ArchiveFrame::measures(
                    &r.sim.settings().ga,
                    stats.generation,
                    series,
                    m,
                    r.sim.fitness_range(),
                ))
            }),
        });
    }
    // Figure (a) is drawn on the paper's fitness, 0 to 1: not the maze's.
    logger.send(LogMsg::GenerationsDone { figure: last && r.sim.draws_fitness_figure() });
    Ok(())
}

/// The runs' mean, the best run's "before" and "after" (under MAP-Elites, each run's archive
/// and the best run's elites), what its test found; then the file.
pub fn close(
    logger: Logger,
    histories: &[Vec<GenerationStats>],
    report: &ExperimentReport,
    runs: &[RunFiles],
    generations: usize,
) -> anyhow::Result<()> {
    let all: Vec<usize> = (0..=generations).collect();
    for (g, best, _, mean, _) in at_generations(histories, &all) {
        logger.send(LogMsg::MeanCurve { generation: g, best, mean });
    }
    let best = runs.get(report.best_run - 1);
    for (k, r) in runs.iter().enumerate() {
        let Some(archive) = &r.archive else { continue };
        let scale = r.sim.fitness_range();
        let frame = Box::new(ArchiveFrame::of(archive, generations, Some(format!("run_{}", k + 1)), scale));
        let best_run = k + 1 == report.best_run;
        let elites = if best_run { run::elite_paths(&*r.sim, archive, run::ELITE_PATHS) } else { Vec::new() };
        logger.send(LogMsg::FinalArchive { frame, elites });
    }
    if let Some(best) = best {
        let prefix = format!("run {}: ", report.best_run);
        let (before, after) = replays(best, &prefix);
        for r in [before, after].into_iter().flatten() {
            logger.send(LogMsg::Replay(Box::new(r)));
        }
        if let (Some(genome), Some(c)) = (&best.champion, &best.record.champion) {
            let e = Evaluated {
                genome: genome.clone(),
                start: crate::sim::Pose { x_mm: 0.0, y_mm: 0.0, heading_rad: 0.0 },
                outcome: LifeOutcome::default(),
                index: c.index,
            };
            run::send_other_lives(&logger, &*best.sim, &e, c.generation, &prefix);
        }
    }
    logger.send(LogMsg::Event { generation: Some(generations), text: tested_text(report) });
    logger.finish()
}

/// A unit's recording from its runs' files, written to `path`.
pub fn record(
    unit: &Unit,
    runs: &[RunFiles],
    report: &ExperimentReport,
    path: &std::path::Path,
) -> anyhow::Result<()> {
    let Some(first) = runs.first() else { return Ok(()) };
    let sinks = Sinks { save: Some(path.to_path_buf()), ..Default::default() };
    let logger = open(&sinks, unit, runs.len(), &*first.sim)?;
    for (k, r) in runs.iter().enumerate() {
        send_run(&logger, k, r, k + 1 == runs.len())?;
    }
    let histories: Vec<Vec<GenerationStats>> = runs.iter().map(|r| r.history.clone()).collect();
    close(logger, &histories, report, runs, first.sim.settings().ga.generations)
}

/// The event that ends a unit's recording.
pub fn tested_text(r: &ExperimentReport) -> String {
    format!(
        "{}: best individual from run {}; over {} test lives: mean fitness {:.4}, {}",
        r.name,
        r.best_run,
        r.test_lives,
        r.test_mean_fitness,
        r.terms.said(r.test_kills, Some(r.test_collisions))
    )
}
