//! `neurogen replay`: one individual's life, every step logged, to step through in the viewer.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::setup::{settings_from, sinks_from};
use crate::cli::{ExperimentArgs, ReplayArgs};
use neurogen::brain::GenomeFile;
use neurogen::error::InputError;
use neurogen::log::{LogMsg, Logger};
use neurogen::rng::{Stream, stream};
use neurogen::run;
use neurogen::sim::{Pose, Sim};
use neurogen::spec::EnvironmentSource;

pub fn run(args: ReplayArgs) -> anyhow::Result<ExitCode> {
    if let (Some(dir), true) = (&args.run, args.all || args.ranks.is_some()) {
        return generation(&args, dir);
    }
    // What to replay, under which settings, and where it starts by default.
    let (mut settings, genome, own_life, what) = match (&args.run, &args.genome) {
        (Some(dir), _) => {
            let settings = run::settings_of(dir)?;
            let pop_path = dir.join(run::POPULATION_FILE);
            let text = population_of(dir)?;
            let generation = reached(dir, &settings, &text, args.generation)?;
            let row = run::find_population_row(
                &text,
                &pop_path.display().to_string(),
                Some(generation),
                args.rank,
            )?;
            let what = format!("{}-g{}-r{}", settings.name, row.generation, row.rank);
            (settings, row.genome.clone(), Some(row), what)
        }
        (None, Some(path)) => {
            let settings =
                settings_from(&ExperimentArgs { config: args.config.clone(), ..Default::default() })?;
            let genome =
                GenomeFile::load(path)?.genome_for(&path.display().to_string(), &settings.controller)?;
            let stem = path.file_stem().map_or("genome".into(), |s| s.to_string_lossy().into_owned());
            (settings, genome, None, stem)
        }
        (None, None) => return Err(field("--run, --genome", "one of them: what to replay").into()),
    };
    let same_env = args.env.is_none();
    if let Some(env) = &args.env {
        settings.environment = EnvironmentSource::Named(env.clone());
    }
    if let Some(steps) = args.steps {
        settings.ga.life_steps = steps as usize;
    }
    let sim = Sim::from_settings(settings)?;

    // The individual's own evaluation when nothing was changed; else the given or a random pose.
    let (start, mut rng) = match (&args.pose, args.seed, &own_life) {
        (None, None, Some(row)) if same_env => {
            let mut rng = neurogen::ga::evaluation_rng(sim.settings.seed, row.generation, row.index);
            let start = sim.random_pose(&mut rng).unwrap_or(row.start);
            (start, rng)
        }
        (pose, seed, _) => {
            let mut rng = stream(seed.unwrap_or(1), &[Stream::Replay as u64]);
            let start = match pose {
                Some(p) if p.len() != 3 => {
                    return Err(field("--pose", "three numbers: x_mm,y_mm,heading_deg").into());
                }
                Some(p) => {
                    let pose = Pose { x_mm: p[0], y_mm: p[1], heading_rad: p[2].to_radians() };
                    if !p.iter().all(|v| v.is_finite())
                        || !sim.world.is_free(&pose.position(), sim.settings.robot.radius_mm, 0.0)
                    {
                        return Err(field(
                            "--pose",
                            &format!(
                                "x_mm,y_mm,heading_deg of a pose where the robot overlaps nothing in `{}` ({} x {} mm)",
                                sim.environment.name, sim.environment.arena.width_mm, sim.environment.arena.height_mm
                            ),
                        )
                        .into());
                    }
                    pose
                }
                None => sim
                    .random_pose(&mut rng)
                    .ok_or_else(|| field("--seed", "a seed that finds a free pose"))?,
            };
            (start, rng)
        }
    };

    let name = replay_name(
        &what,
        &sim,
        own_life.is_some() && same_env && args.pose.is_none() && args.seed.is_none(),
        &args,
    );
    let sinks = sinks_from(&args.record, PathBuf::from("recordings").join(format!("{name}.rrd")))?;
    let title = match &own_life {
        Some(row) => format!(
            "{} generation {} rank {} in {}",
            sim.settings.name, row.generation, row.rank, sim.environment.name
        ),
        None => format!(
            "genome {} in {}",
            args.genome.as_deref().map_or(what.clone(), |p| p.display().to_string()),
            sim.environment.name
        ),
    };
    let logger = Logger::start(
        &sinks,
        &name,
        neurogen::scene::replay_blueprint("replay", &title, sim.settings.is_modular()),
    )?;
    logger.send(LogMsg::World {
        prefix: String::new(),
        environment: sim.environment.clone(),
        robot: sim.settings.robot.clone(),
    });
    let r = run::replay(
        &sim,
        &genome,
        start,
        &mut rng,
        "replay",
        title.clone(),
        own_life.as_ref().map(|r| r.generation),
    );
    let summary = format!(
        "{title}: from ({:.1}, {:.1}) mm, heading {:.1} deg: lived {} of {} steps, fitness {:.4}, {} blocked moves{}",
        start.x_mm,
        start.y_mm,
        start.heading_rad.to_degrees(),
        r.life.outcome.steps_lived,
        sim.settings.ga.life_steps,
        r.life.outcome.fitness,
        r.life.outcome.collisions,
        r.life.outcome.kill.map_or(String::new(), |k| format!(", killed ({})", k.name()))
    );
    logger.send(LogMsg::Replay(Box::new(r)));
    let saved = logger.saved_to().map(Path::to_path_buf);
    logger.finish()?;
    eprintln!("{summary}");
    if let Some(p) = saved {
        eprintln!("recording {}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// A run's population, however it was kept; a run that kept none, or has not written it yet,
/// says what to do.
fn population_of(dir: &Path) -> Result<String, InputError> {
    if let Some(text) = run::read_population(dir)? {
        return Ok(text);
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
        file: dir.join(run::SETTINGS_FILE).display().to_string(),
        field: "output.population".into(),
        expected: format!(
            "a run that kept its population (this one has no {} or {}): replay its best with --genome {}",
            run::POPULATION_FILE,
            run::POPULATION_GZ_FILE,
            dir.join(run::BEST_FILE).display()
        ),
    })
}

/// The generation to replay (`--generation`, default the last in the population), one the run
/// reached: a generation past the run's settings, or past where a stopped run stopped, is named
/// as what it is.
fn reached(
    dir: &Path,
    settings: &neurogen::spec::Settings,
    population: &str,
    generation: Option<usize>,
) -> Result<usize, InputError> {
    let last = run::last_generation(population).unwrap_or(0);
    let Some(g) = generation else { return Ok(last) };
    let planned = settings.ga.generations;
    if g > planned {
        return Err(field("--generation", &format!("a generation of the run, 0 to {planned}, not {g}")));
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

/// A replay's recording name, saying what it replays: the run, generation and rank (`env2-g50-r0`)
/// or the genome file's name, then, unless it is the individual's own life, the environment and
/// the seed or pose: `replay-env2-g50-r0`, `replay-best-env3-seed7`, `replay-best-env2-pose500_200_90`.
fn replay_name(what: &str, sim: &Sim, own_life: bool, args: &ReplayArgs) -> String {
    let mut name = format!("replay-{what}");
    if !own_life {
        name.push_str(&format!("-{}", sim.environment.name));
        match &args.pose {
            Some(p) => name
                .push_str(&format!("-pose{}", p.iter().map(|v| v.to_string()).collect::<Vec<_>>().join("_"))),
            None => name.push_str(&format!("-seed{}", args.seed.unwrap_or(1))),
        }
    }
    super::setup::file_name(&name)
}

fn field(flag: &str, expected: &str) -> InputError {
    InputError::Field { file: "command line".into(), field: flag.into(), expected: expected.into() }
}

/// `--ranks A..B` as the ranks it names, both ends included.
fn parse_ranks(text: &str) -> Result<std::ops::RangeInclusive<usize>, InputError> {
    let bad = || field("--ranks", &format!("two ranks A..B with A <= B (0 = best), not `{text}`"));
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let (a, b) =
        (a.trim().parse::<usize>().map_err(|_| bad())?, b.trim().parse::<usize>().map_err(|_| bad())?);
    if a > b {
        return Err(bad());
    }
    Ok(a..=b)
}

/// `replay --run DIR --generation G --all` (or `--ranks A..B`): every chosen individual of the
/// generation relived exactly as evaluated, all on one `step` timeline and in one world view,
/// each under `generation_G/rank_R` in the colour of its rank.
fn generation(args: &ReplayArgs, dir: &Path) -> anyhow::Result<ExitCode> {
    let settings = run::settings_of(dir)?;
    let origin = dir.join(run::POPULATION_FILE).display().to_string();
    let text = population_of(dir)?;
    let ranks = match &args.ranks {
        Some(r) => parse_ranks(r)?,
        None => 0..=usize::MAX,
    };
    if run::last_generation(&text).is_none() {
        return Err(field("--run", &format!("a run folder whose {origin} has rows")).into());
    }
    let g = reached(dir, &settings, &text, args.generation)?;
    let rows =
        run::population_rows(&text, &origin, |generation, rank| generation == g && ranks.contains(&rank))?;
    if rows.is_empty() {
        return Err(InputError::Field {
            file: origin,
            field: "generation/ranks".into(),
            expected: format!("a generation and ranks the run has: none in generation {g} for {ranks:?}"),
        }
        .into());
    }
    let sim = Sim::from_settings(settings)?;
    let population = sim.settings.ga.population;
    let prefix = format!("generation_{g:03}");
    let label = |rank: usize| format!("{prefix}/rank_{rank:03}");
    // The ranks the generation has, of those asked for.
    let (first, last) =
        (rows.iter().map(|r| r.rank).min().unwrap_or(0), rows.iter().map(|r| r.rank).max().unwrap_or(0));
    let which = match &args.ranks {
        Some(_) => format!("ranks{first}-{last}"),
        None => "all".into(),
    };
    let name = super::setup::file_name(&format!("replay-{}-g{g}-{which}", sim.settings.name));
    let sinks = sinks_from(&args.record, PathBuf::from("recordings").join(format!("{name}.rrd")))?;
    let title = format!(
        "{} generation {g}: {} individuals in {}",
        sim.settings.name,
        rows.len(),
        sim.environment.name
    );
    let started = std::time::Instant::now();
    let labels: Vec<String> = rows.iter().map(|r| label(r.rank)).collect();
    let logger =
        Logger::start(&sinks, &name, neurogen::scene::generation_blueprint(&prefix, &title, &labels))?;
    logger.send(LogMsg::World {
        prefix: String::new(),
        environment: sim.environment.clone(),
        robot: sim.settings.robot.clone(),
    });
    let mut kills: Vec<&str> = Vec::new();
    for row in &rows {
        let e = neurogen::ga::Evaluated {
            genome: row.genome.clone(),
            start: row.start,
            outcome: neurogen::sim::LifeOutcome { fitness: row.fitness, ..Default::default() },
            index: row.index,
        };
        let mut r = run::replay_evaluated(&sim, &e, g, &label(row.rank), format!("rank {}", row.rank));
        r.tint = Some(neurogen::scene::rank_color(row.rank, population));
        r.trail_steps = neurogen::scene::TRAIL_STEPS / 2;
        kills.extend(r.life.outcome.kill.map(|k| k.name()));
        logger.send(LogMsg::Replay(Box::new(r)));
    }
    let saved = logger.saved_to().map(Path::to_path_buf);
    logger.finish()?;
    let mut causes: Vec<(&str, usize)> = Vec::new();
    for k in kills {
        match causes.iter_mut().find(|c| c.0 == k) {
            Some(c) => c.1 += 1,
            None => causes.push((k, 1)),
        }
    }
    let killed: Vec<String> = causes.iter().map(|(k, n)| format!("{n} {k}")).collect();
    eprintln!(
        "{title}: relived in {:.2} s; killed: {}",
        started.elapsed().as_secs_f64(),
        if killed.is_empty() { "none".to_string() } else { killed.join(", ") }
    );
    if let Some(p) = saved {
        eprintln!(
            "recording {} ({:.1} MB)",
            p.display(),
            std::fs::metadata(&p).map_or(0.0, |m| m.len() as f64 / 1e6)
        );
    }
    Ok(ExitCode::SUCCESS)
}
