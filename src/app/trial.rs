//! `neurogen test`: genomes tested over many lives in several environments, from the same seeded
//! random poses for every genome; the results as a table (printed, `test.md`, `test.csv`), every
//! life in `lives.csv`, and with a recording the lives themselves (all, or the worst of each).

use crate::app::Exit;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::setup::{file_name, genome_settings};
use crate::brain::{Genome, GenomeFile};
use crate::cli::TestArgs;
use crate::error::InputError;
use crate::ga::{evaluate, mean_sd, thread_pool, trial_rng};
use crate::log::{LogMsg, Logger, Sinks};
use crate::run::{self, write_atomic};
use crate::scene;
use crate::sim::{KillCause, LifeOutcome, Pose};
use crate::spec::{EnvironmentSource, EnvironmentSpec, Settings};
use crate::task::{OutcomeTerms, Task};

/// A genome under test, the settings it lives under, and its simulator in each environment it is
/// tested in (indices into [`Config::environments`]).
struct Candidate {
    label: String,
    genome: Genome,
    sims: Vec<(usize, Box<dyn Task>)>,
}

/// Everything `test` runs with, checked before any life.
struct Config {
    candidates: Vec<Candidate>,
    /// Every environment some genome is tested in, by the name its table and recording use.
    environments: Vec<(String, EnvironmentSpec)>,
    lives: usize,
    seed: u64,
    out: PathBuf,
    sinks: Option<Sinks>,
    worst: Option<usize>,
    threads: usize,
}

/// One life: which genome, environment and life it was, where it started, how it went.
struct Lived {
    candidate: usize,
    environment: usize,
    life: usize,
    start: Pose,
    outcome: LifeOutcome,
}

/// `base`, or `base-2`, `base-3`... whichever `taken` does not hold yet.
fn unique(base: String, taken: &[String]) -> String {
    (1..)
        .map(|n| if n == 1 { base.clone() } else { format!("{base}-{n}") })
        .find(|l| !taken.contains(l))
        .unwrap_or(base)
}

impl Config {
    fn from_args(args: &TestArgs) -> anyhow::Result<Config> {
        crate::error::check_output_dir("--out", &args.out)?;
        let record = &args.record;
        let sinks = Sinks {
            save: record.save.clone(),
            spawn: record.spawn,
            connect: record.connect.clone(),
            web: None,
        };
        let mut sinks = if sinks.is_empty() && !record.web.serve_web { None } else { Some(sinks) };
        if let Some(s) = &mut sinks {
            s.validate()?;
            s.web = super::setup::web_server(&record.web)?;
        }
        if args.worst.is_some() && sinks.is_none() {
            return Err(InputError::flag(
                "--worst",
                "a recording to pick the lives for: --save, --spawn or --connect",
            )
            .into());
        }
        let genomes = genomes(args)?;
        let envs = match (&args.env, args.as_evaluated) {
            (Some(e), _) => e.len().max(1),
            (None, true) => genomes.iter().map(|g| 1 + g.2.evaluation.environments.len()).max().unwrap_or(1),
            (None, false) => 1,
        };
        let lives = (args.lives as usize).saturating_mul(envs).saturating_mul(genomes.len());
        if lives > MAX_LIVES {
            return Err(InputError::flag(
                "--lives",
                format!(
                    "at most {MAX_LIVES} lives in all (lives x environments x genomes): {} x {envs} x {} is {lives}",
                    args.lives,
                    genomes.len()
                ),
            )
            .into());
        }
        let list = args.env.as_deref().filter(|e| !e.is_empty());
        let (candidates, environments) = placed(genomes, list, args.as_evaluated)?;
        Ok(Config {
            candidates,
            environments,
            lives: args.lives as usize,
            seed: args.seed,
            out: args.out.clone(),
            sinks,
            worst: args.worst.map(|k| k as usize),
            threads: args.threads,
        })
    }
}

