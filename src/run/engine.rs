//! The run engine that `evolve`, `reproduce` and `replay` share: one run evolved into its folder
//! (with a checkpoint every generation, resumable), watched by the progress bar, the recording and
//! Ctrl-C; and the replays of its individuals' own lives.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use indicatif::ProgressBar;

use super::files::{self, ChampionRecord, Checkpoint, HistoryLog, PopulationWriter, RunRecord};
use super::folder::RunFolder;
use crate::brain::Genome;
use crate::ga::{self, Champion, Evaluated, GenerationReport, GenerationStats, Observer};
use crate::log::{LogMsg, Logger, Sinks};
use crate::scene::{Replay, TRAIL_STEPS, paths};
use crate::sim::Pose;
use crate::task::Task;

/// Set by Ctrl-C: the run stops after the generation under way and saves what it has.
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Set while a finished run's recording is only being served (`--serve-web`): Ctrl-C then stops
/// the serving.
pub static SERVING: AtomicBool = AtomicBool::new(false);

/// Installs the Ctrl-C handler once per process.
pub fn catch_interrupt() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        if let Err(e) = ctrlc::set_handler(|| {
            // Never exit from here: the recording's footer is written when the stream is dropped.
            if SERVING.load(Ordering::SeqCst) {
                INTERRUPTED.store(true, Ordering::SeqCst);
                eprintln!("\nneurogen: stopped serving");
            } else if !INTERRUPTED.swap(true, Ordering::SeqCst) {
                eprintln!(
                    "\nneurogen: interrupted: finishing the generation under way, then closing the files and the recording"
                );
            }
        }) {
            eprintln!("neurogen: warning: Ctrl-C will not be caught ({e})");
        }
    });
}

/// What kind of run this is, which decides how it is recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunKind {
    /// `evolve`: a recording of its own, with the best of generation 0 relived as "before", and
    /// closed (the "after" replay, the summary, the footer) as soon as the champion is known.
    Single,
    /// `evolve --resume`: as `Single`, without the "before" replay (generation 0 is not relived).
    Resumed,
    /// Run `run` (from 1) of a reproduction's `of`: its series under `run_N` in the experiment's
    /// recording, which the reproduction ends itself with the best of its runs.
    Replication {
        /// This run's number, from 1.
        run: usize,
        /// How many runs the experiment has.
        of: usize,
    },
}

impl RunKind {
    /// The series the fitness curves go under; None for a lone run.
    fn series(self) -> Option<String> {
        match self {
            RunKind::Replication { run, .. } => Some(format!("run_{run}")),
            RunKind::Single | RunKind::Resumed => None,
        }
    }

    /// The recording's last run: its fitness figure is whole once its generations are.
    fn last_in_recording(self) -> bool {
        match self {
            RunKind::Replication { run, of } => run == of,
            RunKind::Single | RunKind::Resumed => true,
        }
    }

    /// The recording ends with this run.
    fn owns_recording(self) -> bool {
        matches!(self, RunKind::Single | RunKind::Resumed)
    }
}

/// How one run is watched and recorded.
pub struct RunPlan<'a> {
    /// What kind of run it is.
    pub kind: RunKind,
    /// The recording's logger (a disabled one records nothing).
    pub logger: &'a Logger,
    /// Also replay the best of every Nth generation into the recording.
    pub replay_every: Option<usize>,
    /// The progress bar, advanced a generation at a time.
    pub bar: ProgressBar,
    /// A test hook, called once the evolution's files are on disk and before `stats.csv` and
    /// `best.json` are written: an error there stops the run as a kill would at that moment.
    pub before_last_files: Option<&'a (dyn Fn() -> anyhow::Result<()> + Sync)>,
    /// Called after each generation, once its files are sent (Python's per-generation callback);
    /// `Break` stops the run there as Ctrl-C would.
    pub on_generation: Option<&'a GenerationHook<'a>>,
}

/// What [`RunPlan::on_generation`] calls: `Break` stops the run.
pub type GenerationHook<'a> = dyn Fn(&GenerationReport<'_>) -> ControlFlow<()> + Sync + 'a;

