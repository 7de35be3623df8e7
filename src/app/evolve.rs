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

/// How one run is watched and recorded.
pub struct RunPlan<'a> {
    pub logger: &'a Logger,
    /// The series the fitness curves go under (`run_1` ...); None for a lone run.
    pub series: Option<String>,
    /// Replay the best of generation 0 as "before" (a lone run does; a reproduction chooses later).
    pub replay_before: bool,
    pub replay_every: Option<usize>,
    pub bar: ProgressBar,
    /// The recording's last run: its fitness figure is whole once its generations are.
    pub last_run: bool,
    /// The recording ends with this run (a lone run's does): once the champion is chosen, its
    /// "after" replay and the run's summary are logged and the recording is closed, so that its
    /// footer is written while the run's files are. A reproduction replays the best of its runs
    /// at the end.
    pub finish_recording: bool,
}

/// What one run leaves besides its files.
pub struct RunOutcome {
    pub history: Vec<crate::ga::GenerationStats>,
    pub champion: Option<crate::ga::Champion>,
    /// The run in one line (`run_summary`), once it has a champion.
    pub summary: Option<String>,
    pub completed: bool,
}

/// What watches the evolution: the progress bar, the recording, Ctrl-C, and `population.csv`.
struct Watcher<'a> {
    sim: &'a Sim,
    plan: &'a RunPlan<'a>,
    persist: &'a Persister,
}

/// What the persistence thread is told, in order.
enum Persist {
    Generation(Vec<Evaluated>, crate::ga::GenerationStats),
    Bred(usize, Vec<crate::brain::Genome>),
    Finish { completed: bool },
}

/// The run's files that grow every generation (population.csv, the statistics log, the
/// checkpoint) written on a thread of their own, so the evolution never waits for formatting or
/// disks. Messages are handled in order: a checkpoint always matches the rows before it.
struct Persister {
    tx: Option<crossbeam_channel::Sender<Persist>>,
    thread: Option<std::thread::JoinHandle<anyhow::Result<()>>>,
}

impl Persister {
    fn start(
        dir: PathBuf,
        mut population: output::PopulationWriter,
        mut history: output::HistoryLog,
        mut history_bytes: u64,
    ) -> anyhow::Result<Persister> {
        let (tx, rx) = crossbeam_channel::bounded::<Persist>(4);
        let thread = std::thread::Builder::new().name("run-files".into()).spawn(move || {
            for msg in rx {
                match msg {
                    Persist::Generation(ranked, stats) => {
                        population.append(stats.generation, &ranked)?;
                        history_bytes = history.append(&stats)?;
                    }
                    Persist::Bred(next_generation, genomes) => {
                        let cp = output::Checkpoint {
                            next_generation,
                            genomes,
                            population_bytes: population.sync()?,
                            history_bytes,
                        };
                        output::write_atomic(
                            &dir.join(output::CHECKPOINT_FILE),
                            serde_json::to_string(&cp)?.as_bytes(),
                        )?;
                    }
                    Persist::Finish { completed } => {
                        if completed {
                            // The checkpoint and the log stay until stats.csv and best.json are
                            // written: a run killed before then resumes at its last generation.
                            population.finish()?;
                            drop(history);
                        } else {
                            // Stopped early: the partial files and the checkpoint stay for --resume.
                            population.sync()?;
                        }
                        break;
                    }
                }
            }
            Ok(())
        })?;
        Ok(Persister { tx: Some(tx), thread: Some(thread) })
    }

    fn send(&self, msg: Persist) {
        if let Some(tx) = &self.tx {
            // A thread that stopped on an error reports it from finish().
            let _ = tx.send(msg);
        }
    }

    fn finish(mut self, completed: bool) -> anyhow::Result<()> {
        self.send(Persist::Finish { completed });
        drop(self.tx.take());
        match self.thread.take() {
            Some(t) => t.join().map_err(|_| anyhow::anyhow!("the run-files thread panicked"))?,
            None => Ok(()),
        }
    }
}

