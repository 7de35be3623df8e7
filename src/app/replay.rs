//! `neurogen replay`: one individual's life, every step logged, to step through in the viewer; or
//! a whole generation's (`--all`, `--ranks A..B`), all in one view.

use crate::app::Exit;
use std::path::{Path, PathBuf};

use super::setup::{file_name, genome_with_settings, keep_serving, sinks_from, tally};
use crate::brain::Genome;
use crate::cli::ReplayArgs;
use crate::error::InputError;
use crate::log::{LogMsg, Logger, Sinks};
use crate::rng::{SimRng, Stream, stream};
use crate::run::{self, PopulationRow};
use crate::sim::{Pose, RobotLog};
use crate::spec::{EnvironmentSource, Settings};
use crate::task::Task;

/// One life to replay, checked: under which settings, from where, with which generator, and
/// where its recording goes.
struct One {
    sim: Box<dyn Task>,
    genome: Genome,
    start: Pose,
    rng: SimRng,
    /// The generation it lives its own evaluated life of, if it does.
    generation: Option<usize>,
    title: String,
    name: String,
    sinks: Sinks,
}

/// A generation's individuals to replay, checked.
struct Generation {
    sim: Box<dyn Task>,
    generation: usize,
    rows: Vec<PopulationRow>,
    title: String,
    name: String,
    sinks: Sinks,
}

pub fn run(args: ReplayArgs) -> anyhow::Result<Exit> {
    if let (Some(log), Some(genome)) = (&args.log, &args.genome) {
        return relive_robot_log(&args, log, genome);
    }
    match &args.run {
        Some(dir) if args.all || args.ranks.is_some() => {
            relive_generation(Generation::from_args(&args, dir)?)
        }
        _ => relive(One::from_args(&args)?),
    }
}

impl One {
    fn from_args(args: &ReplayArgs) -> anyhow::Result<One> {
        // What to replay, under which settings; an individual of a run lives its own life unless
        // something about it is changed.
        let (mut settings, genome, own, what) = match (&args.run, &args.genome) {
            (Some(dir), _) => {
                let (settings, row, what, cell) = individual_of(dir, args)?;
                (settings, row.genome.clone(), Some((row, dir, cell)), what)
            }
            (None, Some(path)) => {
                // A run folder's best.json is relived under that run's settings (as `test` does).
                let (settings, genome, _) = genome_with_settings(path, args.config.as_deref())?;
                let stem = path.file_stem().map_or("genome".into(), |s| s.to_string_lossy().into_owned());
                (settings, genome, None, stem)
            }
            (None, None) => {
                return Err(InputError::flag("--run, --genome", "one of them: what to replay").into());
            }
        };
        // An individual of the run is relived only when the run's files still give it the fitness
        // they recorded: settings.toml, population.csv or archive.csv edited since are refused.
        if let Some((row, dir, cell)) = &own {
            let what = match cell {
                Some(cell) => format!("cell {cell}"),
                None => format!("generation {} rank {}", row.generation, row.rank),
            };
            check_evaluation(dir, &settings, row, &what)?;
        }
        let lives_of_run = settings.evaluation.lives_per_individual();
        let (env, life) = evaluation_life(&mut settings, args)?;
        let changed = args.env.is_some() || args.pose.is_some() || args.seed.is_some();
        if let Some(env) = &args.env {
            crate::task::set_environment(&mut settings, EnvironmentSource::Named(env.clone()), "--env")?;
        }
        if let Some(steps) = args.steps {
            crate::task::set_life_steps(&mut settings, steps as usize);
        }
        let sim = crate::task::build(settings)?;
        let title = match &own {
            Some((row, _, cell)) => format!(
                "{} {}{} in {}",
                sim.settings().name,
                match cell {
                    Some(cell) => format!("cell {cell} (its elite, of generation {})", row.generation),
                    None => format!("generation {} rank {}", row.generation, row.rank),
                },
                match (args.life, lives_of_run) {
                    (Some(k), n) => format!(" life {k} of {n}"),
                    (None, n) if n > 1 =>
                        format!(" life 0 of {n} (its fitness over them all {:.4})", row.fitness),
                    (None, _) => String::new(),
                },
                sim.home().name
            ),
            None => format!(
                "genome {} in {}",
                args.genome.as_deref().map_or(what.clone(), short_genome_name),
                sim.home().name
            ),
        };
        let own = own.map(|(row, ..)| row).filter(|_| !changed);
        let (start, rng) = match &own {
            Some(row) => {
                let mut rng =
                    crate::ga::evaluation_life_rng(sim.settings().seed, row.generation, row.index, env, life);
                (crate::ga::redrawn_start(&*sim, env, &mut rng, row.start), rng)
            }
            None => start_of(&*sim, args)?,
        };
        let name = replay_name(&what, &*sim, own.is_none(), args);
        let sinks = sinks_from(&args.record, PathBuf::from("recordings").join(format!("{name}.rrd")))?;
        Ok(One { generation: own.map(|r| r.generation), sim, genome, start, rng, title, name, sinks })
    }
}

