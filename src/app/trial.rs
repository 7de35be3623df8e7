//! `neurogen test`: genomes tested over many lives in several environments, from the same seeded
//! random poses for every genome; the results as a table (printed, `test.md`, `test.csv`), every
//! life in `lives.csv`, and with a recording the lives themselves (all, or the worst of each).

use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

use rayon::prelude::*;

use super::setup::settings_from;
use super::stats::mean_sd;
use crate::cli::{ExperimentArgs, TestArgs};
use neurogen::brain::Genome;
use neurogen::brain::GenomeFile;
use neurogen::error::InputError;
use neurogen::ga::{evaluate, thread_pool};
use neurogen::log::{LogMsg, Logger, Sinks};
use neurogen::rng::{SimRng, Stream, stream};
use neurogen::run::{self, write_atomic};
use neurogen::scene;
use neurogen::sim::{KillCause, LifeOutcome, Pose, Sim};
use neurogen::spec::{EnvironmentSource, Settings};

fn field(flag: &str, expected: &str) -> InputError {
    InputError::Field { file: "command line".into(), field: flag.into(), expected: expected.into() }
}

/// A genome under test and the settings it lives under.
struct Candidate {
    label: String,
    genome: Genome,
    settings: Settings,
}

/// One life: which genome, environment and life it was, where it started, how it went.
struct Lived {
    candidate: usize,
    environment: usize,
    life: usize,
    start: Pose,
    outcome: LifeOutcome,
}

/// A life's generator: its start pose is the first draw, so every genome starts from the same pose.
fn life_rng(seed: u64, environment: usize, life: usize) -> SimRng {
    stream(seed, &[Stream::Trial as u64, environment as u64, life as u64])
}

/// A name fit for an entity path and a file: letters, digits, `-` and `_`.
fn slug(s: &str) -> String {
    let out: String =
        s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect();
    if out.is_empty() { "unnamed".into() } else { out }
}

/// `base`, or `base-2`, `base-3`... whichever `taken` does not hold yet.
fn unique(base: String, taken: &[String]) -> String {
    (1..)
        .map(|n| if n == 1 { base.clone() } else { format!("{base}-{n}") })
        .find(|l| !taken.contains(l))
        .unwrap_or(base)
}

fn candidates(args: &TestArgs) -> Result<Vec<Candidate>, InputError> {
    let mut out: Vec<Candidate> = Vec::new();
    let mut add = |label: String, genome: Genome, settings: Settings| {
        let taken: Vec<String> = out.iter().map(|c| c.label.clone()).collect();
        out.push(Candidate { label: unique(slug(&label), &taken), genome, settings });
    };
    for path in &args.genomes {
        let settings = settings_from(&ExperimentArgs { config: args.config.clone(), ..Default::default() })?;
        let label = path.file_stem().map_or("genome".into(), |s| s.to_string_lossy().into_owned());
        let genome = GenomeFile::load(path)?.genome_for(&path.display().to_string(), &settings.controller)?;
        add(label, genome, settings);
    }
    for dir in &args.runs {
        let (settings, genome) = run_best(dir)?;
        let label = dir.file_name().map_or("run".into(), |s| s.to_string_lossy().into_owned());
        add(label, genome, settings);
    }
    if out.is_empty() {
        return Err(field("--genome, --run", "at least one genome to test: --genome FILE or --run DIR"));
    }
    Ok(out)
}

/// A run folder's best genome and settings. A run that stopped early is said to have (its best is
/// its last generation's); one with no best yet is refused with why.
fn run_best(dir: &Path) -> Result<(Settings, Genome), InputError> {
    let settings = run::settings_of(dir)?;
    let best = dir.join(run::BEST_FILE);
    if !best.is_file() {
        return Err(InputError::refused(
            dir.display().to_string(),
            format!(
                "the run has no {} yet: it is still running, or was stopped before its first generation",
                run::BEST_FILE
            ),
        ));
    }
    let genome = GenomeFile::load(&best)?.genome_for(&best.display().to_string(), &settings.controller)?;
    let record = run::RunRecord::load(&dir.join(run::RUN_FILE)).ok();
    if let Some(r) = record.filter(|r| !r.completed) {
        let at = r.champion.map_or(0, |c| c.generation);
        eprintln!(
            "neurogen: note: {} stopped at generation {at} of {}: its best.json is that generation's best",
            dir.display(),
            settings.ga.generations
        );
    }
    Ok((settings, genome))
}

