//! `neurogen reproduce`: a study (by default the paper's Table 2) in one command: every run, one
//! recording per experiment, a report (markdown and CSV) and the figures. Or, for a job scheduler,
//! a share of its runs (`--shard I/N`, `--run-index K`), each into its own folder, and the report
//! afterwards from the folders (`neurogen report`, or `--report-only`).

use std::path::PathBuf;
use std::process::ExitCode;

use super::report::{self, ExperimentReport};
use super::setup::{progress_bar, thread_pool};
use super::study::{Overrides, RunSpec, Study, parse_shard};
use crate::cli::{ReportArgs, ReproduceArgs};
use crate::error::InputError;
use crate::ga::GenerationStats;
use crate::log::{LogMsg, Logger, Sinks};
use crate::run::{self, RunFolder, RunKind, RunPlan};

fn field(name: &str, expected: &str) -> InputError {
    InputError::Field { file: "command line".into(), field: name.into(), expected: expected.into() }
}

/// The study's runs, one a line: index, unit, replication, folder, title (with the grid cell). A
/// reader that stops early (`| head`) is not an error.
fn list(study: &Study, out: &std::path::Path) -> anyhow::Result<ExitCode> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    for run in &study.runs {
        let unit = &study.units[run.unit];
        let line = writeln!(
            stdout,
            "{}\t{}\t{}\t{}\t{}",
            run.index,
            unit.name,
            run.replication + 1,
            study.folder(out, run).display(),
            unit.title
        );
        match line {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(ExitCode::SUCCESS),
            other => other?,
        }
    }
    Ok(ExitCode::SUCCESS)
}

pub fn run(args: ReproduceArgs) -> anyhow::Result<ExitCode> {
    let study = Study::load(args.study.config.as_deref(), Overrides::from(&args.study))?;
    if args.list {
        return list(&study, &args.out);
    }
    if args.report_only {
        return report_from(&study, std::slice::from_ref(&args.out), &args.out, &args.recordings);
    }
    let share: Option<Vec<RunSpec>> = match (&args.shard, args.run_index) {
        (Some(shard), None) => {
            let (i, n) = parse_shard(shard)?;
            Some(study.runs.iter().filter(|r| r.index % n == i - 1).copied().collect())
        }
        (None, Some(k)) => match study.runs.get(k) {
            Some(run) => Some(vec![*run]),
            None => {
                return Err(field(
                    "--run-index",
                    &format!("a run of the study: 0 to {}", study.runs.len() - 1),
                )
                .into());
            }
        },
        _ => None,
    };
    let connect = args.connect.clone();
    Sinks { save: None, spawn: args.spawn, connect: connect.clone() }.validate()?;
    let pool = thread_pool(args.threads)?;
    run::catch_interrupt();
    match share {
        Some(runs) => run_share(&study, &runs, &args, &pool),
        None => run_all(&study, &args, &pool, connect),
    }
}

/// `neurogen report`: the report of a study from its run folders, wherever they were run.
pub fn report_command(args: ReportArgs) -> anyhow::Result<ExitCode> {
    let study = Study::load(args.study.config.as_deref(), Overrides::from(&args.study))?;
    let dirs = if args.dirs.is_empty() { vec![PathBuf::from("reproduction")] } else { args.dirs.clone() };
    let out = args.out.clone().unwrap_or_else(|| dirs[0].clone());
    report_from(&study, &dirs, &out, &args.recordings)
}