/// The genomes `--genome` and `--run` name, each with its settings and a label of its own.
fn genomes(args: &TestArgs) -> Result<Vec<(String, Genome, Settings)>, InputError> {
    let mut out: Vec<(String, Genome, Settings)> = Vec::new();
    let mut add = |label: String, genome: Genome, settings: Settings| {
        let taken: Vec<String> = out.iter().map(|c| c.0.clone()).collect();
        out.push((unique(file_name(&label), &taken), genome, settings));
    };
    for path in &args.genomes {
        // A genome in a run's folder (its best.json) is tested under that run's settings, in its
        // environment, unless --config says otherwise; it is labelled by the folder then.
        let (settings, folder) = genome_settings(path, args.config.as_deref())?;
        let stem = path.file_stem().map_or("genome".into(), |s| s.to_string_lossy().into_owned());
        let label = match folder
            .and_then(|d| std::fs::canonicalize(d).ok())
            .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
        {
            Some(run_name) => format!("{run_name}-{stem}"),
            None => stem,
        };
        let genome = GenomeFile::load(path)?.genome_for(&path.display().to_string(), &settings)?;
        add(label, genome, settings);
    }
    // A run is labelled by its folder, and by its parent's too when another run's folder has the
    // same name (a study's `five-lives/run_4` beside `one-life/run_4`).
    let name_of = |dir: &Path| dir.file_name().map_or("run".into(), |s| s.to_string_lossy().into_owned());
    for dir in &args.runs {
        let (settings, genome) = run_best(dir)?;
        let name = name_of(dir);
        let shared = args.runs.iter().filter(|d| name_of(d) == name).count() > 1;
        let parent = std::fs::canonicalize(dir).ok().and_then(|d| d.parent().map(name_of));
        let label = match parent {
            Some(parent) if shared => format!("{parent}-{name}"),
            _ => name,
        };
        add(label, genome, settings);
    }
    if out.is_empty() {
        return Err(InputError::flag(
            "--genome, --run",
            "at least one genome to test: --genome FILE or --run DIR",
        ));
    }
    Ok(out)
}

/// The environments of a test, once each, by name (made unique), in the order they come.
type Environments = Vec<(String, EnvironmentSpec)>;

/// Each genome in each environment: the `--env` list, or (without one) each genome's own, and
/// with `as_evaluated` its settings' training environments too.
fn placed(
    genomes: Vec<(String, Genome, Settings)>,
    list: Option<&[String]>,
    as_evaluated: bool,
) -> Result<(Vec<Candidate>, Environments), InputError> {
    let mut environments: Environments = Vec::new();
    let mut candidates = Vec::new();
    for (label, genome, settings) in genomes {
        let mut sims = Vec::new();
        let named: Vec<Option<EnvironmentSource>> = match list {
            Some(names) => names.iter().map(|n| Some(EnvironmentSource::Named(n.clone()))).collect(),
            None if as_evaluated => std::iter::once(None)
                .chain(settings.evaluation.environments.iter().cloned().map(Some))
                .collect(),
            None => vec![None],
        };
        for name in named {
            let mut settings = settings.clone();
            if let Some(source) = name {
                crate::task::set_environment(&mut settings, source, "--env")?;
            }
            // A test life is one life: the training environments matter only as places to test in.
            settings.evaluation.environments.clear();
            let sim = crate::task::build(settings)?;
            let e = match environments.iter().position(|(_, spec)| spec == sim.home()) {
                Some(e) => e,
                None => {
                    let taken: Vec<String> = environments.iter().map(|(n, _)| n.clone()).collect();
                    environments.push((unique(file_name(&sim.home().name), &taken), sim.home().clone()));
                    environments.len() - 1
                }
            };
            if !sims.iter().any(|(i, _)| *i == e) {
                sims.push((e, sim));
            }
        }
        candidates.push(Candidate { label, genome, sims });
    }
    Ok((candidates, environments))
}