/// The most lives one test lives (every one is kept for `lives.csv`).
const MAX_LIVES: usize = 10_000_000;

const CAUSES: [KillCause; 4] =
    [KillCause::Spinning, KillCause::Stuck, KillCause::Oscillating, KillCause::BatteryEmpty];

/// One genome in one environment, over its lives.
struct Summary {
    genome: String,
    environment: String,
    lives: usize,
    fitness: (f64, f64),
    kills: [usize; 4],
    blocked_per_life: f64,
    recharges: usize,
    steps_per_life: f64,
}

fn summarise(genome: &str, environment: &str, lives: &[&Lived]) -> Summary {
    let n = lives.len().max(1) as f64;
    let fitness: Vec<f64> = lives.iter().map(|l| l.outcome.fitness).collect();
    Summary {
        genome: genome.into(),
        environment: environment.into(),
        lives: lives.len(),
        fitness: mean_sd(&fitness),
        kills: CAUSES.map(|c| lives.iter().filter(|l| l.outcome.kill == Some(c)).count()),
        blocked_per_life: lives.iter().map(|l| l.outcome.collisions).sum::<usize>() as f64 / n,
        recharges: lives.iter().map(|l| l.outcome.charges).sum(),
        steps_per_life: lives.iter().map(|l| l.outcome.steps_lived).sum::<usize>() as f64 / n,
    }
}

