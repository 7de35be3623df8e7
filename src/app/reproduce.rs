//! `neurogen reproduce`: a study (by default the paper's Table 2) in one command: every run, one
//! recording per experiment, a report (markdown and CSV) and the figures. Or, for a job scheduler,
//! a share of its runs (`--shard I/N`, `--run-index K`), each into its own folder, and the report
//! afterwards from the folders (`neurogen report`, or `--report-only`).

use crate::app::Exit;
use std::path::PathBuf;

use super::report::{self, ExperimentReport};
use super::setup::{Progress, keep_serving, web_server};
use super::study::{Overrides, RunSpec, Study, Unit};
use crate::cli::{ReportArgs, ReproduceArgs};
use crate::error::{InputError, check_output_dir};
use crate::ga::{GenerationStats, thread_pool};
use crate::log::{Logger, Sinks, WebServe};
use crate::run::{self, FolderLock, FolderState, RunFolder, RunKind, RunPlan};

/// The study's runs, one a line: index, unit, replication, folder, title (with the grid cell). A
/// reader that stops early (`| head`) is not an error.
fn list(study: &Study, out: &std::path::Path) -> anyhow::Result<Exit> {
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
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(Exit::SUCCESS),
            other => other?,
        }
    }
    Ok(Exit::SUCCESS)
}

/// What a `reproduce` does.
enum Action {
    /// Print the study's runs.
    List,
    /// The report from the run folders under `--out`.
    ReportOnly,
    /// A share of the runs (`--shard`, `--run-index`), each into its folder.
    Share(Vec<RunSpec>),
    /// Every run, a recording per unit, the report.
    All { spawn: bool, connect: Option<String>, web: Option<WebServe> },
}

/// Everything `reproduce` runs with, checked before any work: the study (loaded whole), what to
/// do, where its outputs go.
struct Config {
    study: Study,
    action: Action,
    out: PathBuf,
    recordings: PathBuf,
    threads: usize,
    replace: bool,
}

impl Config {
    fn from_args(args: &ReproduceArgs) -> anyhow::Result<Config> {
        let study = Study::load(args.study.config.as_deref(), Overrides::from(&args.study))?;
        let recordings = args.recordings.clone().unwrap_or_else(|| args.out.join("recordings"));
        let action = match (args.list, args.report_only, args.shard, args.run_index) {
            (true, ..) => Action::List,
            (_, true, ..) => Action::ReportOnly,
            (_, _, Some(shard), _) => Action::Share(
                study.runs.iter().filter(|r| r.index % shard.count == shard.index - 1).copied().collect(),
            ),
            (_, _, _, Some(k)) => match study.runs.get(k) {
                Some(run) => Action::Share(vec![*run]),
                None => {
                    let last = study.runs.len() - 1;
                    return Err(InputError::flag(
                        "--run-index",
                        format!("a run of the study: 0 to {last}, not {k}"),
                    )
                    .into());
                }
            },
            _ => {
                Sinks { save: None, spawn: args.spawn, connect: args.connect.clone(), web: None }
                    .validate()?;
                Action::All { spawn: args.spawn, connect: args.connect.clone(), web: None }
            }
        };
        if !matches!(action, Action::List) {
            check_output_dir("--out", &args.out)?;
            check_output_dir("--recordings", &recordings)?;
        }
        if matches!(action, Action::ReportOnly | Action::All { .. }) {
            report::check_outputs(&study, &args.out, Some(&recordings))?;
        }
        // The servers last: every check has passed.
        let action = match action {
            Action::All { spawn, connect, .. } => Action::All { spawn, connect, web: web_server(&args.web)? },
            _ if args.web.serve_web => {
                return Err(InputError::flag(
                    "--serve-web",
                    "a whole reproduction to stream (not with --list, --shard, --run-index or --report-only)",
                )
                .into());
            }
            other => other,
        };
        Ok(Config {
            study,
            action,
            out: args.out.clone(),
            recordings,
            threads: args.threads,
            replace: args.replace,
        })
    }
}