/// A run folder's best genome and settings. A run that stopped early is said to have (its best is
/// its last generation's); one with no best yet is refused with why.
pub(super) fn run_best(dir: &Path) -> Result<(Settings, Genome), InputError> {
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
    let genome = GenomeFile::load(&best)?.genome_for(&best.display().to_string(), &settings)?;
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

pub fn run(args: TestArgs) -> anyhow::Result<Exit> {
    let c = Config::from_args(&args)?;
    let pool = thread_pool(c.threads)?;
    let keys: Vec<u64> = c.environments.iter().map(|(_, spec)| spec.key()).collect();
    let jobs: Vec<(usize, usize, usize)> = c
        .candidates
        .iter()
        .enumerate()
        .flat_map(|(k, cand)| (0..cand.sims.len()).flat_map(move |s| (0..c.lives).map(move |l| (k, s, l))))
        .collect();
    let lived: Vec<Lived> = pool.install(|| {
        jobs.par_iter()
            .map(|&(k, s, l)| {
                let (e, sim) = &c.candidates[k].sims[s];
                let mut rng = trial_rng(c.seed, keys[*e], l);
                let tested = evaluate(&**sim, 0, &c.candidates[k].genome, &mut rng, 0);
                Lived { candidate: k, environment: *e, life: l, start: tested.start, outcome: tested.outcome }
            })
            .collect()
    });
    let mut summaries = Vec::new();
    for (k, candidate) in c.candidates.iter().enumerate() {
        for (e, _) in &candidate.sims {
            let lives: Vec<&Lived> =
                lived.iter().filter(|l| l.candidate == k && l.environment == *e).collect();
            summaries.push(summarise(&candidate.label, &c.environments[*e].0, &lives));
        }
    }
    std::fs::create_dir_all(&c.out)?;
    let described = format!("{} lives per genome and environment from the poses of seed {}", c.lives, c.seed);
    let terms =
        OutcomeTerms::of_all(c.candidates.iter().flat_map(|k| &k.sims).map(|(_, t)| t.outcome_terms()));
    write_atomic(&c.out.join("test.md"), markdown(&summaries, &described, &terms).as_bytes())?;
    write_atomic(&c.out.join("test.csv"), summary_csv(&summaries, &terms).as_bytes())?;
    write_atomic(&c.out.join("lives.csv"), lives_csv(&lived, &c, &terms).as_bytes())?;
    print!("{}", table(&summaries, &terms));
    eprintln!("{described}; {} in {}", ["test.md", "test.csv", "lives.csv"].join(", "), c.out.display());
    if let Some(sinks) = &c.sinks {
        record_lives(sinks, &c, &lived)?;
        super::setup::keep_serving(sinks.web.as_ref());
    }
    Ok(Exit::SUCCESS)
}

/// The lives in a recording, a world per environment: all of them, or each genome's `--worst K`.
fn record_lives(sinks: &Sinks, c: &Config, lived: &[Lived]) -> anyhow::Result<()> {
    // The lives to record, environment by environment, each genome's in turn.
    let mut chosen: Vec<Vec<&Lived>> = vec![Vec::new(); c.environments.len()];
    for (k, candidate) in c.candidates.iter().enumerate() {
        for (e, _) in &candidate.sims {
            let mut lives: Vec<&Lived> =
                lived.iter().filter(|l| l.candidate == k && l.environment == *e).collect();
            if let Some(worst) = c.worst {
                lives.sort_by(|a, b| {
                    a.outcome.fitness.total_cmp(&b.outcome.fitness).then(a.life.cmp(&b.life))
                });
                lives.truncate(worst);
            }
            chosen[*e].extend(lives);
        }
    }
    let label = |l: &Lived| {
        format!(
            "{}/lives/{}/life_{:03}",
            c.environments[l.environment].0, c.candidates[l.candidate].label, l.life
        )
    };
    let layout: Vec<(String, Vec<String>)> = chosen
        .iter()
        .enumerate()
        .map(|(e, lives)| (c.environments[e].0.clone(), lives.iter().map(|l| label(l)).collect()))
        .collect();
    let of = c.candidates.len();
    let whose: Vec<String> = (0..of)
        .filter_map(|k| scene::rank_color_name(k, of).map(|name| format!("{} {name}", c.candidates[k].label)))
        .collect();
    // The tasks' name for a life's summed fitness, or general words where they name it apart.
    let mut names = c.candidates.iter().flat_map(|k| &k.sims).map(|(_, t)| t.panels().fitness_so_far);
    let first = names.next().unwrap_or("fitness so far");
    let fitness_so_far = if names.all(|n| n == first) { first } else { "fitness so far" };
    let logger =
        Logger::start(sinks, "test", scene::trials_blueprint(&layout, &whose.join(", "), fitness_so_far))?;
    for (e, (name, _)) in c.environments.iter().enumerate() {
        let Some(sim) = c.candidates.iter().flat_map(|k| &k.sims).find(|(i, _)| *i == e).map(|(_, s)| s)
        else {
            continue;
        };
        run::send_world_at(&logger, &**sim, 0, name.clone());
    }
    for l in chosen.iter().flatten() {
        let candidate = &c.candidates[l.candidate];
        let Some((_, sim)) = candidate.sims.iter().find(|(e, _)| *e == l.environment) else { continue };
        let mut rng = trial_rng(c.seed, c.environments[l.environment].1.key(), l.life);
        let start = crate::ga::redrawn_start(&**sim, 0, &mut rng, l.start);
        let env_name = &c.environments[l.environment].0;
        let title = format!(
            "{} in {env_name}, life {}: fitness {:.3}{}",
            candidate.label,
            l.life,
            l.outcome.fitness,
            l.outcome.kill.map_or(String::new(), |k| format!(" (killed: {})", k.name()))
        );
        let mut r = run::replay(&**sim, 0, &candidate.genome, start, &mut rng, &label(l), title, None);
        r.world = env_name.clone();
        // A genome's colour (when there are several), a shade lighter for each of its lives.
        r.tint = (of > 1).then(|| scene::lighter(scene::rank_color(l.candidate, of), l.life));
        logger.send(LogMsg::Replay(Box::new(r)));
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

/// The table as printed: one row per genome and environment, the columns the tasks count.
fn table(summaries: &[Summary], terms: &OutcomeTerms) -> String {
    let mut s = format!("{:<20} {:<12} {:>6} {:>17}", "genome", "environment", "lives", "fitness");
    let headers = [("killed (spin/stuck/osc/bat)", 26), (terms.blocked.short, 14), ("recharges", 10)];
    for (header, width) in terms.counted(headers) {
        let _ = write!(s, " {header:>width$}");
    }
    s.push('\n');
    for r in summaries {
        let fitness = format!("{:.3} ± {:.3}", r.fitness.0, r.fitness.1);
        let _ = write!(s, "{:<20} {:<12} {:>6} {fitness:>17}", r.genome, r.environment, r.lives);
        let cells = [
            format!("{:>26}", kills_text(&r.kills)),
            format!("{:>14.2}", r.blocked_per_life),
            format!("{:>10}", r.recharges),
        ];
        terms.counted(cells).for_each(|cell| {
            let _ = write!(s, " {cell}");
        });
        s.push('\n');
    }
    s
}

fn markdown(summaries: &[Summary], described: &str, terms: &OutcomeTerms) -> String {
    let mut s = format!("# Test\n\n{described}. Fitness: mean ± sample standard deviation over the lives.");
    if terms.kills {
        s.push_str(
            " Killed: lives ended by the kill rule (spinning / stuck / oscillating) or an empty battery.",
        );
    }
    let mut header = String::from("| genome | environment | lives | fitness |");
    let blocked = format!("{} per life", terms.blocked.words);
    for h in terms.counted(["killed (spinning / stuck / oscillating / battery)", &blocked, "recharges"]) {
        let _ = write!(header, " {h} |");
    }
    header.push_str(" steps lived per life |");
    let columns = header.matches('|').count() - 1;
    let _ = write!(s, "\n\n{header}\n|{}\n", "---|".repeat(columns));
    for r in summaries {
        let _ = write!(
            s,
            "| {} | {} | {} | {:.3} ± {:.3} |",
            r.genome, r.environment, r.lives, r.fitness.0, r.fitness.1
        );
        let cells = [kills_text(&r.kills), format!("{:.2}", r.blocked_per_life), r.recharges.to_string()];
        terms.counted(cells).for_each(|cell| {
            let _ = write!(s, " {cell} |");
        });
        let _ = writeln!(s, " {:.1} |", r.steps_per_life);
    }
    s
}

fn summary_csv(summaries: &[Summary], terms: &OutcomeTerms) -> String {
    let mut s = String::from("genome,environment,lives,fitness_mean,fitness_sd");
    let blocked = format!("{}_per_life", terms.blocked.column);
    let kills = "killed_spinning,killed_stuck,killed_oscillating,killed_battery_empty";
    terms.counted([kills, &blocked, "recharges"]).for_each(|h| {
        let _ = write!(s, ",{h}");
    });
    s.push_str(",steps_per_life\n");
    for r in summaries {
        let _ = write!(s, "{},{},{},{},{}", r.genome, r.environment, r.lives, r.fitness.0, r.fitness.1);
        let [spin, stuck, osc, bat] = r.kills;
        let cells =
            [format!("{spin},{stuck},{osc},{bat}"), r.blocked_per_life.to_string(), r.recharges.to_string()];
        terms.counted(cells).for_each(|cell| {
            let _ = write!(s, ",{cell}");
        });
        let _ = writeln!(s, ",{}", r.steps_per_life);
    }
    s
}

fn lives_csv(lived: &[Lived], c: &Config, terms: &OutcomeTerms) -> String {
    let mut s = String::from("genome,environment,life,start_x_mm,start_y_mm,start_heading_rad,fitness,steps");
    terms.counted(["kill", terms.blocked.column, "recharges"]).for_each(|h| {
        let _ = write!(s, ",{h}");
    });
    s.push('\n');
    for l in lived {
        let (o, p) = (&l.outcome, &l.start);
        let (candidate, environment) = (&c.candidates[l.candidate].label, &c.environments[l.environment].0);
        let _ = write!(
            s,
            "{candidate},{environment},{},{},{},{},{},{}",
            l.life, p.x_mm, p.y_mm, p.heading_rad, o.fitness, o.steps_lived
        );
        let cells =
            [o.kill.map_or("", |k| k.name()).to_string(), o.collisions.to_string(), o.charges.to_string()];
        terms.counted(cells).for_each(|cell| {
            let _ = write!(s, ",{cell}");
        });
        s.push('\n');
    }
    s
}