/// A real robot's run (`--log`) relived through `--genome`'s net, under its settings (`--config`,
/// `--env`), into a recording in the replay layout, with the action the robot took beside the
/// net's and each step where they differ an event.
fn relive_robot_log(args: &ReplayArgs, log_path: &Path, genome_path: &Path) -> anyhow::Result<Exit> {
    let (mut settings, genome, _) = genome_with_settings(genome_path, args.config.as_deref())?;
    if let Some(env) = &args.env {
        crate::task::set_environment(&mut settings, EnvironmentSource::Named(env.clone()), "--env")?;
    }
    let task = crate::task::build(settings)?;
    let log = RobotLog::read(log_path)?;
    let episode = task.relive_log(&genome, &log, &log_path.display().to_string())?;
    let stem = log_path.file_stem().map_or("log".into(), |s| s.to_string_lossy().into_owned());
    let name = file_name(&format!("{stem}-{}", short_genome_name(genome_path).replace('/', "-")));
    let title = format!("robot log {} through genome {}", file_name(&stem), short_genome_name(genome_path));
    let sinks = sinks_from(&args.record, PathBuf::from("recordings").join(format!("{name}.rrd")))?;
    let taken: Option<Vec<_>> = log.has_actions.then(|| log.rows.iter().map(|r| r.action).collect());
    let differ = log.differences(&episode.controller_steps().actions.unwrap_or_default());
    let mut panels = task.panels();
    panels.taken_lane = taken.is_some();
    let summary = episode.summary(&title);
    let r = crate::scene::Replay {
        label: "replay".into(),
        world: String::new(),
        title,
        generation: None,
        wiring: task.wiring(&genome),
        episode,
        tint: None,
        trail_steps: crate::scene::TRAIL_STEPS,
        path_apart: false,
        taken,
    };
    let saved = run::record_replay(&*task, r, &panels, &name, &sinks)?;
    eprintln!("{summary}");
    match (log.has_actions, differ.first()) {
        (false, _) => eprintln!("the log has no action column: nothing to compare the net's decisions with"),
        (true, None) => eprintln!("the robot took the net's action at every logged step"),
        (true, Some(first)) => eprintln!(
            "the robot's action is not the net's at {} of {} steps, first at step {} (line {})",
            differ.len(),
            log.rows.len(),
            first + 1,
            log.rows[*first].line
        ),
    }
    if let Some(p) = saved {
        eprintln!("recording {}", p.display());
    }
    keep_serving(sinks.web.as_ref());
    Ok(Exit::SUCCESS)
}

/// A genome file as a view's title can hold it: its folder and its name, without the extension
/// (`runs/env2/best.json` is `env2/best`).
fn short_genome_name(path: &Path) -> String {
    let stem = path.file_stem().unwrap_or(path.as_os_str()).to_string_lossy();
    match path.parent().and_then(Path::file_name) {
        Some(folder) => format!("{}/{stem}", folder.to_string_lossy()),
        None => stem.into_owned(),
    }
}