pub fn run(args: ReproduceArgs) -> anyhow::Result<Exit> {
    let c = Config::from_args(&args)?;
    match &c.action {
        Action::List => list(&c.study, &c.out),
        Action::ReportOnly => report_from(&c.study, std::slice::from_ref(&c.out), &c.out, &c.recordings),
        Action::Share(runs) => {
            let pool = thread_pool(c.threads)?;
            run::catch_interrupt();
            run_share(&c, runs, &pool)
        }
        Action::All { spawn, connect, web } => {
            let pool = thread_pool(c.threads)?;
            run::catch_interrupt();
            let sinks = |unit: &Unit| Sinks {
                save: Some(c.recordings.join(format!("{}.rrd", unit.name))),
                spawn: *spawn,
                connect: connect.clone(),
                web: web.clone(),
            };
            let code = run_all(&c, &sinks, &pool)?;
            keep_serving(web.as_ref());
            Ok(code)
        }
    }
}

/// `neurogen report`: the report of a study from its run folders, wherever they were run.
pub fn report_command(args: ReportArgs) -> anyhow::Result<Exit> {
    let study = Study::load(args.study.config.as_deref(), Overrides::from(&args.study))?;
    let dirs = if args.dirs.is_empty() { vec![PathBuf::from("reproduction")] } else { args.dirs.clone() };
    if let Some(d) = dirs.iter().find(|d| !d.is_dir()) {
        return Err(InputError::flag(
            "DIR",
            format!("folders of the study's run folders, not `{}` (no such folder)", d.display()),
        )
        .into());
    }
    let out = args.out.clone().unwrap_or_else(|| dirs[0].clone());
    let recordings = args.recordings.clone().unwrap_or_else(|| out.join("recordings"));
    report::check_outputs(&study, &out, Some(&recordings))?;
    report_from(&study, &dirs, &out, &recordings)
}

fn report_from(
    study: &Study,
    dirs: &[PathBuf],
    out: &std::path::Path,
    recordings: &std::path::Path,
) -> anyhow::Result<Exit> {
    let _held = FolderLock::acquire(out)?;
    let reports = report::build(study, dirs, out, Some(recordings))?;
    print_summary(&reports);
    eprintln!(
        "report of {} runs: {} and report.csv, figures in {}, recordings in {}",
        study.runs.len(),
        out.join("report.md").display(),
        out.join("figures").display(),
        recordings.display()
    );
    Ok(Exit::SUCCESS)
}

/// Folders held for a study's runs, let go of last-held first: folders made for them and left
/// empty (a refusal before any run) are then removed whole.
struct Held<T>(Vec<T>);

impl<T> Drop for Held<T> {
    fn drop(&mut self) {
        while self.0.pop().is_some() {}
    }
}

/// A run of a share or a reproduction, its folder held for this process.
struct Planned<'a> {
    spec: &'a RunSpec,
    folder: RunFolder,
    /// Stopped before its end (Ctrl-C, a scheduler's SIGTERM or SIGKILL): it goes on from its
    /// checkpoint, to the files it would have written in one go.
    resume: Option<run::Checkpoint>,
}

/// Holds a run's folder and judges what it holds against `sim` (the run's settings): refused when
/// it holds a run of other settings, unless `replace`. With `keep_done` (a share), a run done
/// already is kept (None) and a stopped one goes on from its checkpoint.
fn hold<'a>(
    study: &Study,
    spec: &'a RunSpec,
    out: &std::path::Path,
    sim: &dyn crate::task::Task,
    replace: bool,
    keep_done: bool,
) -> Result<Option<Planned<'a>>, InputError> {
    let dir = study.folder(out, spec);
    let folder = RunFolder::create(&dir)?;
    let mut expected = sim.settings().clone();
    if study.units[spec.unit].seed_from.is_some() && expected.ga.seed_genome.is_none() {
        // Judged before its source has run: the genome it was seeded from is the folder's own.
        expected.ga.seed_genome = run::seed_genome_in(&dir);
    }
    let resume = match FolderState::of(&dir, &expected)? {
        FolderState::Foreign { example } => return Err(FolderState::foreign(&dir, &example)),
        FolderState::Other { .. } if replace => None,
        FolderState::Other { difference } => {
            return Err(FolderState::refusal(&dir, &difference, "add --replace"));
        }
        FolderState::Same { finished: true, .. } if keep_done => return Ok(None),
        FolderState::Same { finished: false, checkpoint: true } if keep_done => {
            Some(run::checked_checkpoint(&dir, sim.settings())?)
        }
        _ => None,
    };
    Ok(Some(Planned { spec, folder, resume }))
}