/// What one run leaves besides its files.
pub struct RunOutcome {
    /// Every generation's statistics, in order.
    pub history: Vec<GenerationStats>,
    /// The final best, tested over fresh lives (None when no generation was evaluated).
    pub champion: Option<Champion>,
    /// The run in one line (`run_summary`), once it has a champion.
    pub summary: Option<String>,
    /// False when the run was stopped before its last generation.
    pub completed: bool,
    /// The last generation evaluated, ranked.
    pub last: Vec<Evaluated>,
}

/// Evolves one run into `folder` (settings.toml, stats.csv, population.csv, best.json), from
/// generation 0 or from a checkpoint, recording as `plan` says. Stops early, with complete files,
/// on Ctrl-C.
pub fn run_one(
    task: &dyn Task,
    pool: &rayon::ThreadPool,
    folder: &RunFolder,
    plan: &RunPlan<'_>,
    resume: Option<Checkpoint>,
) -> anyhow::Result<RunOutcome> {
    let started = Instant::now();
    let (persist, start) = open_files(task, folder, resume)?;
    let mut watcher = Watcher { task, plan, persist: &persist, algorithm: ga::strategy(task) };
    let evolution = pool.install(|| match start {
        None => ga::evolve(task, &mut watcher),
        Some(from) => ga::evolve_from(task, from, &mut watcher),
    });
    // Figure (a) is drawn on the paper's fitness, 0 to 1: not the maze's.
    let figure = plan.kind.last_in_recording() && task.draws_fitness_figure();
    plan.logger.send(LogMsg::GenerationsDone { figure });
    // The final tests run while the run-files thread finishes its files.
    let champion = evolution.history.last().map(|last| {
        let ga_settings = &task.settings().ga;
        let champion = pool.install(|| {
            ga::select_champion(task, &evolution, ga_settings.final_candidates, ga_settings.final_test_lives)
        });
        let summary = run_summary(task, &evolution.history, &champion, started.elapsed().as_secs_f64());
        let closing = Closing { last: last.generation, summary: &summary, completed: evolution.completed };
        close_recording(task, plan, &champion, evolution.archive.as_ref(), closing);
        (champion, summary)
    });
    persist.finish(evolution.completed)?;
    if let Some(hook) = plan.before_last_files {
        hook()?;
    }
    write_last_files(task, folder, &evolution, champion.as_ref().map(|(c, _)| c), started)?;
    let (champion, summary) = champion.unzip();
    Ok(RunOutcome {
        history: evolution.history,
        champion,
        summary,
        completed: evolution.completed,
        last: evolution.last,
    })
}

/// Where an evolution starts: a fresh run's random population, or a checkpoint's.
type Start = Option<ga::Resumed>;

/// The run's growing files, opened on their thread: new ones in a cleared folder (with the
/// run's settings written first), or a stopped run's, gone on with from its checkpoint.
fn open_files(
    task: &dyn Task,
    folder: &RunFolder,
    resume: Option<Checkpoint>,
) -> anyhow::Result<(Persister, Start)> {
    let settings_toml = task.settings().to_toml();
    let kind = task.settings().output.population;
    let (population, history, history_bytes, start) = match resume {
        None => {
            folder.clear()?;
            folder.write(files::SETTINGS_FILE, &settings_toml)?;
            let blocked = task.outcome_terms().blocked.run_column;
            let population =
                PopulationWriter::create(&folder.dir, task.settings().genome_len(), blocked, kind)?;
            (population, HistoryLog::create(&folder.dir)?, 0, None)
        }
        Some(cp) => {
            let (history, so_far) = HistoryLog::resume(&folder.dir, cp.history_bytes, cp.next_generation)?;
            let population =
                PopulationWriter::resume(&folder.dir, cp.population_bytes, kind, cp.next_generation - 1)?;
            let from = ga::Resumed {
                genomes: cp.genomes,
                first: cp.next_generation,
                history: so_far,
                archive: cp.archive,
                search: cp.search,
            };
            (population, history, cp.history_bytes, Some(from))
        }
    };
    let digest = files::settings_digest(&settings_toml);
    let shape = (task.settings().genome_len(), task.outcome_terms().blocked.run_column);
    Ok((Persister::start(folder.dir.clone(), population, history, (history_bytes, digest), shape)?, start))
}

/// How a run ended, for its recording's last lines.
struct Closing<'a> {
    last: usize,
    summary: &'a str,
    completed: bool,
}

