//! `neurogen evolve`: one experiment, its output folder and its recording.

use std::path::PathBuf;
use std::process::ExitCode;

use super::setup::{progress_bar, settings_from, sinks_from};
use crate::cli::EvolveArgs;
use neurogen::error::{InputError, check_output_dir};
use neurogen::ga::thread_pool;
use neurogen::log::{LogMsg, Logger};
use neurogen::run::{self, Checkpoint, FolderState, RunFolder, RunKind, RunPlan};
use neurogen::sim::Sim;

pub fn run(args: EvolveArgs) -> anyhow::Result<ExitCode> {
    // A resumed run's folder is held before its checkpoint is read: no other process changes it
    // between the check and the run.
    let (sim, folder, resume, sinks) = match &args.resume {
        Some(dir) => {
            let (sim, folder, cp) = resumed(dir)?;
            let sinks = sinks(&args, &recording_name(&sim.settings.name, dir))?;
            (sim, folder, Some(cp), sinks)
        }
        None => {
            let settings = settings_from(&args.experiment)?;
            let out = args.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(&settings.name));
            check_output_dir("--out", &out)?;
            let sim = Sim::from_settings(settings)?;
            let sinks = sinks(&args, &recording_name(&sim.settings.name, &out))?;
            let folder = fresh(&out, &sim, args.replace)?;
            (sim, folder, None, sinks)
        }
    };
    let name = sim.settings.name.clone();
    let extra: Vec<(String, String)> = args
        .replay_every
        .map(|n| {
            (0..=sim.settings.ga.generations)
                .step_by(n as usize)
                .map(|g| (run::every_nth_label(g), format!("best of generation {g}")))
                .collect()
        })
        .unwrap_or_default();
    let pool = thread_pool(args.threads)?;
    let ga_settings = &sim.settings.ga;
    // The inputs are all good: the recording starts.
    let logger = match &sinks {
        Some(sinks) => Logger::start(
            sinks,
            &name,
            neurogen::scene::evolution_blueprint(
                &extra,
                sim.settings.is_modular(),
                sim.settings.ga.algorithm.is_multi_objective(),
            ),
        )?,
        None => Logger::disabled(),
    };
    logger.send(LogMsg::World {
        prefix: String::new(),
        environment: sim.environment.clone(),
        robot: sim.settings.robot.clone(),
    });
    logger.send(LogMsg::Event { generation: None, text: run::describe(&sim) });
    run::catch_interrupt();

    let plan = RunPlan {
        kind: if resume.is_some() { RunKind::Resumed } else { RunKind::Single },
        logger: &logger,
        replay_every: args.replay_every.map(|n| n as usize),
        bar: progress_bar(ga_settings.generations as u64 + 1, &name),
        before_last_files: None,
    };
    if let Some(cp) = &resume {
        eprintln!("{name}: resuming at generation {} from {}", cp.next_generation, folder.dir.display());
        plan.bar.set_position(cp.next_generation as u64);
    }
    let outcome = run::run_one(&sim, &pool, &folder, &plan, resume)?;
    plan.bar.finish();
    let (Some(last), Some(summary)) = (outcome.history.last(), outcome.summary.as_ref()) else {
        logger.finish()?;
        return Ok(ExitCode::SUCCESS);
    };
    let interrupted = !outcome.completed;
    let saved = logger.saved_to().map(|p| p.display().to_string());
    logger.finish()?;
    eprintln!("{summary}");
    eprintln!(
        "outputs in {}{}",
        folder.dir.display(),
        saved.map_or(String::new(), |p| format!("; recording {p}"))
    );
    if interrupted {
        eprintln!(
            "neurogen: interrupted after generation {}: the outputs and the recording are complete up to it; \
             `neurogen evolve --resume {}` goes on from there",
            last.generation,
            folder.dir.display()
        );
        return Ok(ExitCode::from(130));
    }
    Ok(ExitCode::SUCCESS)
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
fn sinks(args: &EvolveArgs, name: &str) -> anyhow::Result<Option<neurogen::log::Sinks>> {
    if args.no_recording {
        return Ok(None);
    }
    Ok(Some(sinks_from(&args.record, PathBuf::from("recordings").join(format!("{name}.rrd")))?))
}

/// The stopped run in `dir`, held, with its checkpoint checked against the folder's settings.
fn resumed(dir: &std::path::Path) -> anyhow::Result<(Sim, RunFolder, Checkpoint)> {
    if !dir.is_dir() {
        return Err(
            InputError::refused(dir.display().to_string(), "no such folder: nothing to resume").into()
        );
    }
    // Held first: a folder another process is writing is refused as in use, whatever it holds yet.
    let folder = RunFolder::create(dir)?;
    let sim = Sim::from_settings(run::settings_of(dir)?)?;
    let cp = run::checked_checkpoint(dir, &sim.settings)?;
    Ok((sim, folder, cp))
}

/// `out`, held for a fresh run of `sim`: refused when it holds a run of other settings, unless
/// `replace`.
fn fresh(out: &std::path::Path, sim: &Sim, replace: bool) -> anyhow::Result<RunFolder> {
    let folder = RunFolder::create(out)?;
    match FolderState::of(out, &sim.settings)? {
        FolderState::Foreign { example } => Err(FolderState::foreign(out, &example).into()),
        FolderState::Other { difference } if !replace => {
            Err(FolderState::refusal(out, &difference, "--replace").into())
        }
        FolderState::Same { finished: false, checkpoint: true } => {
            eprintln!(
                "{}: holds a stopped run of the same settings; starting it again (`neurogen evolve --resume {}` \
                 would go on from its checkpoint)",
                out.display(),
                out.display()
            );
            Ok(folder)
        }
        _ => Ok(folder),
    }
}
