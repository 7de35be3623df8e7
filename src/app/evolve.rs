//! `neurogen evolve`: one experiment, its output folder and its recording.

use std::path::PathBuf;
use std::process::ExitCode;

use super::setup::{progress_bar, settings_from, sinks_from, thread_pool};
use crate::cli::EvolveArgs;
use crate::log::{LogMsg, Logger};
use crate::run::{self, Checkpoint, RunFolder, RunKind, RunPlan};
use crate::sim::Sim;

pub fn run(args: EvolveArgs) -> anyhow::Result<ExitCode> {
    let (settings, resume) = match &args.resume {
        Some(dir) => {
            let config = dir.join(run::SETTINGS_FILE);
            let settings =
                settings_from(&crate::cli::ExperimentArgs { config: Some(config), ..Default::default() })?;
            let cp = Checkpoint::load(dir)?;
            let len = settings.controller.genome_len();
            if cp.genomes.is_empty() || cp.genomes.iter().any(|g| g.0.len() != len) {
                return Err(crate::error::InputError::Field {
                    file: dir.join(run::CHECKPOINT_FILE).display().to_string(),
                    field: "genomes".into(),
                    expected: format!("genomes of {len} genes, as the run's settings.toml's controller has"),
                }
                .into());
            }
            (settings, Some(cp))
        }
        None => (settings_from(&args.experiment)?, None),
    };
    let name = settings.name.clone();
    let out = match &args.resume {
        Some(dir) => dir.clone(),
        None => args.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(&name)),
    };
    let sinks = if args.no_recording {
        None
    } else {
        Some(sinks_from(&args.record, PathBuf::from("recordings").join(format!("{name}.rrd")))?)
    };
    if args.replay_every == Some(0) {
        return Err(crate::error::InputError::Field {
            file: "command line".into(),
            field: "--replay-every".into(),
            expected: "a number of generations above 0".into(),
        }
        .into());
    }
    let extra: Vec<(String, String)> = args
        .replay_every
        .map(|n| {
            (0..=settings.ga.generations)
                .step_by(n.max(1))
                .map(|g| (run::every_nth_label(g), format!("best of generation {g}")))
                .collect()
        })
        .unwrap_or_default();
    let sim = Sim::from_settings(settings)?;
    let pool = thread_pool(args.threads)?;
    let folder = RunFolder::create(&out)?;
    let ga_settings = &sim.settings.ga;
    // The inputs are all good: the recording starts.
    let logger = match &sinks {
        Some(sinks) => Logger::start(
            sinks,
            &name,
            crate::scene::evolution_blueprint(
                &extra,
                sim.settings.is_modular(),
                sim.settings.ga.algorithm == crate::spec::Algorithm::Nsga2,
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
        replay_every: args.replay_every,
        bar: progress_bar(ga_settings.generations as u64 + 1, &name),
        before_last_files: None,
    };
    if let Some(cp) = &resume {
        eprintln!("{name}: resuming at generation {} from {}", cp.next_generation, out.display());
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
    eprintln!("outputs in {}{}", out.display(), saved.map_or(String::new(), |p| format!("; recording {p}")));
    if interrupted {
        eprintln!(
            "neurogen: interrupted after generation {}: the outputs and the recording are complete up to it",
            last.generation
        );
        return Ok(ExitCode::from(130));
    }
    Ok(ExitCode::SUCCESS)
}