impl Observer for Watcher<'_> {
    fn bred(&mut self, next_generation: usize, genomes: &[crate::brain::Genome]) -> ControlFlow<()> {
        self.persist.send(Persist::Bred(next_generation, genomes.to_vec()));
        ControlFlow::Continue(())
    }

    fn generation(&mut self, r: &GenerationReport<'_>) -> ControlFlow<()> {
        let g = r.stats.generation;
        let plan = self.plan;
        plan.bar.set_message(format!("best {:.3}  mean {:.3}", r.stats.best, r.stats.mean));
        plan.bar.inc(1);
        self.persist.send(Persist::Generation(r.ranked.to_vec(), r.stats.clone()));
        let stop = if INTERRUPTED.load(Ordering::SeqCst) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        };
        let logger = plan.logger;
        if !logger.is_enabled() {
            return stop;
        }
        let killed = r.ranked.iter().filter(|e| e.outcome.kill.is_some()).count();
        logger.send(LogMsg::Generation { series: plan.series.clone(), stats: r.stats.clone(), killed });
        if g == 0 && plan.replay_before {
            logger.send(LogMsg::Replay(Box::new(before_replay(self.sim, &r.ranked[0], ""))));
        }
        if plan.replay_every.is_some_and(|n| n > 0 && g % n == 0) {
            let title = format!("best of generation {g}");
            let label = every_nth_label(g);
            logger.send(LogMsg::Replay(Box::new(replay_evaluated(self.sim, &r.ranked[0], g, &label, title))));
        }
        stop
    }
}

/// Evolves one run into `folder` (settings.toml, stats.csv, population.csv, best.json), logging
/// as `plan` says. Stops early, with complete files, on Ctrl-C.
pub fn run_one(
    sim: &Sim,
    pool: &rayon::ThreadPool,
    folder: &RunFolder,
    plan: &RunPlan<'_>,
    resume: Option<output::Checkpoint>,
) -> anyhow::Result<RunOutcome> {
    let started = Instant::now();
    let (evolution, persist) = match resume {
        None => {
            folder.write(output::SETTINGS_FILE, &sim.settings.to_toml())?;
            let population = output::PopulationWriter::create(&folder.dir)?;
            let history = output::HistoryLog::create(&folder.dir)?;
            let persist = Persister::start(folder.dir.clone(), population, history, 0)?;
            let mut watcher = Watcher { sim, plan, persist: &persist };
            let evolution = pool.install(|| ga::evolve(sim, &mut watcher));
            (evolution, persist)
        }
        Some(cp) => {
            let population = output::PopulationWriter::resume(&folder.dir, cp.population_bytes)?;
            let (history, so_far) = output::HistoryLog::resume(&folder.dir, cp.history_bytes)?;
            let persist = Persister::start(folder.dir.clone(), population, history, cp.history_bytes)?;
            let mut watcher = Watcher { sim, plan, persist: &persist };
            let evolution =
                pool.install(|| ga::evolve_from(sim, cp.genomes, cp.next_generation, so_far, &mut watcher));
            (evolution, persist)
        }
    };
    let logger = plan.logger;
    logger.send(LogMsg::GenerationsDone { figure: plan.last_run });
    // The final tests run while the run-files thread finishes its files. A lone run's recording
    // is finished as soon as its champion is known (the "after" replay, the summary, the footer)
    // while the files are.
    let ga_settings = &sim.settings.ga;
    let champion = evolution.history.last().map(|last| {
        let champion = pool.install(|| {
            ga::select_champion(
                sim,
                &evolution.last,
                ga_settings.final_candidates,
                ga_settings.final_test_lives,
            )
        });
        let summary = run_summary(sim, &evolution.history, &champion, started.elapsed().as_secs_f64());
        if plan.finish_recording {
            if logger.is_enabled() {
                logger.send(LogMsg::Replay(Box::new(after_replay(sim, &champion, last.generation, ""))));
            }
            logger.send(LogMsg::Event { generation: Some(last.generation), text: summary.clone() });
            if !evolution.completed {
                logger.send(LogMsg::Event {
                    generation: Some(last.generation),
                    text: format!("interrupted after generation {}", last.generation),
                });
            }
            logger.close();
        }
        (champion, last.generation, summary)
    });
    persist.finish(evolution.completed)?;
    // For the resume tests: die as a kill would, in the window between the end of the evolution
    // and the run's last files.
    if std::env::var_os("NEUROGEN_FAILPOINT_AFTER_EVOLUTION").is_some() {
        std::process::abort();
    }
    folder.write(output::STATS_FILE, &output::stats_csv(&evolution.history))?;
    if let Some((champion, last_generation, _)) = &champion {
        folder
            .write(output::BEST_FILE, &output::best_json(champion, *last_generation, &sim.settings.name))?;
        if evolution.completed {
            output::HistoryLog::remove_from(&folder.dir);
            let _ = std::fs::remove_file(folder.dir.join(output::CHECKPOINT_FILE));
        }
    }
    let (champion, summary) = champion.map(|(c, _, s)| (c, s)).unzip();
    Ok(RunOutcome { history: evolution.history, champion, summary, completed: evolution.completed })
}