pub fn run(args: TestArgs) -> anyhow::Result<ExitCode> {
    // Everything is checked before anything is written.
    neurogen::error::check_output_dir("--out", &args.out)?;
    let record = &args.record;
    let sinks = if record.save.is_none() && !record.spawn && record.connect.is_none() {
        None
    } else {
        let sinks = Sinks { save: record.save.clone(), spawn: record.spawn, connect: record.connect.clone() };
        sinks.validate()?;
        Some(sinks)
    };
    if args.worst.is_some() && sinks.is_none() {
        return Err(
            field("--worst", "a recording to pick the lives for: --save, --spawn or --connect").into()
        );
    }
    let candidates = candidates(&args)?;
    let envs = args.env.as_ref().map_or(1, |e| e.len().max(1));
    let lives = (args.lives as usize).saturating_mul(envs).saturating_mul(candidates.len());
    if lives > MAX_LIVES {
        return Err(field(
            "--lives",
            &format!(
                "at most {MAX_LIVES} lives in all (lives x environments x genomes): {} x {envs} x {} is {lives}",
                args.lives,
                candidates.len()
            ),
        )
        .into());
    }
    // Each genome in each environment: the --env list, or each genome's own environment.
    let env_names: Option<&Vec<String>> = args.env.as_ref().filter(|e| !e.is_empty());
    let mut sims: Vec<Vec<Sim>> = Vec::new();
    for c in &candidates {
        let mut per_env = Vec::new();
        match env_names {
            Some(names) => {
                for name in names {
                    let mut settings = c.settings.clone();
                    settings.environment = EnvironmentSource::Named(name.clone());
                    per_env.push(Sim::from_settings(settings)?);
                }
            }
            None => per_env.push(Sim::from_settings(c.settings.clone())?),
        }
        sims.push(per_env);
    }
    // The environments' names in the table and the recording, one per column of `sims`.
    let mut environments: Vec<String> = Vec::new();
    for sim in &sims[0] {
        let name = unique(slug(&sim.environment.name), &environments);
        environments.push(name);
    }

    let pool = thread_pool(args.threads)?;
    let jobs: Vec<(usize, usize, usize)> = (0..candidates.len())
        .flat_map(|c| {
            (0..environments.len()).flat_map(move |e| (0..args.lives as usize).map(move |l| (c, e, l)))
        })
        .collect();
    let lived: Vec<Lived> = pool.install(|| {
        jobs.par_iter()
            .map(|&(c, e, l)| {
                let tested = evaluate(&sims[c][e], &candidates[c].genome, &mut life_rng(args.seed, e, l), 0);
                Lived { candidate: c, environment: e, life: l, start: tested.start, outcome: tested.outcome }
            })
            .collect()
    });
    let mut summaries = Vec::new();
    for (c, candidate) in candidates.iter().enumerate() {
        for (e, environment) in environments.iter().enumerate() {
            let lives: Vec<&Lived> =
                lived.iter().filter(|l| l.candidate == c && l.environment == e).collect();
            summaries.push(summarise(&candidate.label, environment, &lives));
        }
    }

    std::fs::create_dir_all(&args.out)?;
    let described =
        format!("{} lives per genome and environment from the poses of seed {}", args.lives, args.seed);
    write_atomic(&args.out.join("test.md"), markdown(&summaries, &described).as_bytes())?;
    write_atomic(&args.out.join("test.csv"), summary_csv(&summaries).as_bytes())?;
    write_atomic(&args.out.join("lives.csv"), lives_csv(&lived, &candidates, &environments).as_bytes())?;
    print!("{}", table(&summaries));
    eprintln!("{described}; {} in {}", ["test.md", "test.csv", "lives.csv"].join(", "), args.out.display());

    if let Some(sinks) = sinks {
        record_lives(&sinks, &args, &candidates, &sims, &environments, &lived)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The lives in a recording, a world per environment: all of them, or each genome's `--worst K`.
fn record_lives(
    sinks: &Sinks,
    args: &TestArgs,
    candidates: &[Candidate],
    sims: &[Vec<Sim>],
    environments: &[String],
    lived: &[Lived],
) -> anyhow::Result<()> {
    // The lives to record, environment by environment, each genome's in turn.
    let mut chosen: Vec<Vec<(usize, &Lived)>> = vec![Vec::new(); environments.len()];
    for (c, _) in candidates.iter().enumerate() {
        for (e, per_env) in chosen.iter_mut().enumerate() {
            let mut lives: Vec<&Lived> =
                lived.iter().filter(|l| l.candidate == c && l.environment == e).collect();
            if let Some(k) = args.worst {
                lives.sort_by(|a, b| {
                    a.outcome.fitness.total_cmp(&b.outcome.fitness).then(a.life.cmp(&b.life))
                });
                lives.truncate(k as usize);
            }
            per_env.extend(lives.into_iter().map(|l| (c, l)));
        }
    }
    let label = |e: usize, c: usize, life: usize| {
        format!("{}/lives/{}/life_{life:03}", environments[e], candidates[c].label)
    };
    let layout: Vec<(String, Vec<String>)> = chosen
        .iter()
        .enumerate()
        .map(|(e, lives)| {
            (environments[e].clone(), lives.iter().map(|(c, l)| label(e, *c, l.life)).collect())
        })
        .collect();
    let logger = Logger::start(sinks, "test", scene::trials_blueprint(&layout))?;
    for (e, name) in environments.iter().enumerate() {
        let sim = &sims[0][e];
        logger.send(LogMsg::World {
            prefix: name.clone(),
            environment: sim.environment.clone(),
            robot: sim.settings.robot.clone(),
        });
    }
    for (e, lives) in chosen.iter().enumerate() {
        for (c, l) in lives {
            let (candidate, sim) = (&candidates[*c], &sims[*c][e]);
            let mut rng = life_rng(args.seed, e, l.life);
            let start = sim.random_pose(&mut rng).unwrap_or(l.start);
            let title = format!(
                "{} in {}, life {}: fitness {:.3}{}",
                candidate.label,
                environments[e],
                l.life,
                l.outcome.fitness,
                l.outcome.kill.map_or(String::new(), |k| format!(" (killed: {})", k.name()))
            );
            let mut r =
                run::replay(sim, &candidate.genome, start, &mut rng, &label(e, *c, l.life), title, None);
            r.world = environments[e].clone();
            r.tint = (candidates.len() > 1).then(|| scene::rank_color(*c, candidates.len()));
            logger.send(LogMsg::Replay(Box::new(r)));
        }
    }
    let saved = logger.saved_to().map(Path::to_path_buf);
    logger.finish()?;
    if let Some(p) = saved {
        eprintln!("recording {}", p.display());
    }
    Ok(())
}

fn kills_text(kills: &[usize; 4]) -> String {
    kills.iter().map(usize::to_string).collect::<Vec<_>>().join(" / ")
}

/// The table as printed: one row per genome and environment.
fn table(summaries: &[Summary]) -> String {
    let mut s = format!(
        "{:<20} {:<12} {:>6} {:>17} {:>26} {:>14} {:>10}\n",
        "genome",
        "environment",
        "lives",
        "fitness",
        "killed (spin/stuck/osc/bat)",
        "blocked/life",
        "recharges"
    );
    for r in summaries {
        let _ = writeln!(
            s,
            "{:<20} {:<12} {:>6} {:>17} {:>26} {:>14.2} {:>10}",
            r.genome,
            r.environment,
            r.lives,
            format!("{:.3} ± {:.3}", r.fitness.0, r.fitness.1),
            kills_text(&r.kills),
            r.blocked_per_life,
            r.recharges
        );
    }
    s
}

fn markdown(summaries: &[Summary], described: &str) -> String {
    let mut s = format!(
        "# Test\n\n{described}. Fitness: mean ± sample standard deviation over the lives. Killed: \
         lives ended by the kill rule (spinning / stuck / oscillating) or an empty battery.\n\n\
         | genome | environment | lives | fitness | killed (spinning / stuck / oscillating / battery) | blocked moves per life | recharges | steps lived per life |\n\
         |---|---|---|---|---|---|---|---|\n"
    );
    for r in summaries {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.3} ± {:.3} | {} | {:.2} | {} | {:.1} |",
            r.genome,
            r.environment,
            r.lives,
            r.fitness.0,
            r.fitness.1,
            kills_text(&r.kills),
            r.blocked_per_life,
            r.recharges,
            r.steps_per_life
        );
    }
    s
}

