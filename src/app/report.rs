//! A study's report, from its run folders wherever they were run: `report.md` and `report.csv`
//! (fitness at the report's generations, mean and spread over the runs; the best individual tested
//! over fresh lives), the figures, and with `--recordings` one recording per experiment. Every
//! run's folder must hold the settings the study gives it, or the report says which does not.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::study::{RunSpec, Study, StudyFile, Unit};
use crate::brain::{Genome, GenomeFile};
use crate::error::InputError;
use crate::ga::{self, Evaluated, GenerationStats, Pareto};
use crate::log::{LogMsg, Logger, Sinks};
use crate::rng::{Stream, stream};
use crate::run::{self, ChampionRecord, RunRecord, write_atomic};
use crate::sim::{KillCause, LifeOutcome, Sim};

/// What the report says of one unit (an experiment in one grid cell).
pub struct ExperimentReport {
    pub name: String,
    pub title: String,
    pub runs: usize,
    /// (generation, best mean, best sd, average mean, average sd) over the runs.
    pub at: Vec<(usize, f64, f64, f64, f64)>,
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

/// One run read back from its folder.
pub struct RunFiles {
    pub dir: PathBuf,
    pub sim: Sim,
    pub history: Vec<GenerationStats>,
    pub record: RunRecord,
    pub champion: Option<Genome>,
}

fn mismatch(file: &Path, expected: String) -> InputError {
    InputError::Field { file: file.display().to_string(), field: "settings".into(), expected }
}

/// Run `spec`'s folder, found under the first of `dirs` that has it (a `run.json`), checked
/// against the settings the study gives it (`expected`, resolved) and checked whole: finished,
/// its statistics every generation's, its `run.json` and `best.json` of the same run. None when no
/// folder has it.
pub fn read_run(
    study: &Study,
    spec: &RunSpec,
    dirs: &[PathBuf],
    expected: Sim,
) -> Result<Option<RunFiles>, InputError> {
    let Some(dir) = dirs.iter().map(|d| study.folder(d, spec)).find(|d| d.join(run::RUN_FILE).is_file())
    else {
        return Ok(None);
    };
    let settings_path = dir.join(run::SETTINGS_FILE);
    let found = crate::error::read_text(&settings_path)?;
    let want = expected.settings.to_toml();
    if found != want {
        return Err(mismatch(
            &settings_path,
            format!(
                "the settings the study gives run {} (`{}`, replication {}): {} (a folder of another study, or \
                 shards run with other flags)",
                spec.index,
                study.units[spec.unit].name,
                spec.replication + 1,
                run::first_difference(&found, &want)
            ),
        ));
    }
    let rerun = |file: &Path, what: &str| {
        InputError::refused(
            file.display().to_string(),
            format!(
                "{what}; a report is made from finished, whole runs only: {}",
                study.run_command(spec.index, dir.parent().and_then(Path::parent).unwrap_or(Path::new(".")))
            ),
        )
    };
    let record_path = dir.join(run::RUN_FILE);
    let record = RunRecord::load(&record_path)?;
    if !record.completed {
        return Err(rerun(&record_path, "the run is not finished (it was stopped); this goes on with it"));
    }
    let stats_path = dir.join(run::STATS_FILE);
    let history =
        run::parse_stats(&crate::error::read_text(&stats_path)?, &stats_path.display().to_string())?;
    check_history(&history, expected.settings.ga.generations)
        .map_err(|what| rerun(&stats_path, &format!("{what}; remove the folder and run it again")))?;
    let best_path = dir.join(run::BEST_FILE);
    let again = |what: String| rerun(&best_path, &format!("{what}; remove the folder and run it again"));
    let Some(champion) = &record.champion else {
        return Err(rerun(&record_path, "a finished run's run.json names its final best; this one does not"));
    };
    let best = GenomeFile::load(&best_path)?;
    let genome = best.genome_for(&best_path.display().to_string(), &expected.settings.controller)?;
    check_champion(&best, champion, &expected, &record).map_err(again)?;
    if let Some(text) = run::read_population(&dir)? {
        let origin = dir.join(run::POPULATION_FILE).display().to_string();
        let row = run::population_rows(&text, &origin, |g, _| g == champion.generation)?
            .into_iter()
            .find(|r| r.index == champion.index);
        if row.is_none_or(|r| r.genome != genome) {
            return Err(again(format!(
                "its genes are not those of individual {} of generation {} in {origin}",
                champion.index, champion.generation
            )));
        }
    }
    Ok(Some(RunFiles { dir, sim: expected, history, record, champion: Some(genome) }))
}

/// A finished run's statistics: generations 0 to `generations`, each once and in turn, with
/// finite fitness.
fn check_history(history: &[GenerationStats], generations: usize) -> Result<(), String> {
    if history.len() != generations + 1 {
        return Err(format!(
            "it has {} generations where the run's settings have {} (0 to {generations})",
            history.len(),
            generations + 1
        ));
    }
    if let Some((i, g)) = history.iter().enumerate().find(|(i, g)| g.generation != *i) {
        return Err(format!(
            "its row {} is of generation {} where generation {i} belongs",
            i + 1,
            g.generation
        ));
    }
    if let Some(g) = history.iter().find(|g| ![g.best, g.mean, g.worst].iter().all(|v| v.is_finite())) {
        return Err(format!("generation {} has a fitness that is not a number", g.generation));
    }
    Ok(())
}

/// `best.json` and `run.json` tell of one final best, of the last generation, from this run.
fn check_champion(
    best: &GenomeFile,
    c: &ChampionRecord,
    sim: &Sim,
    record: &RunRecord,
) -> Result<(), String> {
    let ga = &sim.settings.ga;
    let evaluated = if ga.generations == 0 { ga.population } else { ga.bred_len() };
    if c.generation != ga.generations || c.index >= evaluated || record.first_best_index >= ga.population {
        return Err(format!(
            "run.json's final best (generation {}, individual {}) is not one of the last generation's",
            c.generation, c.index
        ));
    }
    let same = best.generation == Some(c.generation)
        && best.experiment.as_deref() == Some(sim.settings.name.as_str())
        && best.test_mean_fitness.map(f64::to_bits) == Some(c.test_mean_fitness.to_bits())
        && best.test_kills == Some(c.test_kills);
    if !same {
        return Err(format!(
            "best.json is not the final best run.json names (experiment `{}`, generation {}, tested {})",
            sim.settings.name, c.generation, c.test_mean_fitness
        ));
    }
    Ok(())
}

/// The resolved settings of a run as the study gives them, ready to run or to check a folder by.
pub fn expected_sim(study: &Study, spec: &RunSpec, seed: Option<&Genome>) -> Result<Sim, InputError> {
    Sim::from_settings(study.settings(spec, seed)?)
}

fn mean_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, 0.0);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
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