/// A lone run's recording is finished as soon as its champion is known (the "after" replay, the
/// archive's elites, the summary, the footer) while the files are.
fn close_recording(
    task: &dyn Task,
    plan: &RunPlan<'_>,
    champion: &Champion,
    archive: Option<&ga::Archive>,
    Closing { last, summary, completed }: Closing<'_>,
) {
    if !plan.kind.owns_recording() {
        return;
    }
    let logger = plan.logger;
    if logger.is_enabled() {
        logger.send(LogMsg::Replay(Box::new(after_replay(task, champion, ""))));
        send_other_lives(logger, task, &champion.individual, champion.generation, "");
        if let Some(a) = archive {
            let frame = Box::new(crate::scene::ArchiveFrame::of(a, last, None, task.fitness_range()));
            logger.send(LogMsg::FinalArchive { frame, elites: elite_paths(task, a, ELITE_PATHS) });
        }
    }
    logger.send(LogMsg::Event { generation: Some(last), text: summary.to_string() });
    if !completed {
        logger.send(LogMsg::Event {
            generation: Some(last),
            text: format!("interrupted after generation {last}"),
        });
    }
    logger.close();
}

/// `stats.csv`, `best.json` and `run.json` (last: it says whether the run finished); a finished
/// run's checkpoint and log removed.
fn write_last_files(
    task: &dyn Task,
    folder: &RunFolder,
    evolution: &ga::Evolution,
    champion: Option<&Champion>,
    started: Instant,
) -> anyhow::Result<()> {
    folder.write(
        files::STATS_FILE,
        &files::stats_csv(&evolution.history, task.outcome_terms().blocked.run_column),
    )?;
    let Some(champion) = champion else { return Ok(()) };
    let record = RunRecord {
        wall_secs: started.elapsed().as_secs_f64(),
        completed: evolution.completed,
        first_best_index: evolution.history.first().map_or(0, |g| g.best_individual.index),
        champion: Some(ChampionRecord {
            generation: champion.generation,
            index: champion.individual.index,
            rank: champion.rank,
            test_mean_fitness: champion.test_mean_fitness,
            test_kills: champion.test_kills,
            test_collisions: champion.test_collisions,
        }),
    };
    let s = task.settings();
    folder.write(files::BEST_FILE, &files::best_json(champion, s, champion.generation, &s.name))?;
    folder.write(files::RUN_FILE, &(serde_json::to_string_pretty(&record)? + "\n"))?;
    if evolution.completed {
        HistoryLog::remove_from(&folder.dir);
        let _ = std::fs::remove_file(folder.dir.join(files::CHECKPOINT_FILE));
    }
    Ok(())
}

/// What watches the evolution: the progress bar, the recording, Ctrl-C, and the run's files.
struct Watcher<'a> {
    task: &'a dyn Task,
    plan: &'a RunPlan<'a>,
    persist: &'a Persister,
    /// The run's algorithm, for its view of each generation (NSGA-II's objective space).
    algorithm: Box<dyn ga::Strategy>,
}

impl Observer for Watcher<'_> {
    fn bred(
        &mut self,
        next_generation: usize,
        genomes: &[Genome],
        search: Option<&ga::SearchState>,
    ) -> ControlFlow<()> {
        self.persist.send(Persist::Bred(next_generation, genomes.to_vec(), search.cloned().map(Box::new)));
        ControlFlow::Continue(())
    }

    fn generation(&mut self, r: &GenerationReport<'_>) -> ControlFlow<()> {
        let g = r.stats.generation;
        let plan = self.plan;
        plan.bar.set_message(format!("best {:.3}  mean {:.3}", r.stats.best, r.stats.mean));
        plan.bar.inc(1);
        self.persist.send(Persist::Generation(
            r.ranked.to_vec(),
            Box::new(r.stats.clone()),
            r.archive.cloned().map(Box::new),
        ));
        let asked = plan.on_generation.map_or(ControlFlow::Continue(()), |f| f(r));
        let stop = if INTERRUPTED.load(Ordering::SeqCst) || asked.is_break() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        };
        let logger = plan.logger;
        if !logger.is_enabled() {
            return stop;
        }
        let killed = r.ranked.iter().filter(|e| e.outcome.kill.is_some()).count();
        logger.send(LogMsg::Generation {
            series: plan.kind.series(),
            stats: Box::new(r.stats.clone()),
            killed,
            genes: ga::gene_stats(r.ranked),
            pareto: self.algorithm.pareto(r.ranked),
            archive: r.archive.map(|a| {
                Box::new(crate::scene::ArchiveFrame::of(a, g, plan.kind.series(), self.task.fitness_range()))
            }),
        });
        if g == 0 && plan.kind == RunKind::Single {
            logger.send(LogMsg::Replay(Box::new(before_replay(self.task, &r.ranked[0], ""))));
        }
        if plan.replay_every.is_some_and(|n| n > 0 && g.is_multiple_of(n)) {
            let title = format!("best of generation {g}");
            let label = every_nth_label(g);
            logger.send(LogMsg::Replay(Box::new(replay_evaluated(
                self.task,
                &r.ranked[0],
                g,
                &label,
                title,
            ))));
        }
        stop
    }
}

