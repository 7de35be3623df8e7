//! `neurogen evolve`: one experiment, its output folder and its recording.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use indicatif::ProgressBar;

use super::{build_sim, progress_bar, settings_from, thread_pool};
use crate::brain::Genome;
use crate::cli::{EvolveArgs, RecordArgs};
use crate::ga::{self, Evaluated, GenerationReport, Observer};
use crate::log::{self, LogMsg, Logger, Replay, Sinks};
use crate::output::{self, RunFolder};
use crate::rng::SimRng;
use crate::sim::{Pose, Sim};

/// Set by Ctrl-C: the run stops after the generation under way and saves what it has.
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Installs the Ctrl-C handler once per process.
pub fn catch_interrupt() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        if let Err(e) = ctrlc::set_handler(|| {
            // Never exit from here: the recording's footer is written when the stream is dropped.
            if !INTERRUPTED.swap(true, Ordering::SeqCst) {
                eprintln!(
                    "\nneurogen: interrupted: finishing the generation under way and closing the recording"
                );
            }
        }) {
            eprintln!("neurogen: warning: Ctrl-C will not be caught ({e})");
        }
    });
}

/// The sinks the flags name; `default_save` when they name none.
pub fn sinks_from(args: &RecordArgs, default_save: PathBuf) -> anyhow::Result<Sinks> {
    let mut sinks = Sinks { save: args.save.clone(), spawn: args.spawn, connect: args.connect.clone() };
    if sinks.is_empty() {
        sinks.save = Some(default_save);
    }
    sinks.validate()?;
    Ok(sinks)
}

/// A life lived again step by step, with everything logged. The same genome, start and generator
/// give the same life as in evolution.
pub fn replay(
    sim: &Sim,
    genome: &Genome,
    start: Pose,
    rng: &mut SimRng,
    label: &str,
    title: String,
    generation: Option<usize>,
) -> Replay {
    let mut steps = Vec::with_capacity(sim.settings.ga.life_steps);
    let outcome = sim.live(genome, start, rng, |r| steps.push(r.clone()));
    Replay {
        label: label.to_string(),
        title,
        generation,
        start,
        steps,
        outcome,
        life_steps: sim.settings.ga.life_steps,
    }
}

/// The replay of an individual's own life in `generation`, exactly as it was evaluated.
fn replay_evaluated(sim: &Sim, e: &Evaluated, generation: usize, label: &str, title: String) -> Replay {
    let mut rng = ga::evaluation_rng(sim.settings.seed, generation, e.index);
    // The evaluation drew the start pose first; draw it again to stand at the same place in the stream.
    let start = sim.random_pose(&mut rng).unwrap_or(e.start);
    replay(sim, &e.genome, start, &mut rng, label, title, Some(generation))
}

pub fn every_nth_label(generation: usize) -> String {
    format!("generation_{generation:03}")
}

/// What watches the evolution: the progress bar, the recording, Ctrl-C, and the populations kept
/// for `population.csv`.
struct Watcher<'a> {
    sim: &'a Sim,
    bar: ProgressBar,
    logger: &'a Logger,
    replay_every: Option<usize>,
    populations: Vec<(usize, Vec<Evaluated>)>,
}

impl Observer for Watcher<'_> {
    fn generation(&mut self, r: &GenerationReport<'_>) -> ControlFlow<()> {
        let g = r.stats.generation;
        self.bar.set_message(format!("best {:.3}  mean {:.3}", r.stats.best, r.stats.mean));
        self.bar.inc(1);
        self.populations.push((g, r.ranked.to_vec()));
        let stop = if INTERRUPTED.load(Ordering::SeqCst) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        };
        if !self.logger.is_enabled() {
            return stop;
        }
        let killed = r.ranked.iter().filter(|e| e.outcome.kill.is_some()).count();
        self.logger.send(LogMsg::Generation { series: None, stats: r.stats.clone(), killed });
        if g == 0 {
            let title = "best before evolution (generation 0)".to_string();
            self.logger.send(LogMsg::Replay(Box::new(replay_evaluated(
                self.sim,
                &r.ranked[0],
                0,
                "before",
                title,
            ))));
        }
        if self.replay_every.is_some_and(|n| n > 0 && g % n == 0) {
            let title = format!("best of generation {g}");
            let label = every_nth_label(g);
            self.logger.send(LogMsg::Replay(Box::new(replay_evaluated(
                self.sim,
                &r.ranked[0],
                g,
                &label,
                title,
            ))));
        }
        stop
    }
}