/// The individual of a run folder to replay, its settings, what it is called (`env2-g50-r0`) and,
/// for an elite, its archive cell: the row of `--generation` and `--rank` in the population, the
/// elite of `--cell`, or without them in a MAP-Elites run its result: the champion's elite (the
/// archive's elite the run tested best, best.json's), not the last batch's best child.
fn individual_of(
    dir: &Path,
    args: &ReplayArgs,
) -> Result<(Settings, PopulationRow, String, Option<usize>), InputError> {
    let settings = run::settings_of(dir)?;
    let map_elites = settings.ga.algorithm == crate::spec::Algorithm::MapElites;
    let cell = match args.cell {
        None if map_elites && args.generation.is_none() && args.rank.is_none() => {
            champion_cell(dir, &settings)?
        }
        cell => cell,
    };
    if let Some(cell) = cell {
        let row = elite_of(dir, &settings, cell)?;
        let what = format!("{}-cell{cell}", run_label(&settings.name, dir));
        return Ok((settings, row, what, Some(cell)));
    }
    let text = population_of(dir, &settings)?;
    let generation = reached(dir, &settings, &text, args.generation)?;
    let origin = dir.join(run::POPULATION_FILE).display().to_string();
    let rank = args.rank.unwrap_or(0);
    let n = settings.ga.evaluated_len(generation);
    if rank >= n {
        return Err(InputError::flag(
            "--rank",
            format!("a rank of generation {generation}, 0 to {}, not {rank}", n - 1),
        ));
    }
    let mut rows = generation_rows(&text, &origin, &settings, generation)?;
    rows.retain(|r| r.rank == rank);
    let row =
        rows.pop().ok_or_else(|| InputError::flag("--rank", format!("a rank the run has, not {rank}")))?;
    let what = format!("{}-g{}-r{}", run_label(&settings.name, dir), row.generation, row.rank);
    Ok((settings, row, what, None))
}

/// The elite of archive cell `cell` of a MAP-Elites run, as a population row (its rank 0): from
/// its archive.csv, checked against the run (`run::checked_archive`).
fn elite_of(dir: &Path, settings: &Settings, cell: usize) -> Result<PopulationRow, InputError> {
    if settings.ga.algorithm != crate::spec::Algorithm::MapElites {
        return Err(InputError::flag(
            "--cell",
            "a MAP-Elites run's folder (ga.algorithm = \"map_elites\"); use --rank here",
        ));
    }
    let cells = settings.ga.archive_len();
    if cell >= cells {
        return Err(InputError::flag(
            "--cell",
            format!("a cell of the run's archive, 0 to {}, not {cell}", cells - 1),
        ));
    }
    let archive = archive_of(dir, settings, "--cell")?;
    let Some(e) = archive.get(cell) else {
        let expected = format!(
            "a cell that holds an elite: cell {cell} is empty ({} lists those that do)",
            dir.join(run::ARCHIVE_FILE).display()
        );
        return Err(InputError::flag("--cell", expected));
    };
    Ok(PopulationRow {
        generation: e.generation,
        rank: 0,
        index: e.evaluated.index,
        fitness: e.evaluated.outcome.fitness,
        start: e.evaluated.start,
        kill: e.evaluated.outcome.kill,
        genome: e.evaluated.genome.clone(),
    })
}

/// The archive cell of a MAP-Elites run's champion (run.json's, which the run tested as its
/// best), if the run has one yet.
fn champion_cell(dir: &Path, settings: &Settings) -> Result<Option<usize>, InputError> {
    let record_path = dir.join(run::RUN_FILE);
    if !record_path.is_file() {
        return Ok(None);
    }
    let Some(champion) = run::RunRecord::load(&record_path)?.champion else { return Ok(None) };
    let archive = archive_of(dir, settings, "--run")?;
    let elite = archive
        .elites()
        .find(|e| (e.generation, e.evaluated.index) == (champion.generation, champion.index))
        .map(|e| e.cell);
    Ok(elite)
}

/// A MAP-Elites run's archive, checked against the run (`run::checked_archive`); `flag` is what
/// asked for it.
fn archive_of(dir: &Path, settings: &Settings, flag: &str) -> Result<crate::ga::Archive, InputError> {
    let stats_path = dir.join(run::STATS_FILE);
    if !stats_path.is_file() || !dir.join(run::ARCHIVE_FILE).is_file() {
        let expected = format!(
            "a MAP-Elites run that ended or was stopped: {} has no stats.csv and archive.csv yet (a run killed \
             before it could write them writes them when `neurogen evolve --resume {}` ends it)",
            dir.display(),
            dir.display()
        );
        return Err(InputError::flag(flag, expected));
    }
    let history =
        run::parse_stats(&crate::error::read_text(&stats_path)?, &stats_path.display().to_string())?;
    run::checked_archive(dir, settings, history.last().and_then(|g| g.qd.as_ref()))
}

/// A run's name for a file, with its folder's where that is another (two runs of one name in two
/// folders never share a recording).
fn run_label(name: &str, dir: &Path) -> String {
    super::evolve::recording_name(name, dir)
}