/// What the run-files thread is told, in order.
enum Persist {
    Generation(Vec<Evaluated>, Box<GenerationStats>, Option<Box<ga::Archive>>),
    Bred(usize, Vec<Genome>, Option<Box<ga::SearchState>>),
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
        mut population: PopulationWriter,
        mut history: HistoryLog,
        (mut history_bytes, settings_digest): (u64, String),
        (genome_len, blocked): (usize, &'static str),
    ) -> anyhow::Result<Persister> {
        let (tx, rx) = crossbeam_channel::bounded::<Persist>(4);
        let thread = std::thread::Builder::new().name("run-files".into()).spawn(move || {
            let mut archive = None;
            for msg in rx {
                match msg {
                    Persist::Generation(ranked, stats, after) => {
                        population.append(stats.generation, &ranked)?;
                        history_bytes = history.append(&stats, after.as_deref())?;
                        archive = after;
                    }
                    Persist::Bred(next_generation, genomes, search) => {
                        let cp = Checkpoint {
                            next_generation,
                            genomes,
                            population_bytes: population.sync()?,
                            history_bytes,
                            settings_digest: Some(settings_digest.clone()),
                            archive: archive.as_deref().cloned(),
                            search: search.map(|s| *s),
                        };
                        files::write_atomic(
                            &dir.join(files::CHECKPOINT_FILE),
                            serde_json::to_string(&cp)?.as_bytes(),
                        )?;
                    }
                    Persist::Finish { completed } => {
                        if let Some(a) = &archive {
                            super::write_archive(&dir, a, genome_len, blocked)?;
                        }
                        if completed {
                            // The checkpoint and the log stay until stats.csv and best.json are
                            // written: a run killed before then resumes at its last generation.
                            population.finish()?;
                            drop(history);
                        } else {
                            // Stopped early: population.csv holds every generation done, and the
                            // partial files and the checkpoint stay for --resume.
                            population.publish()?;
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

/// The recording's world (`""`): the task's environment, and the walls it draws over it.
pub fn send_world(logger: &Logger, task: &dyn Task) {
    send_world_at(logger, task, 0, String::new());
}

/// Training environment `env`'s world under `prefix`, as [`send_world`] sends the run's own.
pub fn send_world_at(logger: &Logger, task: &dyn Task, env: usize, prefix: String) {
    if let Some(environment) = task.environment(env) {
        logger.send(LogMsg::World { prefix: prefix.clone(), environment: environment.clone() });
    }
    let walls = task.walls_mm();
    if !walls.is_empty() {
        logger.send(LogMsg::MazeWalls { prefix, walls, target: task.target_mm() });
    }
}

/// A lone run's recording, started with the run's world and settings (a disabled logger without
/// `sinks`); with `replay_every`, a tab for the best of every Nth generation.
pub fn evolution_recording(
    task: &dyn Task,
    sinks: Option<&Sinks>,
    replay_every: Option<usize>,
) -> anyhow::Result<Logger> {
    let Some(sinks) = sinks else { return Ok(Logger::disabled()) };
    let s = task.settings();
    let extra: Vec<(String, String)> = replay_every
        .map(|n| {
            (0..=s.ga.generations)
                .step_by(n.max(1))
                .map(|g| (every_nth_label(g), format!("gen {g} best")))
                .collect()
        })
        .unwrap_or_default();
    let blueprint = crate::scene::evolution_blueprint(&extra, &task.panels(), s, task.home(), &[]);
    let logger = Logger::start(sinks, &s.name, blueprint)?;
    send_world(&logger, task);
    logger.send(LogMsg::Event { generation: None, text: task.describe() });
    Ok(logger)
}

/// One life of `genome` from `start` recorded whole as `replay` records it (the replay layout,
/// the world, every step, a summary event), under the recording name `name`; the summary, and
/// the file it was saved to.
#[allow(clippy::too_many_arguments)]
pub fn record_life(
    task: &dyn Task,
    genome: &Genome,
    start: Pose,
    rng: &mut crate::rng::SimRng,
    title: &str,
    name: &str,
    sinks: &Sinks,
    generation: Option<usize>,
) -> anyhow::Result<(String, Option<PathBuf>)> {
    let r = replay(task, 0, genome, start, rng, "replay", title.to_string(), generation);
    let summary = r.episode.summary(title);
    let saved = record_replay(task, r, &task.panels(), name, sinks)?;
    Ok((summary, saved))
}

/// One replay (labelled `replay`) in its world, in the replay layout of `panels`, recorded as
/// `name` to `sinks`; where it was saved.
pub fn record_replay(
    task: &dyn Task,
    r: Replay,
    panels: &crate::task::Panels,
    name: &str,
    sinks: &Sinks,
) -> anyhow::Result<Option<PathBuf>> {
    let blueprint = crate::scene::replay_blueprint(&r.label, &r.title, panels);
    let logger = Logger::start(sinks, name, blueprint)?;
    send_world(&logger, task);
    logger.send(LogMsg::Replay(Box::new(r)));
    let saved = logger.saved_to().map(std::path::Path::to_path_buf);
    logger.finish()?;
    Ok(saved)
}

/// A life lived again step by step, under `label` in a recording. The same genome, start and
/// generator give the same life as in evolution.
#[allow(clippy::too_many_arguments)]
pub fn replay(
    task: &dyn Task,
    env: usize,
    genome: &Genome,
    start: Pose,
    rng: &mut crate::rng::SimRng,
    label: &str,
    title: String,
    generation: Option<usize>,
) -> Replay {
    Replay {
        label: label.to_string(),
        world: String::new(),
        title,
        generation,
        episode: task.relive(env, genome, start, rng),
        wiring: task.wiring(genome),
        tint: None,
        trail_steps: TRAIL_STEPS,
        path_apart: false,
        taken: None,
    }
}

/// The other lives of `e`'s evaluation in `generation` beside its first ("after"): each in its
/// training environment's world (sent first), under [`paths::evaluation_life`]; and an event with
/// every life's fitness beside the combined one. Nothing for the paper's single life.
pub fn send_other_lives(
    logger: &Logger,
    task: &dyn Task,
    e: &Evaluated,
    generation: usize,
    title_prefix: &str,
) {
    let ev = &task.settings().evaluation;
    let n = ev.lives_per_individual();
    if n < 2 || !logger.is_enabled() {
        return;
    }
    for env in 1..task.environments() {
        send_world_at(logger, task, env, paths::training_world(env));
    }
    for k in 1..n {
        let (env, life) = (k / ev.lives, k % ev.lives);
        let in_env = task.environment(env).map_or("?", |e| e.name.as_str());
        let title = format!("{title_prefix}best after evolution, life {k} in {in_env}");
        let mut r =
            replay_evaluated_life(task, e, generation, (env, life), &paths::evaluation_life(k), title);
        r.world = if env == 0 { String::new() } else { paths::training_world(env) };
        logger.send(LogMsg::Replay(Box::new(r)));
    }
    let lives = ga::evaluation_lives(task, &e.genome, generation, e.index);
    let fitness: Vec<f64> = lives.iter().map(|l| l.outcome.fitness).collect();
    let each: Vec<String> = fitness.iter().map(|f| format!("{f:.3}")).collect();
    let text = format!(
        "{title_prefix}the final best was evaluated over {n} lives: {}; combined ({}): {:.4}",
        each.join(", "),
        format!("{:?}", ev.combine).to_lowercase(),
        ga::combined(ev, &fitness)
    );
    logger.send(LogMsg::Event { generation: Some(generation), text });
}

/// The replay of an individual's own (first) life in `generation`, exactly as it was evaluated.
pub fn replay_evaluated(
    task: &dyn Task,
    e: &Evaluated,
    generation: usize,
    label: &str,
    title: String,
) -> Replay {
    replay_evaluated_life(task, e, generation, (0, 0), label, title)
}

/// The replay of life `life` in training environment `env` (`(env, life)`) of an individual's
/// evaluation in `generation`, exactly as it was lived there (an environment past the
/// evaluation's is read as the first).
pub fn replay_evaluated_life(
    task: &dyn Task,
    e: &Evaluated,
    generation: usize,
    (env, life): (usize, usize),
    label: &str,
    title: String,
) -> Replay {
    let env = if env < task.environments() { env } else { 0 };
    let mut rng = ga::evaluation_life_rng(task.settings().seed, generation, e.index, env, life);
    let start = ga::redrawn_start(task, env, &mut rng, e.start);
    replay(task, env, &e.genome, start, &mut rng, label, title, Some(generation))
}

/// How many elites' paths a MAP-Elites recording draws in its arena.
pub const ELITE_PATHS: usize = 8;

/// The paths of up to `n` of the archive's elites: the best, then each the elite farthest in
/// descriptor space from those already taken (ties: the lower cell), a spread over the grid.
pub fn elite_paths(task: &dyn Task, archive: &ga::Archive, n: usize) -> Vec<crate::scene::ElitePath> {
    let elites = archive.best_first();
    let mut taken: Vec<&ga::Elite> = elites.first().copied().into_iter().collect();
    let distance = |a: &ga::Elite, b: &ga::Elite| {
        a.descriptors.iter().zip(&b.descriptors).map(|(x, y)| (x - y).powi(2)).sum::<f64>()
    };
    while taken.len() < n.min(elites.len()) {
        let far = |e: &&ga::Elite| taken.iter().map(|t| distance(e, t)).fold(f64::INFINITY, f64::min);
        let mut by_cell: Vec<&ga::Elite> = elites.iter().copied().filter(|e| !taken.contains(e)).collect();
        by_cell.sort_by_key(|e| e.cell);
        let Some(next) = by_cell.into_iter().rev().max_by(|a, b| far(a).total_cmp(&far(b))) else { break };
        taken.push(next);
    }
    taken
        .into_iter()
        .map(|e| {
            let r = replay_evaluated(task, &e.evaluated, e.generation, "elite", String::new());
            crate::scene::ElitePath {
                cell: e.cell,
                fitness: e.evaluated.outcome.fitness,
                points: r.positions(),
            }
        })
        .collect()
}

/// The label of the replay of generation `generation`'s best: `generation_010`.
pub fn every_nth_label(generation: usize) -> String {
    format!("generation_{generation:03}")
}

/// The "after" replay of a run's final best: its own life in the last generation.
pub fn replay_after(task: &dyn Task, outcome: &RunOutcome, title_prefix: &str) -> Option<Replay> {
    Some(after_replay(task, outcome.champion.as_ref()?, title_prefix))
}

fn after_replay(task: &dyn Task, champion: &Champion, title_prefix: &str) -> Replay {
    let generation = champion.generation;
    let title =
        format!("{title_prefix}best after evolution (generation {generation}, rank {})", champion.rank);
    replay_evaluated(task, &champion.individual, generation, "after", title)
}

/// The "before" replay: the best of generation 0, its own life.
pub fn replay_before(task: &dyn Task, outcome: &RunOutcome, title_prefix: &str) -> Option<Replay> {
    Some(before_replay(task, &outcome.history.first()?.best_individual, title_prefix))
}

fn before_replay(task: &dyn Task, best_of_generation_0: &Evaluated, title_prefix: &str) -> Replay {
    let title = format!("{title_prefix}best before evolution (generation 0)");
    replay_evaluated(task, best_of_generation_0, 0, "before", title)
}

/// A run in one line, for the event log and the terminal.
fn run_summary(task: &dyn Task, history: &[GenerationStats], champion: &Champion, secs: f64) -> String {
    let (generations, last) = (history.len(), history.last());
    format!(
        "{}: {generations} generations in {secs:.1} s; last generation best {:.4}, mean {:.4}; final best (rank {}) {:.4} over {} test lives{}",
        task.settings().name,
        last.map_or(f64::NAN, |l| l.best),
        last.map_or(f64::NAN, |l| l.mean),
        champion.rank,
        champion.test_mean_fitness,
        task.settings().ga.final_test_lives,
        Some(task.outcome_terms().said(champion.test_kills, None))
            .filter(|s| !s.is_empty())
            .map_or(String::new(), |s| format!(", {s}")),
    )
}