/// The "after" replay of a run's final best: its own life in the last generation.
pub fn replay_after(sim: &Sim, outcome: &RunOutcome, title_prefix: &str) -> Option<Replay> {
    let (champion, last) = (outcome.champion.as_ref()?, outcome.history.last()?);
    Some(after_replay(sim, champion, last.generation, title_prefix))
}

fn after_replay(sim: &Sim, champion: &ga::Champion, last_generation: usize, title_prefix: &str) -> Replay {
    let title =
        format!("{title_prefix}best after evolution (generation {last_generation}, rank {})", champion.rank);
    replay_evaluated(sim, &champion.individual, last_generation, "after", title)
}

/// The "before" replay: the best of generation 0, its own life.
pub fn replay_before(sim: &Sim, outcome: &RunOutcome, title_prefix: &str) -> Option<Replay> {
    Some(before_replay(sim, &outcome.history.first()?.best_individual, title_prefix))
}

fn before_replay(sim: &Sim, best_of_generation_0: &Evaluated, title_prefix: &str) -> Replay {
    let title = format!("{title_prefix}best before evolution (generation 0)");
    replay_evaluated(sim, best_of_generation_0, 0, "before", title)
}

pub fn run(args: EvolveArgs) -> anyhow::Result<ExitCode> {
    let (settings, resume) = match &args.resume {
        Some(dir) => {
            let config = dir.join(output::SETTINGS_FILE);
            let settings =
                settings_from(&crate::cli::ExperimentArgs { config: Some(config), ..Default::default() })?;
            (settings, Some(output::Checkpoint::load(dir)?))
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
                .map(|g| (every_nth_label(g), format!("best of generation {g}")))
                .collect()
        })
        .unwrap_or_default();
    let sim = build_sim(settings)?;
    let pool = thread_pool(args.threads)?;
    let folder = RunFolder::create(&out)?;
    let ga_settings = &sim.settings.ga;
    // The inputs are all good: the recording starts.
    let logger = match &sinks {
        Some(sinks) => {
            Logger::start(sinks, &name, log::evolution_blueprint(&extra, sim.settings.is_modular()))?
        }
        None => Logger::disabled(),
    };
    logger.send(LogMsg::World { environment: sim.environment.clone(), robot: sim.settings.robot.clone() });
    logger.send(LogMsg::Event { generation: None, text: describe(&sim) });
    catch_interrupt();

    let plan = RunPlan {
        logger: &logger,
        series: None,
        replay_before: resume.is_none(),
        replay_every: args.replay_every,
        bar: progress_bar(ga_settings.generations as u64 + 1, &name),
        last_run: true,
        finish_recording: true,
    };
    if let Some(cp) = &resume {
        eprintln!("{name}: resuming at generation {} from {}", cp.next_generation, out.display());
        plan.bar.set_position(cp.next_generation as u64);
    }
    let outcome = run_one(&sim, &pool, &folder, &plan, resume)?;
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

/// A run in one line, for the event log and the terminal.
fn run_summary(
    sim: &Sim,
    history: &[crate::ga::GenerationStats],
    champion: &ga::Champion,
    secs: f64,
) -> String {
    let (generations, last) = (history.len(), history.last());
    format!(
        "{}: {generations} generations in {secs:.1} s; last generation best {:.4}, mean {:.4}; final best (rank {}) {:.4} over {} test lives, {} killed",
        sim.settings.name,
        last.map_or(f64::NAN, |l| l.best),
        last.map_or(f64::NAN, |l| l.mean),
        champion.rank,
        champion.test_mean_fitness,
        sim.settings.ga.final_test_lives,
        champion.test_kills,
    )
}

/// The run's settings in one line, for the event log.
pub fn describe(sim: &Sim) -> String {
    let s = &sim.settings;
    format!(
        "{}: {} mode in {}, seed {}, population {}, {} generations, {} life steps, sensors {:?}",
        s.name,
        if s.is_modular() { "modular" } else { "obstacle avoidance" },
        sim.environment.name,
        s.seed,
        s.ga.population,
        s.ga.generations,
        s.ga.life_steps,
        s.sensors.used
    )
}
