//! `neurogen evolve`: one experiment, its output folder and its recording.

use crate::app::Exit;
use std::path::PathBuf;

use super::setup::{Progress, keep_serving, settings_from, sinks_from};
use crate::cli::EvolveArgs;
use crate::ga::{GenerationStats, thread_pool};
use crate::log::Sinks;
use crate::run::{self, Checkpoint, RunFolder, RunKind, RunPlan, RunRequest};
use crate::task::Task;

/// Everything `evolve` runs with, checked before any work: the simulator, the run's folder (held
/// by this process), the checkpoint a resumed run goes on from, where the recording goes.
struct Config {
    sim: Box<dyn Task>,
    folder: RunFolder,
    resume: Option<Checkpoint>,
    sinks: Option<Sinks>,
    /// The best of every Nth generation replayed into the recording too.
    replay_every: Option<usize>,
    threads: usize,
}

impl Config {
    /// A resumed run's folder is held before its checkpoint is read: no other process changes it
    /// between the check and the run.
    fn from_args(args: &EvolveArgs) -> anyhow::Result<Config> {
        let request = match &args.resume {
            Some(dir) => RunRequest::Resume(dir.clone()),
            None => RunRequest::Fresh {
                settings: Box::new(settings_from(&args.experiment)?),
                out: args.out.clone(),
                replace: args.replace,
            },
        };
        let mut recording = None;
        let opened = request.open("--out", &run::CLI_OPTIONS, |task, dir| {
            recording = Some(sinks(args, &recording_name(&task.settings().name, dir))?);
            Ok(())
        })?;
        let replay_every = args.replay_every.map(|n| n as usize);
        Ok(Config {
            sim: opened.task,
            folder: opened.folder,
            resume: opened.checkpoint,
            sinks: recording.flatten(),
            replay_every,
            threads: args.threads,
        })
    }
}

pub fn run(args: EvolveArgs) -> anyhow::Result<Exit> {
    let mut config = Config::from_args(&args)?;
    let pool = thread_pool(config.threads)?;
    let logger = run::evolution_recording(&*config.sim, config.sinks.as_ref(), config.replay_every)?;
    run::catch_interrupt();
    let resume = config.resume.take();
    let (sim, folder) = (&*config.sim, &config.folder);
    let name = &sim.settings().name;
    let progress = Progress::new(sim.settings().ga.generations, name);
    let line = |r: &crate::ga::GenerationReport<'_>| progress.line(r);
    let plan = RunPlan {
        kind: if resume.is_some() { RunKind::Resumed } else { RunKind::Single },
        logger: &logger,
        replay_every: config.replay_every,
        bar: progress.bar.clone(),
        before_last_files: None,
        on_generation: Some(&line),
    };
    if let Some(cp) = &resume {
        eprintln!("{name}: resuming at generation {} from {}", cp.next_generation, folder.dir.display());
        plan.bar.set_position(cp.next_generation as u64);
    }
    let outcome = run::run_one(sim, &pool, folder, &plan, resume)?;
    plan.bar.finish();
    draw_fitness(sim, &folder.dir, &outcome.history)?;
    let saved = logger.saved_to().map(|p| p.display().to_string());
    logger.finish()?;
    let code = said(&outcome, &folder.dir, saved);
    keep_serving(config.sinks.as_ref().and_then(|s| s.web.as_ref()));
    Ok(code)
}

/// The run's fitness per generation as a figure in its folder (`fitness.svg`, `fitness.png`),
/// drawn as the report's figure (a) draws an experiment's: what a run's page shows.
fn draw_fitness(sim: &dyn Task, dir: &std::path::Path, history: &[GenerationStats]) -> anyhow::Result<()> {
    if history.is_empty() {
        return Ok(());
    }
    let runs = [history.to_vec()];
    let range = crate::figures::fitness_axis(sim.fitness_range(), &runs);
    let title = format!("{}: fitness per generation", sim.settings().name);
    crate::figures::fitness(&dir.join(run::FITNESS_FIGURE), &title, &runs, range)?;
    Ok(())
}

/// What the run says at its end, and its exit code (130 when it was stopped).
fn said(outcome: &run::RunOutcome, dir: &std::path::Path, saved: Option<String>) -> Exit {
    let (Some(last), Some(summary)) = (outcome.history.last(), outcome.summary.as_ref()) else {
        return Exit::SUCCESS;
    };
    eprintln!("{summary}");
    eprintln!("outputs in {}{}", dir.display(), saved.map_or(String::new(), |p| format!("; recording {p}")));
    if outcome.completed {
        return Exit::SUCCESS;
    }
    // A run stopped in generation 0 has bred nothing yet, so no checkpoint: it starts again.
    let next = if dir.join(run::CHECKPOINT_FILE).is_file() {
        format!("`neurogen evolve --resume {}` goes on from there", dir.display())
    } else {
        "it stopped before its first checkpoint, so there is nothing to resume: run the same command again \
         to start it over"
            .to_string()
    };
    eprintln!(
        "neurogen: interrupted after generation {}: the outputs and the recording are complete up to it; {next}",
        last.generation,
    );
    Exit::INTERRUPTED
}

/// The default recording's name: the run's, and its folder's where that is another (two runs of
/// one name in two folders never share a recording).
pub fn recording_name(name: &str, folder: &std::path::Path) -> String {
    match folder.file_name().map(|f| f.to_string_lossy().into_owned()) {
        Some(leaf) if leaf != name => super::setup::file_name(&format!("{name}-{leaf}")),
        _ => name.to_string(),
    }
}

/// Where the recording goes (`recordings/NAME.rrd` by default), checked; None with
/// `--no-recording`.
fn sinks(args: &EvolveArgs, name: &str) -> anyhow::Result<Option<Sinks>> {
    if args.no_recording {
        return Ok(None);
    }
    Ok(Some(sinks_from(&args.record, PathBuf::from("recordings").join(format!("{name}.rrd")))?))
}