/// Individual `index` of a generation with `genome`, to be relived as it was evaluated there.
fn individual(genome: Genome, index: usize) -> Evaluated {
    let start = crate::sim::Pose { x_mm: 0.0, y_mm: 0.0, heading_rad: 0.0 };
    Evaluated { genome, start, outcome: LifeOutcome::default(), index }
}

/// The report of one unit from its runs' files, with its figures in `figures`.
pub fn experiment_report(
    study: &Study,
    unit: &Unit,
    runs: &[RunFiles],
    figures: &Path,
) -> anyhow::Result<ExperimentReport> {
    let file = &study.file;
    let name = &unit.name;
    let histories: Vec<Vec<GenerationStats>> = runs.iter().map(|r| r.history.clone()).collect();
    // The best individual of the runs (the paper tests it).
    let best_run = best_run(runs);
    crate::figures::fitness(
        &figures.join(format!("{name}-a-fitness")),
        &format!("{}: (a) fitness", unit.title),
        &histories,
    )?;
    let mut tested = (0.0, 0, 0, 0);
    let mut pareto = None;
    let mut best_genome = None;
    if let Some(best) = runs.get(best_run) {
        let sim = &best.sim;
        let prefix = format!("run {}: ", best_run + 1);
        let (before, after) = replays(best, &prefix);
        if let Some(before) = before {
            crate::figures::path(
                &figures.join(format!("{name}-b-before")),
                &format!("{name}: (b) best before evolution"),
                &sim.environment,
                sim.settings.robot.radius_mm,
                &before.life,
            )?;
        }
        if let Some(after) = after {
            crate::figures::path(
                &figures.join(format!("{name}-c-after")),
                &format!("{name}: (c) best after evolution"),
                &sim.environment,
                sim.settings.robot.radius_mm,
                &after.life,
            )?;
        }
        if let (Some(genome), Some(champion)) = (&best.champion, &best.record.champion) {
            let lives: Vec<LifeOutcome> = (0..file.test_lives)
                .map(|life| {
                    let mut rng = stream(file.seed, &[Stream::Report as u64, unit.index as u64, life as u64]);
                    ga::evaluate(sim, genome, &mut rng, champion.index).outcome
                })
                .collect();
            let n = lives.len().max(1) as f64;
            tested = (
                lives.iter().map(|o| o.fitness).sum::<f64>() / n,
                lives.iter().filter(|o| o.kill.is_some_and(|k| k != KillCause::BatteryEmpty)).count(),
                lives.iter().map(|o| o.collisions).sum(),
                lives.iter().map(|o| o.charges).sum(),
            );
            best_genome = Some(genome.clone());
            pareto = last_generation_pareto(best, champion.generation)?;
        }
    }
    if let Some(p) = &pareto {
        crate::figures::pareto(
            &figures.join(format!("{name}-d-pareto")),
            &format!("{name}: (d) the last generation"),
            p,
        )?;
    }
    Ok(ExperimentReport {
        name: name.clone(),
        title: unit.title.clone(),
        runs: runs.len(),
        at: at_generations(&histories, &file.report_generations),
        best_run: best_run + 1,
        test_lives: file.test_lives,
        test_mean_fitness: tested.0,
        test_kills: tested.1,
        test_collisions: tested.2,
        test_recharges: tested.3,
        wall_secs: runs.iter().map(|r| r.record.wall_secs).sum(),
        best_genome,
        seeded_from: unit.seed_from.map(|u| study.units[u].experiment.name.clone()),
        pareto,
    })
}