/// The start pose `--pose` gives (where the robot overlaps nothing), or a random one from the
/// stream of `--seed` (default 1), and the generator the life goes on with.
fn start_of(sim: &dyn Task, args: &ReplayArgs) -> Result<(Pose, SimRng), InputError> {
    let mut rng = stream(args.seed.unwrap_or(1), &[Stream::Replay as u64]);
    let Some(p) = args.pose else {
        let start = sim
            .start(0, &mut rng)
            .ok_or_else(|| InputError::flag("--seed", "a seed that finds a free pose"))?;
        return Ok((start, rng));
    };
    let pose = Pose { x_mm: p.x_mm, y_mm: p.y_mm, heading_rad: p.heading_deg.to_radians() };
    if !sim.is_free(0, &pose) {
        let env = sim.home();
        return Err(InputError::flag(
            "--pose",
            format!(
                "x_mm,y_mm,heading_deg of a pose where the robot overlaps nothing in `{}` ({} x {} mm), not \
                 {},{},{}",
                env.name, env.arena.width_mm, env.arena.height_mm, p.x_mm, p.y_mm, p.heading_deg
            ),
        ));
    }
    Ok((pose, rng))
}

/// One life, into its recording.
fn relive(mut one: One) -> anyhow::Result<Exit> {
    let (summary, saved) = run::record_life(
        &*one.sim,
        &one.genome,
        one.start,
        &mut one.rng,
        &one.title,
        &one.name,
        &one.sinks,
        one.generation,
    )?;
    eprintln!("{summary}");
    if let Some(p) = saved {
        eprintln!("recording {}", p.display());
    }
    keep_serving(one.sinks.web.as_ref());
    Ok(Exit::SUCCESS)
}

/// A run's population, however it was kept; a run that kept none, or has not written it yet,
/// says what to do.
fn population_of(dir: &Path, settings: &Settings) -> Result<String, InputError> {
    if let Some(text) = run::read_population(dir)? {
        return whole_population(dir, settings, text);
    }
    if run::partial_population_path(dir).is_file() {
        return Err(InputError::refused(
            dir.display().to_string(),
            format!(
                "the run has not finished: it is still running, or was killed before it could write {} \
                 (a run stopped by Ctrl-C writes it); `neurogen evolve --resume {}` goes on with a killed one",
                run::POPULATION_FILE,
                dir.display()
            ),
        ));
    }
    Err(InputError::Field {
        file: dir.join(run::SETTINGS_FILE).into(),
        field: "output.population".into(),
        expected: format!(
            "a run that kept its population (this one has no {} or {}): replay its best with --genome {}",
            run::POPULATION_FILE,
            run::POPULATION_GZ_FILE,
            dir.join(run::BEST_FILE).display()
        ),
    })
}

/// A run's population as its other files say it is: a finished run's reaches its last
/// generation. Else the folder was changed after the run, and a replay would relive another
/// generation than the one asked for under the run's name.
fn whole_population(dir: &Path, settings: &Settings, text: String) -> Result<String, InputError> {
    let record_path = dir.join(run::RUN_FILE);
    let finished = record_path.is_file() && run::RunRecord::load(&record_path)?.completed;
    let last = run::last_generation(&text);
    if finished && last != Some(settings.ga.generations) {
        return Err(InputError::refused(
            dir.join(run::POPULATION_FILE).display().to_string(),
            format!(
                "it ends at generation {}, but {} says the run finished all {}: the folder was changed after the \
                 run; remove it and run the run again",
                last.map_or("none".to_string(), |g| g.to_string()),
                run::RUN_FILE,
                settings.ga.generations
            ),
        ));
    }
    Ok(text)
}

