//! `neurogen replay`: one individual's life, every step logged, to step through in the viewer.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::setup::{settings_from, sinks_from};
use crate::cli::{ExperimentArgs, ReplayArgs};
use crate::error::InputError;
use crate::log::{self, LogMsg, Logger};
use crate::rng::{Stream, stream};
use crate::run::{self, GenomeFile};
use crate::sim::{Pose, Sim};
use crate::spec::EnvironmentSource;

pub fn run(args: ReplayArgs) -> anyhow::Result<ExitCode> {
    // What to replay, under which settings, and where it starts by default.
    let (mut settings, genome, own_life, what) = match (&args.run, &args.genome) {
        (Some(dir), _) => {
            let config = dir.join(run::SETTINGS_FILE);
            let settings = settings_from(&ExperimentArgs { config: Some(config), ..Default::default() })?;
            let pop_path = dir.join(run::POPULATION_FILE);
            let text = crate::error::read_text(&pop_path)?;
            let row =
                run::find_population_row(&text, &pop_path.display().to_string(), args.generation, args.rank)?;
            let what = format!("{} generation {} rank {}", settings.name, row.generation, row.rank);
            (settings, row.genome, Some(row), what)
        }
        (None, Some(path)) => {
            let settings =
                settings_from(&ExperimentArgs { config: args.config.clone(), ..Default::default() })?;
            let genome = GenomeFile::load(path)?;
            (settings, genome, None, format!("genome {}", path.display()))
        }
        (None, None) => return Err(field("--run, --genome", "one of them: what to replay").into()),
    };
    let same_env = args.env.is_none();
    if let Some(env) = &args.env {
        settings.environment = EnvironmentSource::Named(env.clone());
    }
    if let Some(steps) = args.steps {
        if steps == 0 || steps > 1_000_000 {
            return Err(field("--steps", "a number of steps 1..1000000").into());
        }
        settings.ga.life_steps = steps;
    }
    let sim = Sim::from_settings(settings)?;

    // The individual's own evaluation when nothing was changed; else the given or a random pose.
    let (start, mut rng) = match (&args.pose, args.seed, &own_life) {
        (None, None, Some(row)) if same_env => {
            let mut rng = crate::ga::evaluation_rng(sim.settings.seed, row.generation, row.index);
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

    let name = format!("replay-{}", sanitize(&what));
    let sinks = sinks_from(&args.record, PathBuf::from("recordings").join(format!("{name}.rrd")))?;
    let title = format!("{what} in {}", sim.environment.name);
    let logger =
        Logger::start(&sinks, &name, log::replay_blueprint("replay", &title, sim.settings.is_modular()))?;
    logger.send(LogMsg::World { environment: sim.environment.clone(), robot: sim.settings.robot.clone() });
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

fn field(flag: &str, expected: &str) -> InputError {
    InputError::Field { file: "command line".into(), field: flag.into(), expected: expected.into() }
}

fn sanitize(s: &str) -> String {
    let mut out: String =
        s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '-' }).collect();
    while out.contains("--") {
        out = out.replace("--", "-");
    }
    out.trim_matches('-').chars().take(80).collect()
}