/// The "before" and "after" replays of a run, from its files: the best of generation 0 and the
/// final best, each its own life as evaluated.
pub fn replays(r: &RunFiles, prefix: &str) -> (Option<crate::scene::Replay>, Option<crate::scene::Replay>) {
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
    if r.sim.settings.ga.algorithm != crate::spec::Algorithm::Nsga2 {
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
    Ok(ga::pareto(&r.sim.settings.ga, &ranked))
}

/// The best of a unit's runs: the one whose final best did best over its test lives (ties: the
/// first).
pub fn best_run(runs: &[RunFiles]) -> usize {
    (0..runs.len())
        .filter(|i| runs[*i].record.champion.is_some())
        .max_by(|a, b| {
            let f = |i: &usize| runs[*i].record.champion.as_ref().map_or(f64::MIN, |c| c.test_mean_fitness);
            f(a).total_cmp(&f(b)).then(b.cmp(a))
        })
        .unwrap_or(0)
}

/// A unit's runs read back from `dirs`, each checked against the study's settings for it (seeded
/// from `seed`). With `complete`, a missing run is an error that names it; without, the runs stop
/// at the first missing one.
pub fn read_unit(
    study: &Study,
    unit: &Unit,
    dirs: &[PathBuf],
    seed: Option<&Genome>,
    complete: bool,
) -> Result<Vec<RunFiles>, InputError> {
    let mut runs = Vec::new();
    for spec in study.runs_of(unit.index) {
        if !complete && !finished_anywhere(study, spec, dirs) {
            break;
        }
        match read_run(study, spec, dirs, expected_sim(study, spec, seed)?)? {
            Some(r) => runs.push(r),
            None if complete => {
                let looked: Vec<String> =
                    dirs.iter().map(|d| study.folder(d, spec).display().to_string()).collect();
                return Err(InputError::Field {
                    file: study.origin.clone(),
                    field: format!("run {}", spec.index),
                    expected: format!(
                        "its folder (`{}`, replication {}) with a run.json: none at {}; run it with \
                         `neurogen reproduce --run-index {}` and the same --config and flags",
                        unit.name,
                        spec.replication + 1,
                        looked.join(", "),
                        spec.index
                    ),
                });
            }
            None => break,
        }
    }
    Ok(runs)
}

/// Whether the first folder of `dirs` to have run `spec` says it finished.
fn finished_anywhere(study: &Study, spec: &RunSpec, dirs: &[PathBuf]) -> bool {
    dirs.iter()
        .map(|d| study.folder(d, spec).join(run::RUN_FILE))
        .find(|p| p.is_file())
        .is_some_and(|p| RunRecord::load(&p).is_ok_and(|r| r.completed))
}

/// The best genome of the unit a seeded unit starts from, from its finished runs in `dirs`.
pub fn seed_of(study: &Study, unit: &Unit, dirs: &[PathBuf]) -> Result<Option<Genome>, InputError> {
    let Some(from) = unit.seed_from else { return Ok(None) };
    let source = &study.units[from];
    let seed = seed_of(study, source, dirs)?;
    let runs = read_unit(study, source, dirs, seed.as_ref(), true).map_err(|e| match e {
        InputError::Field { file, field, expected } => InputError::Field {
            file,
            field,
            expected: format!(
                "{expected} (`{}` starts from the best of `{}`'s runs: run them first)",
                unit.name, source.name
            ),
        },
        other => other,
    })?;
    Ok(runs.get(best_run(&runs)).and_then(|r| r.champion.clone()))
}

/// `report.md` and `report.csv` of the units reported so far.
pub fn write_report(
    study: &Study,
    reports: &[ExperimentReport],
    out: &Path,
    recordings: Option<&Path>,
) -> anyhow::Result<()> {
    let interrupted =
        reports.len() < study.units.len() || reports.iter().any(|r| r.runs < study.file.replications);
    let total: f64 = reports.iter().map(|r| r.wall_secs).sum();
    std::fs::create_dir_all(out)?;
    // The report links the recordings from where it is, when they are under its folder.
    let linked =
        recordings.map(|dir| dir.strip_prefix(out).map_or_else(|_| dir.to_path_buf(), Path::to_path_buf));
    write_atomic(
        &out.join("report.md"),
        report_md(&study.file, reports, total, interrupted, linked.as_deref()).as_bytes(),
    )?;
    write_atomic(&out.join("report.csv"), report_csv(reports).as_bytes())
}

/// The study's report from the run folders under `dirs`: `report.md`, `report.csv` and the
/// figures into `out`, and with `recordings` one recording per unit. Every run must be there, with
/// the settings the study gives it: what is missing or differs is named (exit 2) before anything
/// is written.
pub fn build(
    study: &Study,
    dirs: &[PathBuf],
    out: &Path,
    recordings: Option<&Path>,
) -> anyhow::Result<Vec<ExperimentReport>> {
    let mut all = Vec::new();
    for unit in &study.units {
        let seed = seed_of(study, unit, dirs)?;
        all.push(read_unit(study, unit, dirs, seed.as_ref(), true)?);
    }
    let mut reports = Vec::new();
    for (unit, runs) in study.units.iter().zip(&all) {
        reports.push(experiment_report(study, unit, runs, &out.join("figures"))?);
    }
    write_report(study, &reports, out, recordings)?;
    if let Some(dir) = recordings {
        for ((unit, runs), report) in study.units.iter().zip(&all).zip(&reports) {
            record(unit, runs, report, &dir.join(format!("{}.rrd", unit.name)))?;
        }
    }
    Ok(reports)
}

/// A unit's recording from its runs' files, laid out as `reproduce` records it: every run's
/// fitness series and genes, their mean, and the best run's "before" and "after".
fn record(unit: &Unit, runs: &[RunFiles], report: &ExperimentReport, path: &Path) -> anyhow::Result<()> {
    let Some(first) = runs.first() else { return Ok(()) };
    let s = &first.sim.settings;
    let nsga2 = s.ga.algorithm == crate::spec::Algorithm::Nsga2;
    let sinks = Sinks { save: Some(path.to_path_buf()), ..Default::default() };
    let logger =
        Logger::start(&sinks, &unit.name, crate::scene::evolution_blueprint(&[], s.is_modular(), nsga2))?;
    logger.send(LogMsg::World {
        prefix: String::new(),
        environment: first.sim.environment.clone(),
        robot: s.robot.clone(),
    });
    logger.send(LogMsg::Event {
        generation: None,
        text: format!("{}: {} replications; {}", unit.title, runs.len(), run::describe(&first.sim)),
    });
    for (k, r) in runs.iter().enumerate() {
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
            // Without a population, the genes are the best individual's alone.
            let genes = ga::gene_stats(if generation.is_empty() {
                std::slice::from_ref(&stats.best_individual)
            } else {
                &generation
            });
            logger.send(LogMsg::Generation {
                series: Some(format!("run_{}", k + 1)),
                stats: stats.clone(),
                killed,
                genes,
                pareto: None,
            });
        }
        logger.send(LogMsg::GenerationsDone { figure: k + 1 == runs.len() });
    }
    let histories: Vec<Vec<GenerationStats>> = runs.iter().map(|r| r.history.clone()).collect();
    let all: Vec<usize> = (0..=s.ga.generations).collect();
    for (g, best, _, mean, _) in at_generations(&histories, &all) {
        logger.send(LogMsg::MeanCurve { generation: g, best, mean });
    }
    if let Some(best) = runs.get(report.best_run - 1) {
        let (before, after) = replays(best, &format!("run {}: ", report.best_run));
        for r in [before, after].into_iter().flatten() {
            logger.send(LogMsg::Replay(Box::new(r)));
        }
    }
    logger.send(LogMsg::Event { generation: Some(s.ga.generations), text: tested_text(report) });
    logger.finish()
}