/// The rows of generation `g` in a population (`text`, read from `origin`), every rank of it
/// there once and each genome of the run's controller; else the file is not the run's.
fn generation_rows(
    text: &str,
    origin: &str,
    settings: &Settings,
    g: usize,
) -> Result<Vec<PopulationRow>, InputError> {
    let rows = run::population_rows(text, origin, |generation, _| generation == g)?;
    let n = settings.ga.evaluated_len(g);
    let mut ranks: Vec<usize> = rows.iter().map(|r| r.rank).collect();
    ranks.sort_unstable();
    let damaged = |what: String| {
        InputError::refused(
            origin.to_string(),
            format!(
                "{what}: the file is not the run's as it wrote it; remove the folder and run the run again"
            ),
        )
    };
    if ranks != (0..n).collect::<Vec<_>>() {
        return Err(damaged(format!(
            "generation {g} has {} rows, not ranks 0 to {} of the run's population",
            rows.len(),
            n.saturating_sub(1)
        )));
    }
    let genes = settings.genome_len();
    if let Some(row) = rows.iter().find(|r| r.genome.0.len() != genes) {
        return Err(damaged(format!(
            "rank {} of generation {g} has {} genes, not the {genes} of the run's controller",
            row.rank,
            row.genome.0.len()
        )));
    }
    Ok(rows)
}

/// The generation to replay (`--generation`, default the last in the population), one the run
/// reached: a generation past the run's settings, or past where a stopped run stopped, is named
/// as what it is.
fn reached(
    dir: &Path,
    settings: &Settings,
    population: &str,
    generation: Option<usize>,
) -> Result<usize, InputError> {
    let last = run::last_generation(population).unwrap_or(0);
    let Some(g) = generation else { return Ok(last) };
    let planned = settings.ga.generations;
    if g > planned {
        return Err(InputError::flag(
            "--generation",
            format!("a generation of the run, 0 to {planned}, not {g}"),
        ));
    }
    if g > last {
        return Err(InputError::refused(
            dir.display().to_string(),
            format!(
                "the run stopped after generation {last} of {planned}, before generation {g}: `neurogen evolve \
                 --resume {}` runs the rest",
                dir.display()
            ),
        ));
    }
    Ok(g)
}

/// A run's individual (`what`: `generation 50 rank 0`, `cell 7`), evaluated again under the run's
/// settings, scores what population.csv (or archive.csv) says it did: its lives are then the ones
/// the run lived (`--life` and `--cell` trust them).
fn check_evaluation(dir: &Path, settings: &Settings, row: &PopulationRow, what: &str) -> anyhow::Result<()> {
    let sim = crate::task::build(settings.clone())?;
    let again = crate::ga::evaluate_individual(&*sim, &row.genome, row.generation, row.index);
    if again.outcome.fitness.to_bits() != row.fitness.to_bits() {
        let expected = format!(
            "a run whose settings.toml gives the fitness its {} recorded: {what} scores {} under {}, not {} (were its \
             settings edited?)",
            if what.starts_with("cell") { run::ARCHIVE_FILE } else { run::POPULATION_FILE },
            again.outcome.fitness,
            dir.join("settings.toml").display(),
            row.fitness
        );
        return Err(InputError::flag("--run", &expected).into());
    }
    Ok(())
}

/// `--life K` of a run's individual: its training environment and its life there, the settings
/// turned to that environment; `(0, 0)`, the first life, without the flag.
fn evaluation_life(settings: &mut Settings, args: &ReplayArgs) -> Result<(usize, usize), InputError> {
    let Some(k) = args.life else { return Ok((0, 0)) };
    let e = &settings.evaluation;
    let all = e.lives_per_individual();
    if k >= all {
        let expected = format!(
            "a life of the evaluation, 0 to {} ({} per environment in {} environment(s)), not {k}",
            all - 1,
            e.lives,
            1 + e.environments.len()
        );
        return Err(InputError::flag("--life", &expected));
    }
    let (env, life) = (k / e.lives, k % e.lives);
    if env > 0 {
        let source = settings.evaluation.environments[env - 1].clone();
        crate::task::set_environment(settings, source, "--life")?;
        settings.evaluation.environments.clear();
    }
    Ok((env, life))
}

/// A replay's recording name, saying what it replays: the run, generation and rank (`env2-g50-r0`)
/// or the genome file's name; then, unless it is the individual's own life, the environment and
/// the seed or pose: `replay-env2-g50-r0`, `replay-best-env3-seed7`, `replay-best-env2-pose500_200_90`.
fn replay_name(what: &str, sim: &dyn Task, changed: bool, args: &ReplayArgs) -> String {
    let mut name = format!("replay-{what}");
    if let Some(k) = args.life {
        name.push_str(&format!("-life{k}"));
    }
    if let Some(steps) = args.steps {
        name.push_str(&format!("-steps{steps}"));
    }
    if changed {
        name.push_str(&format!("-{}", sim.home().name));
        match &args.pose {
            Some(p) => name.push_str(&format!("-pose{}_{}_{}", p.x_mm, p.y_mm, p.heading_deg)),
            None => name.push_str(&format!("-seed{}", args.seed.unwrap_or(1))),
        }
    }
    file_name(&name)
}