fn summary_csv(summaries: &[Summary]) -> String {
    let mut s = String::from(
        "genome,environment,lives,fitness_mean,fitness_sd,killed_spinning,killed_stuck,killed_oscillating,\
         killed_battery_empty,blocked_moves_per_life,recharges,steps_per_life\n",
    );
    for r in summaries {
        let [spin, stuck, osc, bat] = r.kills;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{spin},{stuck},{osc},{bat},{},{},{}",
            r.genome,
            r.environment,
            r.lives,
            r.fitness.0,
            r.fitness.1,
            r.blocked_per_life,
            r.recharges,
            r.steps_per_life
        );
    }
    s
}

fn lives_csv(lived: &[Lived], candidates: &[Candidate], environments: &[String]) -> String {
    let mut s = String::from(
        "genome,environment,life,start_x_mm,start_y_mm,start_heading_rad,fitness,steps,kill,blocked_moves,recharges\n",
    );
    for l in lived {
        let o = &l.outcome;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{}",
            candidates[l.candidate].label,
            environments[l.environment],
            l.life,
            l.start.x_mm,
            l.start.y_mm,
            l.start.heading_rad,
            o.fitness,
            o.steps_lived,
            o.kill.map_or("", |k| k.name()),
            o.collisions,
            o.charges
        );
    }
    s
}