/// The event that ends a unit's recording.
pub fn tested_text(r: &ExperimentReport) -> String {
    format!(
        "{}: best individual from run {}; over {} test lives: mean fitness {:.4}, {} killed, {} blocked moves",
        r.name, r.best_run, r.test_lives, r.test_mean_fitness, r.test_kills, r.test_collisions
    )
}

/// Whether every experiment of the study runs Table 1's settings, only in its own environment and
/// mode (as the paper's Table 2 does).
fn table1_settings(repro: &StudyFile) -> bool {
    repro.settings.is_empty()
        && repro.grid.is_empty()
        && repro
            .experiments
            .iter()
            .all(|e| e.seed_from.is_none() && e.settings.keys().all(|k| k == "environment" || k == "mode"))
}

fn report_md(
    repro: &StudyFile,
    reports: &[ExperimentReport],
    total_secs: f64,
    interrupted: bool,
    recordings: Option<&Path>,
) -> String {
    let mut s = format!("# {}\n\n", repro.title);
    let settings = if table1_settings(repro) {
        "Table 1's settings"
    } else {
        "Table 1's settings with the study's changes (each run folder's `settings.toml` holds them all)"
    };
    let _ = writeln!(
        s,
        "{} replications per experiment (seeds {} to {}), {settings}. Fitness at each generation: \
         mean ± standard deviation over the replications (sample standard deviation). The best individual \
         of each experiment (the best of its runs' final bests) is tested over {} lives from random poses: \
         its mean fitness, the lives it was killed in (spinning, stuck, oscillating; not an empty battery), \
         its blocked moves in all of them, and its recharges.\n",
        repro.replications,
        repro.seed,
        repro.seed + repro.replications as u64 - 1,
        repro.test_lives
    );
    if interrupted {
        s.push_str("**Interrupted**: the last experiment below has fewer runs than planned, and later ones did not run.\n\n");
    }
    let generations: Vec<usize> =
        reports.first().map(|r| r.at.iter().map(|a| a.0).collect()).unwrap_or_default();
    let mut header = String::from("| experiment | runs |");
    let mut rule = String::from("|---|---|");
    for g in &generations {
        let _ = write!(header, " best @{g} | average @{g} |");
        rule.push_str("---|---|");
    }
    header.push_str(" tested: fitness | killed | blocked moves | recharges | run time |");
    rule.push_str("---|---|---|---|---|");
    let _ = writeln!(s, "{header}\n{rule}");
    for r in reports {
        let _ = write!(s, "| {} | {} |", r.name, r.runs);
        for a in &r.at {
            let _ = write!(s, " {:.3} ± {:.3} | {:.3} ± {:.3} |", a.1, a.2, a.3, a.4);
        }
        let _ = writeln!(
            s,
            " {:.3} | {} of {} | {} | {} | {:.1} s |",
            r.test_mean_fitness, r.test_kills, r.test_lives, r.test_collisions, r.test_recharges, r.wall_secs
        );
    }
    let _ =
        writeln!(s, "\nRun time, the wall times of the runs summed: {total_secs:.1} s.\n\n## Experiments\n");
    for r in reports {
        let seeded = r.seeded_from.as_ref().map_or(String::new(), |from| {
            format!(" Its populations start from the best individual of `{from}` (kept once, the rest mutated copies).")
        });
        let recording = recordings.map_or(String::new(), |dir| {
            let path = dir.join(format!("{}.rrd", r.name)).display().to_string();
            format!(" Recording: [{path}]({path}).")
        });
        let _ = writeln!(
            s,
            "### {}\n\n{}.{seeded} Best individual from run {}.{recording}\n\n\
             ![(a) fitness](figures/{}-a-fitness.png)\n![(b) before](figures/{}-b-before.png)\n![(c) after](figures/{}-c-after.png)\n",
            r.name, r.title, r.best_run, r.name, r.name, r.name
        );
        if let Some(p) = &r.pareto {
            let _ = writeln!(
                s,
                "NSGA-II over {}: the best run's last generation has {} individuals in its first front \
                 (the \"after\" individual is the one of them with the best mean fitness over the test lives). \
                 Its extremes:\n\n| {} |\n|{}",
                p.names.join(", "),
                p.front,
                p.names.join(" | "),
                "---|".repeat(p.names.len())
            );
            let front = &p.points[..p.front.min(p.points.len())];
            let mut shown: Vec<&Vec<f32>> = Vec::new();
            for k in 0..p.names.len() {
                if let Some(best) = front.iter().max_by(|a, b| a[k].total_cmp(&b[k]))
                    && !shown.contains(&best)
                {
                    shown.push(best);
                }
            }
            for q in shown {
                let cells: Vec<String> = q.iter().map(|v| format!("{v:.3}")).collect();
                let _ = writeln!(s, "| {} |", cells.join(" | "));
            }
            let _ = writeln!(s, "\n![(d) Pareto front](figures/{}-d-pareto.png)\n", r.name);
        }
    }
    s
}

fn report_csv(reports: &[ExperimentReport]) -> String {
    let mut s = String::from("experiment,runs");
    let generations: Vec<usize> =
        reports.first().map(|r| r.at.iter().map(|a| a.0).collect()).unwrap_or_default();
    for g in &generations {
        let _ = write!(s, ",best_mean_g{g},best_sd_g{g},average_mean_g{g},average_sd_g{g}");
    }
    s.push_str(
        ",best_run,test_lives,test_mean_fitness,test_kills,test_collisions,test_recharges,wall_secs\n",
    );
    for r in reports {
        let _ = write!(s, "{},{}", r.name, r.runs);
        for a in &r.at {
            let _ = write!(s, ",{},{},{},{}", a.1, a.2, a.3, a.4);
        }
        let _ = writeln!(
            s,
            ",{},{},{},{},{},{},{:.3}",
            r.best_run,
            r.test_lives,
            r.test_mean_fitness,
            r.test_kills,
            r.test_collisions,
            r.test_recharges,
            r.wall_secs
        );
    }
    s
}