impl Generation {
    fn from_args(args: &ReplayArgs, dir: &Path) -> anyhow::Result<Generation> {
        let settings = run::settings_of(dir)?;
        let origin = dir.join(run::POPULATION_FILE).display().to_string();
        let text = population_of(dir, &settings)?;
        if run::last_generation(&text).is_none() {
            return Err(InputError::flag("--run", format!("a run folder whose {origin} has rows")).into());
        }
        let g = reached(dir, &settings, &text, args.generation)?;
        let n = settings.ga.evaluated_len(g);
        let (first, last) = args.ranks.map_or((0, n - 1), |r| (r.first, r.last));
        if last >= n {
            return Err(InputError::flag(
                "--ranks",
                format!("ranks of generation {g}, 0 to {}, not {first}..{last}", n - 1),
            )
            .into());
        }
        let mut rows = generation_rows(&text, &origin, &settings, g)?;
        rows.retain(|r| (first..=last).contains(&r.rank));
        let (Some(lo), Some(hi)) = (rows.iter().map(|r| r.rank).min(), rows.iter().map(|r| r.rank).max())
        else {
            return Err(InputError::Field {
                file: origin.into(),
                field: "generation/ranks".into(),
                expected: format!(
                    "a generation and ranks the run has: none in generation {g} for {first}..{last}"
                ),
            }
            .into());
        };
        let sim = crate::task::build(settings)?;
        // Named after the ranks it holds, of those asked for.
        let which = if args.ranks.is_some() { format!("ranks{lo}-{hi}") } else { "all".into() };
        let name = file_name(&format!("replay-{}-g{g}-{which}", run_label(&sim.settings().name, dir)));
        let sinks = sinks_from(&args.record, PathBuf::from("recordings").join(format!("{name}.rrd")))?;
        let title = format!(
            "{} generation {g}: {} individuals in {}",
            sim.settings().name,
            rows.len(),
            sim.home().name
        );
        Ok(Generation { sim, generation: g, rows, title, name, sinks })
    }
}

/// `replay --run DIR --generation G --all` (or `--ranks A..B`): every chosen individual of the
/// generation relived exactly as evaluated, all on one `step` timeline and in one world view,
/// each under `generation_G/rank_R` in the colour of its rank.
fn relive_generation(c: Generation) -> anyhow::Result<Exit> {
    let (sim, g) = (&*c.sim, c.generation);
    let prefix = format!("generation_{g:03}");
    let label = |rank: usize| format!("{prefix}/rank_{rank:03}");
    let started = std::time::Instant::now();
    let labels: Vec<String> = c.rows.iter().map(|r| label(r.rank)).collect();
    let logger = Logger::start(
        &c.sinks,
        &c.name,
        crate::scene::generation_blueprint(&prefix, &c.title, &labels, &c.sim.panels()),
    )?;
    run::send_world(&logger, sim);
    let mut kills: Vec<&str> = Vec::new();
    for row in &c.rows {
        let e = crate::ga::Evaluated {
            genome: row.genome.clone(),
            start: row.start,
            outcome: crate::sim::LifeOutcome { fitness: row.fitness, ..Default::default() },
            index: row.index,
        };
        let mut r = run::replay_evaluated(sim, &e, g, &label(row.rank), format!("rank {}", row.rank));
        r.tint = Some(crate::scene::rank_color(row.rank, sim.settings().ga.population));
        r.trail_steps = crate::scene::TRAIL_STEPS / 2;
        r.path_apart = true;
        kills.extend(r.outcome().kill.map(|k| k.name()));
        logger.send(LogMsg::Replay(Box::new(r)));
    }
    let saved = logger.saved_to().map(Path::to_path_buf);
    logger.finish()?;
    eprintln!("{}: relived in {:.2} s; killed: {}", c.title, started.elapsed().as_secs_f64(), tally(&kills));
    if let Some(p) = saved {
        let mb = std::fs::metadata(&p).map_or(0.0, |m| m.len() as f64 / 1e6);
        eprintln!("recording {} ({mb:.1} MB)", p.display());
    }
    keep_serving(c.sinks.web.as_ref());
    Ok(Exit::SUCCESS)
}