pub fn run(args: EvolveArgs) -> anyhow::Result<ExitCode> {
    let settings = settings_from(&args.experiment)?;
    let sim = build_sim(settings)?;
    let name = sim.settings.name.clone();
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(&name));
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
    let pool = thread_pool(args.threads)?;
    let folder = RunFolder::create(&out)?;
    folder.write(output::SETTINGS_FILE, &sim.settings.to_toml())?;

    let ga_settings = &sim.settings.ga;
    let extra: Vec<(String, String)> = args
        .replay_every
        .map(|n| {
            (0..=ga_settings.generations)
                .step_by(n.max(1))
                .map(|g| (every_nth_label(g), format!("best of generation {g}")))
                .collect()
        })
        .unwrap_or_default();
    let logger = match &sinks {
        Some(sinks) => Logger::start(
            sinks,
            &name,
            log::evolution_blueprint(&extra, sim.settings.is_modular()),
            sim.environment.clone(),
            sim.settings.robot.clone(),
        )?,
        None => Logger::disabled(),
    };
    logger.send(LogMsg::World { environment: sim.environment.clone(), robot: sim.settings.robot.clone() });
    logger.send(LogMsg::Event {
        generation: None,
        text: format!(
            "{name}: seed {}, population {}, {} generations, {} life steps, sensors {:?}",
            sim.settings.seed,
            ga_settings.population,
            ga_settings.generations,
            ga_settings.life_steps,
            sim.settings.sensors.used
        ),
    });
    catch_interrupt();

    let started = Instant::now();
    let mut watcher = Watcher {
        sim: &sim,
        bar: progress_bar(ga_settings.generations as u64 + 1, &name),
        logger: &logger,
        replay_every: args.replay_every,
        populations: Vec::new(),
    };
    let evolution = pool.install(|| ga::evolve(&sim, &mut watcher));
    watcher.bar.finish();
    let populations = std::mem::take(&mut watcher.populations);
    drop(watcher);

    folder.write(output::STATS_FILE, &output::stats_csv(&evolution.history))?;
    folder.write(output::POPULATION_FILE, &output::population_csv(&populations))?;
    let Some(last) = evolution.history.last() else {
        logger.finish()?;
        return Ok(ExitCode::SUCCESS);
    };
    let champion = pool.install(|| {
        ga::select_champion(&sim, &evolution.last, ga_settings.final_candidates, ga_settings.final_test_lives)
    });
    folder.write(output::BEST_FILE, &output::best_json(&champion, last.generation, &name))?;
    if logger.is_enabled() {
        let title = format!("best after evolution (generation {}, rank {})", last.generation, champion.rank);
        logger.send(LogMsg::Replay(Box::new(replay_evaluated(
            &sim,
            &champion.individual,
            last.generation,
            "after",
            title,
        ))));
    }
    let summary = format!(
        "{name}: {} generations in {:.1} s; last generation best {:.4}, mean {:.4}; final best (rank {}) {:.4} over {} test lives, {} killed",
        evolution.history.len(),
        started.elapsed().as_secs_f64(),
        last.best,
        last.mean,
        champion.rank,
        champion.test_mean_fitness,
        ga_settings.final_test_lives,
        champion.test_kills,
    );
    logger.send(LogMsg::Event { generation: Some(last.generation), text: summary.clone() });
    let interrupted = !evolution.completed;
    if interrupted {
        logger.send(LogMsg::Event {
            generation: Some(last.generation),
            text: format!("interrupted after generation {}", last.generation),
        });
    }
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