/// A share of the study's runs, each into its own folder, with neither recording nor report: the
/// jobs of a scheduler's array share nothing but the file system, where each writes only its runs'
/// folders. A seeded run reads the best of the runs it is seeded from, which must be done. A run
/// already done is kept and one stopped early goes on, so a job run again (requeued after a time
/// limit, or a second wave) redoes nothing.
fn run_share(c: &Config, runs: &[RunSpec], pool: &rayon::ThreadPool) -> anyhow::Result<Exit> {
    let (study, dirs) = (&c.study, [c.out.clone()]);
    // Every input is checked and every folder held before any run starts: a seeded run's source
    // must be there, and no folder of another study or of another process is in the way.
    let mut sims = Vec::new();
    for spec in runs {
        let seed = report::seed_of(study, &study.units[spec.unit], &dirs)?;
        sims.push(report::expected_sim(study, spec, seed.as_ref())?);
    }
    let mut planned = Held(Vec::new());
    let mut done = 0;
    for (spec, sim) in runs.iter().zip(sims) {
        match hold(study, spec, &c.out, &*sim, c.replace, true)? {
            None => done += 1,
            Some(p) => planned.0.push((p, sim)),
        }
    }
    if done > 0 {
        eprintln!(
            "{done} of the {} runs are done already and kept (remove a run's folder to run it again)",
            runs.len()
        );
    }
    let logger = Logger::disabled();
    let ran = planned.0.len();
    for (Planned { spec, folder, resume }, sim) in std::mem::take(&mut planned.0) {
        let name = format!("run {} ({} #{})", spec.index, study.units[spec.unit].name, spec.replication + 1);
        if let Some(cp) = &resume {
            eprintln!("{name}: resuming at generation {}", cp.next_generation);
        }
        let progress = Progress::new(sim.settings().ga.generations, &name);
        let line = |r: &crate::ga::GenerationReport<'_>| progress.line(r);
        let plan = RunPlan {
            kind: RunKind::Replication { run: spec.replication + 1, of: study.file.replications },
            logger: &logger,
            replay_every: None,
            bar: progress.bar.clone(),
            before_last_files: None,
            on_generation: Some(&line),
        };
        let outcome = run::run_one(&*sim, pool, &folder, &plan, resume)?;
        plan.bar.finish();
        if !outcome.completed {
            eprintln!("neurogen: interrupted during {name}: the same command goes on from where it stopped");
            return Ok(Exit::INTERRUPTED);
        }
        if let Some(summary) = outcome.summary {
            eprintln!("{summary}");
        }
    }
    eprintln!(
        "{ran} runs into {}; the report: `neurogen report` with the same --config and flags",
        c.out.display()
    );
    Ok(Exit::SUCCESS)
}

/// Every run of the study, unit by unit, each unit's recording live as it runs; then the report,
/// from the runs' folders as `neurogen report` makes it. Every run's folder is held, and checked
/// not to hold a run of other settings, before the first run starts; a run done already is kept
/// (its series come from its files) and one stopped goes on from its checkpoint. Stopped, it
/// writes no report (nor the stopped unit's recording): the same command goes on and writes them.
fn run_all(c: &Config, sinks: &dyn Fn(&Unit) -> Sinks, pool: &rayon::ThreadPool) -> anyhow::Result<Exit> {
    let (study, out) = (&c.study, &c.out);
    let started = std::time::Instant::now();
    let _report_folder = FolderLock::acquire(out)?;
    let mut held: Held<Option<Planned>> = Held(Vec::new());
    for spec in &study.runs {
        // A seeded run's genome is known once its source has run: its folder is judged without.
        let sim = report::expected_sim(study, spec, None)?;
        held.0.push(hold(study, spec, out, &*sim, c.replace, true)?);
    }
    // A report of other runs is not left beside these while they run.
    for stale in ["report.md", "report.csv"] {
        remove_if_there(&out.join(stale))?;
    }
    let mut reports: Vec<ExperimentReport> = Vec::new();
    for unit in &study.units {
        match run_unit(c, unit, &mut held, &reports, &sinks(unit), pool)? {
            Some(r) => reports.push(r),
            None => {
                let done = study.runs.iter().filter(|s| held.0[s.index].is_none()).count();
                eprintln!(
                    "neurogen: interrupted: {done} of {} runs done; the same command goes on from there, then writes \
                     the report",
                    study.runs.len()
                );
                return Ok(Exit::INTERRUPTED);
            }
        }
    }
    report::write_report(study, &reports, out, Some(&c.recordings))?;
    print_summary(&reports);
    let total: f64 = reports.iter().map(|r| r.wall_secs).sum();
    eprintln!(
        "reproduction in {:.1} s ({total:.1} s of runs): {} and report.csv, figures in {}, recordings in {}",
        started.elapsed().as_secs_f64(),
        out.join("report.md").display(),
        out.join("figures").display(),
        c.recordings.display()
    );
    Ok(Exit::SUCCESS)
}