fn report_from(
    study: &Study,
    dirs: &[PathBuf],
    out: &std::path::Path,
    recordings: &std::path::Path,
) -> anyhow::Result<ExitCode> {
    let reports = report::build(study, dirs, out, Some(recordings))?;
    print_summary(&reports);
    eprintln!(
        "report of {} runs: {} and report.csv, figures in {}, recordings in {}",
        study.runs.len(),
        out.join("report.md").display(),
        out.join("figures").display(),
        recordings.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Where a run of a share stands in its folder.
enum Progress {
    Fresh,
    /// Stopped before its end (Ctrl-C, a scheduler's SIGTERM or SIGKILL): it goes on from its
    /// checkpoint, to the files it would have written in one go.
    Resume(run::Checkpoint),
    Done,
}

/// What `dir` holds of a run the study gives `expected`'s settings: a folder with other settings
/// is not overwritten (it is another study's, or was run with other flags).
fn progress(dir: &std::path::Path, expected: &crate::sim::Sim) -> Result<Progress, InputError> {
    let settings_path = dir.join(run::SETTINGS_FILE);
    if !settings_path.is_file() {
        return Ok(Progress::Fresh);
    }
    let (found, want) = (crate::error::read_text(&settings_path)?, expected.settings.to_toml());
    if found != want {
        return Err(InputError::Field {
            file: settings_path.display().to_string(),
            field: "settings".into(),
            expected: format!(
                "the settings the study gives this run: {} (the folder belongs to another study or was run \
                 with other flags; give another --out, or remove the folder)",
                report::first_difference(&found, &want)
            ),
        });
    }
    let record_path = dir.join(run::RUN_FILE);
    if record_path.is_file() {
        let record: run::RunRecord =
            serde_json::from_str(&crate::error::read_text(&record_path)?).map_err(|e| {
                InputError::Syntax { file: record_path.display().to_string(), message: e.to_string() }
            })?;
        if record.completed {
            return Ok(Progress::Done);
        }
    }
    if dir.join(run::CHECKPOINT_FILE).is_file() {
        let cp = run::Checkpoint::load(dir)?;
        let len = expected.settings.controller.genome_len();
        if !cp.genomes.is_empty() && cp.genomes.iter().all(|g| g.0.len() == len) {
            return Ok(Progress::Resume(cp));
        }
    }
    Ok(Progress::Fresh)
}

/// A share of the study's runs, each into its own folder, with neither recording nor report: the
/// jobs of a scheduler's array share nothing but the file system, where each writes only its runs'
/// folders. A seeded run reads the best of the runs it is seeded from, which must be done. A run
/// already done is kept and one stopped early goes on, so a job run again (requeued after a time
/// limit, or a second wave) redoes nothing.
fn run_share(
    study: &Study,
    runs: &[RunSpec],
    args: &ReproduceArgs,
    pool: &rayon::ThreadPool,
) -> anyhow::Result<ExitCode> {
    let dirs = [args.out.clone()];
    // Every input is checked before any run starts: a seeded run's source must be there, and no
    // folder of another study is in the way.
    let mut planned = Vec::new();
    let mut done = 0;
    for spec in runs {
        let unit = &study.units[spec.unit];
        let seed = report::seed_of(study, unit, &dirs)?;
        let sim = report::expected_sim(study, spec, seed.as_ref())?;
        match progress(&study.folder(&args.out, spec), &sim)? {
            Progress::Done => done += 1,
            Progress::Fresh => planned.push((spec, sim, None)),
            Progress::Resume(cp) => planned.push((spec, sim, Some(cp))),
        }
    }
    if done > 0 {
        eprintln!(
            "{done} of the {} runs are done already and kept (remove a run's folder to run it again)",
            runs.len()
        );
    }
    let logger = Logger::disabled();
    let ran = planned.len();
    for (spec, sim, resume) in planned {
        let folder = RunFolder::create(&study.folder(&args.out, spec))?;
        let name = format!("run {} ({} #{})", spec.index, study.units[spec.unit].name, spec.replication + 1);
        if let Some(cp) = &resume {
            eprintln!("{name}: resuming at generation {}", cp.next_generation);
        }
        let plan = RunPlan {
            kind: RunKind::Replication { run: spec.replication + 1, of: study.file.replications },
            logger: &logger,
            replay_every: None,
            bar: progress_bar(sim.settings.ga.generations as u64 + 1, &name),
            before_last_files: None,
        };
        let outcome = run::run_one(&sim, pool, &folder, &plan, resume)?;
        plan.bar.finish();
        if !outcome.completed {
            eprintln!("neurogen: interrupted during {name}: the same command goes on from where it stopped");
            return Ok(ExitCode::from(130));
        }
        if let Some(summary) = outcome.summary {
            eprintln!("{summary}");
        }
    }
    eprintln!(
        "{ran} runs into {}; the report: `neurogen report` with the same --config and flags",
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Every run of the study, unit by unit, each unit's recording live as it runs; then the report,
/// from the runs' folders as `neurogen report` makes it.
fn run_all(
    study: &Study,
    args: &ReproduceArgs,
    pool: &rayon::ThreadPool,
    connect: Option<String>,
) -> anyhow::Result<ExitCode> {
    let started = std::time::Instant::now();
    let dirs = [args.out.clone()];
    std::fs::create_dir_all(&args.out)?;
    let mut reports: Vec<ExperimentReport> = Vec::new();
    let mut interrupted = false;
    for unit in &study.units {
        let seed = unit.seed_from.and_then(|u| reports.get(u)).and_then(|r| r.best_genome.clone());
        let specs: Vec<&RunSpec> = study.runs_of(unit.index).collect();
        let sims = specs
            .iter()
            .map(|spec| report::expected_sim(study, spec, seed.as_ref()))
            .collect::<Result<Vec<_>, _>>()?;
        let first = &sims[0];
        let nsga2 = first.settings.ga.algorithm == crate::spec::Algorithm::Nsga2;
        let sinks = Sinks {
            save: Some(args.recordings.join(format!("{}.rrd", unit.name))),
            spawn: args.spawn,
            connect: connect.clone(),
        };
        let logger = Logger::start(
            &sinks,
            &unit.name,
            crate::scene::evolution_blueprint(&[], first.settings.is_modular(), nsga2),
        )?;
        logger.send(LogMsg::World {
            prefix: String::new(),
            environment: first.environment.clone(),
            robot: first.settings.robot.clone(),
        });
        logger.send(LogMsg::Event {
            generation: None,
            text: format!("{}: {} replications; {}", unit.title, sims.len(), run::describe(first)),
        });
        let generations = first.settings.ga.generations;
        let bar = progress_bar((sims.len() * (generations + 1)) as u64, &unit.name);
        let mut histories: Vec<Vec<GenerationStats>> = Vec::new();
        for (spec, sim) in specs.iter().zip(&sims) {
            let folder = RunFolder::create(&study.folder(&args.out, spec))?;
            let plan = RunPlan {
                kind: RunKind::Replication { run: spec.replication + 1, of: sims.len() },
                logger: &logger,
                replay_every: None,
                bar: bar.clone(),
                before_last_files: None,
            };
            let outcome = run::run_one(sim, pool, &folder, &plan, None)?;
            histories.push(outcome.history);
            if !outcome.completed {
                interrupted = true;
                break;
            }
        }
        bar.finish();
        let all: Vec<usize> = (0..=generations).collect();
        for (g, best, _, mean, _) in report::at_generations(&histories, &all) {
            logger.send(LogMsg::MeanCurve { generation: g, best, mean });
        }
        // The report's numbers, figures and replays come from the runs' folders, as `report` reads them.
        let runs = report::read_unit(study, unit, &dirs, seed.as_ref(), false)?;
        if runs.is_empty() {
            break;
        }
        let r = report::experiment_report(study, unit, &runs, &args.out.join("figures"))?;
        let (before, after) = report::replays(&runs[r.best_run - 1], &format!("run {}: ", r.best_run));
        for replay in [before, after].into_iter().flatten() {
            logger.send(LogMsg::Replay(Box::new(replay)));
        }
        logger.send(LogMsg::Event { generation: Some(generations), text: report::tested_text(&r) });
        logger.finish()?;
        reports.push(r);
        if interrupted {
            break;
        }
    }
    report::write_report(study, &reports, &args.out, Some(&args.recordings))?;
    print_summary(&reports);
    let total: f64 = reports.iter().map(|r| r.wall_secs).sum();
    eprintln!(
        "reproduction in {:.1} s ({total:.1} s of runs): {} and report.csv, figures in {}, recordings in {}",
        started.elapsed().as_secs_f64(),
        args.out.join("report.md").display(),
        args.out.join("figures").display(),
        args.recordings.display()
    );
    Ok(if interrupted { ExitCode::from(130) } else { ExitCode::SUCCESS })
}

fn print_summary(reports: &[ExperimentReport]) {
    for r in reports {
        let last = r.at.last();
        eprintln!(
            "{}: best {} average {} at generation {}; tested best: {:.3} over {} lives, {} killed, {} blocked moves ({:.1} s of runs)",
            r.name,
            last.map_or("-".into(), |a| format!("{:.3}±{:.3}", a.1, a.2)),
            last.map_or("-".into(), |a| format!("{:.3}±{:.3}", a.3, a.4)),
            last.map_or(0, |a| a.0),
            r.test_mean_fitness,
            r.test_lives,
            r.test_kills,
            r.test_collisions,
            r.wall_secs
        );
    }
}