fn remove_if_there(path: &std::path::Path) -> anyhow::Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(anyhow::Error::new(e).context(format!("cannot remove {}", path.display())))
        }
        _ => Ok(()),
    }
}

/// One unit's runs, into its recording: those done from their files, the others run (or gone
/// on with); then its report and figures. None when stopped (its recording not kept).
fn run_unit(
    c: &Config,
    unit: &Unit,
    held: &mut Held<Option<Planned>>,
    reports: &[ExperimentReport],
    sinks: &Sinks,
    pool: &rayon::ThreadPool,
) -> anyhow::Result<Option<ExperimentReport>> {
    let (study, dirs) = (&c.study, [c.out.clone()]);
    let seed = unit.seed_from.and_then(|u| reports.get(u)).and_then(|r| r.best_genome.clone());
    let specs: Vec<&RunSpec> = study.runs_of(unit.index).collect();
    let sims = specs
        .iter()
        .map(|spec| report::expected_sim(study, spec, seed.as_ref()))
        .collect::<Result<Vec<_>, _>>()?;
    let logger = report::open_recording(sinks, unit, sims.len(), &*sims[0])?;
    let generations = sims[0].settings().ga.generations;
    for (k, (spec, sim)) in specs.iter().zip(sims).enumerate() {
        let last = k + 1 == specs.len();
        let Some(Planned { folder, resume, .. }) = held.0[spec.index].take() else {
            let done = report::read_run(study, spec, &dirs, sim)?;
            let done = done.ok_or_else(|| anyhow::anyhow!("run {} is neither done nor held", spec.index))?;
            report::send_run(&logger, k, &done, last)?;
            continue;
        };
        let progress = Progress::new(generations, &format!("{} run {} of {}", unit.name, k + 1, specs.len()));
        if let Some(cp) = &resume {
            progress.say(&format!(
                "{} run {}: resuming at generation {}",
                unit.name,
                k + 1,
                cp.next_generation
            ));
            progress.bar.set_position(cp.next_generation as u64);
        }
        let line = |r: &crate::ga::GenerationReport<'_>| progress.line(r);
        let plan = RunPlan {
            kind: RunKind::Replication { run: k + 1, of: specs.len() },
            logger: &logger,
            replay_every: None,
            bar: progress.bar.clone(),
            before_last_files: None,
            on_generation: Some(&line),
        };
        let outcome = run::run_one(&*sim, pool, &folder, &plan, resume)?;
        if !outcome.completed {
            progress.bar.abandon();
            logger.abandon()?;
            return Ok(None);
        }
        if let Some(s) = outcome.history.last() {
            progress.done(&format!("best {:.3} mean {:.3} at generation {}", s.best, s.mean, s.generation));
        }
    }
    // The report's numbers, figures and replays come from the runs' folders, as `report` reads them.
    let runs = report::read_unit(study, unit, &dirs, seed.as_ref(), true)?;
    let r = report::experiment_report(study, unit, &runs, &c.out.join("figures"))?;
    let histories: Vec<Vec<GenerationStats>> = runs.iter().map(|r| r.history.clone()).collect();
    report::close_recording(logger, &histories, &r, &runs, generations)?;
    Ok(Some(r))
}

fn print_summary(reports: &[ExperimentReport]) {
    for r in reports {
        let last = r.at.last();
        eprintln!(
            "{}: best {} average {} at generation {}; tested best: {:.3} over {} lives, {} ({:.1} s of runs)",
            r.name,
            last.map_or("-".into(), |a| format!("{:.3}±{:.3}", a.1, a.2)),
            last.map_or("-".into(), |a| format!("{:.3}±{:.3}", a.3, a.4)),
            last.map_or(0, |a| a.0),
            r.test_mean_fitness,
            r.test_lives,
            r.terms.said(r.test_kills, Some(r.test_collisions)),
            r.wall_secs
        );
    }
}
