//! `neurogen reproduce`: the paper's Table 2 in one command. Every experiment's replications, one
//! recording per experiment, a report (markdown and CSV) and the figures.

use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use serde::Deserialize;

use super::setup::{progress_bar, thread_pool};
use crate::brain::Genome;
use crate::cli::ReproduceArgs;
use crate::error::InputError;
use crate::ga::{GenerationStats, Pareto};
use crate::log::{LogMsg, Logger, Sinks};
use crate::rng::{Stream, stream};
use crate::run::{self, RunFolder, RunKind, RunOutcome, RunPlan, write_atomic};
use crate::sim::{KillCause, Sim};
use crate::spec::{SeedGenome, Settings};

pub const TABLE2: &str = include_str!("../../assets/experiments/table2.toml");

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reproduction {
    /// The report's title.
    #[serde(default = "table2_title")]
    pub title: String,
    pub seed: u64,
    pub replications: usize,
    pub test_lives: usize,
    pub report_generations: Vec<usize>,
    #[serde(default)]
    pub settings: toml::Table,
    pub experiments: Vec<ExperimentEntry>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentEntry {
    pub name: String,
    #[serde(default)]
    pub title: String,
    #[serde(default)]
    pub settings: toml::Table,
    /// Seed this experiment's populations from the best individual of an earlier experiment
    /// (Algorithm 1: the modular mode starts from "the neuro-controller that can avoid obstacles").
    #[serde(default)]
    pub seed_from: Option<String>,
}

fn table2_title() -> String {
    "Reproduction of Table 2".into()
}

/// An experiment ready to run: its settings per replication, checked.
struct Planned {
    entry: ExperimentEntry,
    sims: Vec<Sim>,
}

/// What the report says of one experiment.
pub struct ExperimentReport {
    pub name: String,
    pub title: String,
    pub runs: usize,
    /// (generation, best mean, best sd, average mean, average sd) over the runs.
    pub at: Vec<(usize, f64, f64, f64, f64)>,
    pub best_run: usize,
    pub test_lives: usize,
    pub test_mean_fitness: f64,
    pub test_kills: usize,
    pub test_collisions: usize,
    pub test_recharges: usize,
    pub wall_secs: f64,
    /// The best individual's genes (what a later experiment may seed from).
    pub best_genome: Option<Genome>,
    /// The experiment it was seeded from.
    pub seeded_from: Option<String>,
    /// With NSGA-II: the best run's last generation in objective space.
    pub pareto: Option<Pareto>,
}

fn field(file: &str, name: &str, expected: &str) -> InputError {
    InputError::Field { file: file.into(), field: name.into(), expected: expected.into() }
}

impl Reproduction {
    pub fn load(path: Option<&Path>) -> Result<(Reproduction, String), InputError> {
        let (text, origin) = match path {
            Some(p) => (crate::error::read_text(p)?, p.display().to_string()),
            None => (TABLE2.to_string(), "<builtin table2.toml>".to_string()),
        };
        let r: Reproduction = toml::from_str(&text).map_err(|e| InputError::toml(&origin, &e))?;
        if !(1..=1000).contains(&r.replications) {
            return Err(field(&origin, "replications", "a number of runs 1..1000"));
        }
        if r.test_lives > 100_000 {
            return Err(field(&origin, "test_lives", "a number of lives 0..100000"));
        }
        if r.experiments.is_empty() {
            return Err(field(&origin, "experiments", "at least one [[experiments]] entry"));
        }
        for (i, e) in r.experiments.iter().enumerate() {
            let ok = !e.name.is_empty()
                && e.name.len() <= 64
                && e.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
            if !ok {
                return Err(field(
                    &origin,
                    &format!("experiments[{i}].name"),
                    "a name of 1-64 letters, digits, '-' or '_' (it names files)",
                ));
            }
            if r.experiments[..i].iter().any(|o| o.name == e.name) {
                return Err(field(
                    &origin,
                    &format!("experiments[{i}].name"),
                    "a name no other experiment has",
                ));
            }
            if let Some(from) = &e.seed_from
                && !r.experiments[..i].iter().any(|o| &o.name == from)
            {
                return Err(field(
                    &origin,
                    &format!("experiments[{i}].seed_from"),
                    &format!("the name of an experiment listed before `{}`, not `{from}`", e.name),
                ));
            }
        }
        Ok((r, origin))
    }
}

fn mean_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, 0.0);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// Statistics over runs at each reported generation a run has.
fn at_generations(runs: &[Vec<GenerationStats>], generations: &[usize]) -> Vec<(usize, f64, f64, f64, f64)> {
    generations
        .iter()
        .filter(|g| runs.iter().all(|r| r.len() > **g))
        .map(|&g| {
            let best: Vec<f64> = runs.iter().map(|r| r[g].best).collect();
            let avg: Vec<f64> = runs.iter().map(|r| r[g].mean).collect();
            let (bm, bs) = mean_sd(&best);
            let (am, asd) = mean_sd(&avg);
            (g, bm, bs, am, asd)
        })
        .collect()
}

pub fn run(args: ReproduceArgs) -> anyhow::Result<ExitCode> {
    let (mut repro, origin) = Reproduction::load(args.config.as_deref())?;
    if let Some(n) = args.replications {
        if !(1..=1000).contains(&n) {
            return Err(field("command line", "--replications", "a number of runs 1..1000").into());
        }
        repro.replications = n;
    }
    if let Some(seed) = args.seed {
        repro.seed = seed;
    }
    if let Some(names) = &args.experiments {
        for n in names {
            if !repro.experiments.iter().any(|e| &e.name == n) {
                let known: Vec<&str> = repro.experiments.iter().map(|e| e.name.as_str()).collect();
                return Err(field(
                    "command line",
                    "--experiments",
                    &format!("names among {}", known.join(", ")),
                )
                .into());
            }
        }
        repro.experiments.retain(|e| names.contains(&e.name));
        if let Some(e) =
            repro.experiments.iter().find(|e| e.seed_from.as_ref().is_some_and(|f| !names.contains(f)))
        {
            return Err(field(
                "command line",
                "--experiments",
                &format!(
                    "`{}` too: `{}` is seeded from its best individual",
                    e.seed_from.as_deref().unwrap_or_default(),
                    e.name
                ),
            )
            .into());
        }
    }

    // Every experiment's settings, checked before anything is written.
    let mut planned = Vec::new();
    for e in &repro.experiments {
        let mut sims = Vec::new();
        for r in 0..repro.replications {
            let mut flags = toml::Table::new();
            flags.insert("name".into(), e.name.clone().into());
            flags.insert("seed".into(), toml::Value::Integer((repro.seed + r as u64) as i64));
            let mut ga = toml::Table::new();
            if let Some(g) = args.generations {
                ga.insert("generations".into(), toml::Value::Integer(g as i64));
            }
            if let Some(p) = args.population {
                ga.insert("population".into(), toml::Value::Integer(p as i64));
            }
            if !ga.is_empty() {
                flags.insert("ga".into(), ga.into());
            }
            let layers = vec![
                (format!("{origin} [settings]"), repro.settings.clone()),
                (format!("{origin} experiment `{}`", e.name), e.settings.clone()),
                ("command-line flags".to_string(), flags),
            ];
            sims.push(Sim::from_settings(Settings::from_layers(&layers)?)?);
        }
        // A seeded experiment's genomes must fit the controller of the one it is seeded from.
        if let Some(from) = planned.iter().find(|p: &&Planned| e.seed_from.as_ref() == Some(&p.entry.name))
            && !from.sims[0].settings.controller.same_structure(&sims[0].settings.controller)
        {
            return Err(field(
                &origin,
                &format!("experiment `{}` seed_from", e.name),
                &format!("an experiment with the same controller as `{}`'s", e.name),
            )
            .into());
        }
        planned.push(Planned { entry: e.clone(), sims });
    }
    let connect = args.connect.clone();
    Sinks { save: None, spawn: args.spawn, connect: connect.clone() }.validate()?;

    let pool = thread_pool(args.threads)?;
    std::fs::create_dir_all(&args.out)?;
    run::catch_interrupt();
    let started = Instant::now();
    let mut reports = Vec::new();
    let mut interrupted = false;
    for (index, p) in planned.iter_mut().enumerate() {
        // A seeded experiment starts from the best individual of the one it names, run before it.
        if let Some(from) = &p.entry.seed_from
            && let Some(genome) = reports
                .iter()
                .find(|r: &&ExperimentReport| &r.name == from)
                .and_then(|r| r.best_genome.clone())
        {
            let seeded = p
                .sims
                .iter()
                .map(|sim| {
                    let mut settings = sim.settings.clone();
                    settings.ga.seed_genome = Some(SeedGenome::Genes(genome.0.clone()));
                    Sim::from_settings(settings)
                })
                .collect::<Result<Vec<Sim>, _>>()?;
            p.sims = seeded;
        }
        let (report, stopped) = experiment(&args, &repro, index, p, &pool, connect.clone())?;
        reports.push(report);
        if stopped {
            interrupted = true;
            break;
        }
    }
    let total = started.elapsed().as_secs_f64();
    write_atomic(&args.out.join("report.md"), report_md(&repro, &reports, total, interrupted).as_bytes())?;
    write_atomic(&args.out.join("report.csv"), report_csv(&reports).as_bytes())?;
    for r in &reports {
        let last = r.at.last();
        eprintln!(
            "{}: best {} average {} at generation {}; tested best: {:.3} over {} lives, {} killed, {} blocked moves ({:.1} s)",
            r.name,
            last.map_or("-".into(), |a| format!("{:.3}±{:.3}", a.1, a.2)),
            last.map_or("-".into(), |a| format!("{:.3}±{:.3}", a.3, a.4)),
            last.map_or(0, |a| a.0),
            r.test_mean_fitness,
            r.test_lives,
            r.test_kills,
            r.test_collisions,
            r.wall_secs
        );
    }
    eprintln!(
        "reproduction in {total:.1} s: {} and report.csv, figures in {}, recordings in {}",
        args.out.join("report.md").display(),
        args.out.join("figures").display(),
        args.recordings.display()
    );
    Ok(if interrupted { ExitCode::from(130) } else { ExitCode::SUCCESS })
}

/// One experiment: its runs, its recording, its figures, its report row. Returns true as the
/// second value when Ctrl-C stopped it.
fn experiment(
    args: &ReproduceArgs,
    repro: &Reproduction,
    index: usize,
    p: &Planned,
    pool: &rayon::ThreadPool,
    connect: Option<String>,
) -> anyhow::Result<(ExperimentReport, bool)> {
    let started = Instant::now();
    let name = &p.entry.name;
    let first = &p.sims[0];
    let modular = first.settings.is_modular();
    let sinks = Sinks { save: Some(args.recordings.join(format!("{name}.rrd"))), spawn: args.spawn, connect };
    let logger = Logger::start(
        &sinks,
        name,
        crate::scene::evolution_blueprint(
            &[],
            modular,
            first.settings.ga.algorithm == crate::spec::Algorithm::Nsga2,
        ),
    )?;
    logger.send(LogMsg::World {
        prefix: String::new(),
        environment: first.environment.clone(),
        robot: first.settings.robot.clone(),
    });
    logger.send(LogMsg::Event {
        generation: None,
        text: format!("{}: {} replications; {}", p.entry.title, p.sims.len(), run::describe(first)),
    });
    let generations = first.settings.ga.generations;
    let bar = progress_bar((p.sims.len() * (generations + 1)) as u64, name);
    let mut outcomes: Vec<RunOutcome> = Vec::new();
    let mut stopped = false;
    for (r, sim) in p.sims.iter().enumerate() {
        let folder = RunFolder::create(&args.out.join(name).join(format!("run_{}", r + 1)))?;
        let plan = RunPlan {
            kind: RunKind::Replication { run: r + 1, of: p.sims.len() },
            logger: &logger,
            replay_every: None,
            bar: bar.clone(),
            before_last_files: None,
        };
        let outcome = run::run_one(sim, pool, &folder, &plan, None)?;
        stopped = !outcome.completed;
        outcomes.push(outcome);
        if stopped {
            break;
        }
    }
    bar.finish();
    let histories: Vec<Vec<GenerationStats>> = outcomes.iter().map(|o| o.history.clone()).collect();
    let all_generations: Vec<usize> = (0..=generations).collect();
    for (g, best_mean, _, avg_mean, _) in at_generations(&histories, &all_generations) {
        logger.send(LogMsg::MeanCurve { generation: g, best: best_mean, mean: avg_mean });
    }

    // The best individual of the runs (the paper tests it): the best champion over its test lives.
    let best_run = (0..outcomes.len())
        .filter(|i| outcomes[*i].champion.is_some())
        .max_by(|a, b| {
            let f = |i: &usize| outcomes[*i].champion.as_ref().map_or(f64::MIN, |c| c.test_mean_fitness);
            f(a).total_cmp(&f(b)).then(b.cmp(a))
        })
        .unwrap_or(0);
    let sim = &p.sims[best_run];
    let prefix = format!("run {}: ", best_run + 1);
    let figures = args.out.join("figures");
    let title = if p.entry.title.is_empty() { name.clone() } else { p.entry.title.clone() };
    crate::figures::fitness(
        &figures.join(format!("{name}-a-fitness")),
        &format!("{title}: (a) fitness"),
        &histories,
    )?;
    let mut tested = (0.0, 0, 0, 0);
    let pareto = outcomes.get(best_run).and_then(|o| crate::ga::pareto(&sim.settings.ga, &o.last));
    if let Some(p) = &pareto {
        crate::figures::pareto(
            &figures.join(format!("{name}-d-pareto")),
            &format!("{name}: (d) the last generation"),
            p,
        )?;
    }
    if let Some(outcome) = outcomes.get(best_run) {
        if let Some(before) = run::replay_before(sim, outcome, &prefix) {
            crate::figures::path(
                &figures.join(format!("{name}-b-before")),
                &format!("{name}: (b) best before evolution"),
                &sim.environment,
                sim.settings.robot.radius_mm,
                &before.life,
            )?;
            logger.send(LogMsg::Replay(Box::new(before)));
        }
        if let Some(after) = run::replay_after(sim, outcome, &prefix) {
            crate::figures::path(
                &figures.join(format!("{name}-c-after")),
                &format!("{name}: (c) best after evolution"),
                &sim.environment,
                sim.settings.robot.radius_mm,
                &after.life,
            )?;
            logger.send(LogMsg::Replay(Box::new(after)));
        }
        if let Some(champion) = &outcome.champion {
            let lives: Vec<_> = (0..repro.test_lives)
                .map(|life| {
                    let mut rng = stream(repro.seed, &[Stream::Report as u64, index as u64, life as u64]);
                    crate::ga::evaluate(sim, &champion.individual.genome, &mut rng, champion.individual.index)
                        .outcome
                })
                .collect();
            let n = lives.len().max(1) as f64;
            tested = (
                lives.iter().map(|o| o.fitness).sum::<f64>() / n,
                lives.iter().filter(|o| o.kill.is_some_and(|k| k != KillCause::BatteryEmpty)).count(),
                lives.iter().map(|o| o.collisions).sum(),
                lives.iter().map(|o| o.charges).sum(),
            );
        }
    }
    let at = at_generations(&histories, &repro.report_generations);
    logger.send(LogMsg::Event {
        generation: Some(generations),
        text: format!(
            "{name}: best individual from run {}; over {} test lives: mean fitness {:.4}, {} killed, {} blocked moves",
            best_run + 1,
            repro.test_lives,
            tested.0,
            tested.1,
            tested.2
        ),
    });
    logger.finish()?;
    Ok((
        ExperimentReport {
            name: name.clone(),
            title,
            runs: outcomes.len(),
            at,
            best_run: best_run + 1,
            test_lives: repro.test_lives,
            test_mean_fitness: tested.0,
            test_kills: tested.1,
            test_collisions: tested.2,
            test_recharges: tested.3,
            wall_secs: started.elapsed().as_secs_f64(),
            best_genome: outcomes
                .get(best_run)
                .and_then(|o| o.champion.as_ref())
                .map(|c| c.individual.genome.clone()),
            seeded_from: p.entry.seed_from.clone(),
            pareto,
        },
        stopped,
    ))
}

fn report_md(
    repro: &Reproduction,
    reports: &[ExperimentReport],
    total_secs: f64,
    interrupted: bool,
) -> String {
    let mut s = format!("# {}\n\n", repro.title);
    let _ = writeln!(
        s,
        "{} replications per experiment (seeds {} to {}), Table 1's settings. Fitness at each generation: \
         mean ± standard deviation over the replications (sample standard deviation). The best individual \
         of each experiment (the best of its runs' final bests) is tested over {} lives from random poses: \
         its mean fitness, the lives it was killed in (spinning, stuck, oscillating; not an empty battery), \
         its blocked moves in all of them, and its recharges.\n",
        repro.replications,
        repro.seed,
        repro.seed + repro.replications as u64 - 1,
        repro.test_lives
    );
    if interrupted {
        s.push_str("**Interrupted**: the last experiment below has fewer runs than planned, and later ones did not run.\n\n");
    }
    let generations: Vec<usize> =
        reports.first().map(|r| r.at.iter().map(|a| a.0).collect()).unwrap_or_default();
    let mut header = String::from("| experiment | runs |");
    let mut rule = String::from("|---|---|");
    for g in &generations {
        let _ = write!(header, " best @{g} | average @{g} |");
        rule.push_str("---|---|");
    }
    header.push_str(" tested: fitness | killed | blocked moves | recharges | wall time |");
    rule.push_str("---|---|---|---|---|");
    let _ = writeln!(s, "{header}\n{rule}");
    for r in reports {
        let _ = write!(s, "| {} | {} |", r.name, r.runs);
        for a in &r.at {
            let _ = write!(s, " {:.3} ± {:.3} | {:.3} ± {:.3} |", a.1, a.2, a.3, a.4);
        }
        let _ = writeln!(
            s,
            " {:.3} | {} of {} | {} | {} | {:.1} s |",
            r.test_mean_fitness, r.test_kills, r.test_lives, r.test_collisions, r.test_recharges, r.wall_secs
        );
    }
    let _ = writeln!(s, "\nTotal wall time: {total_secs:.1} s.\n\n## Experiments\n");
    for r in reports {
        let seeded = r.seeded_from.as_ref().map_or(String::new(), |from| {
            format!(" Its populations start from the best individual of `{from}` (kept once, the rest mutated copies).")
        });
        let _ = writeln!(
            s,
            "### {}\n\n{}.{seeded} Best individual from run {}. Recording: `recordings/{}.rrd`.\n\n\
             ![(a) fitness](figures/{}-a-fitness.png)\n![(b) before](figures/{}-b-before.png)\n![(c) after](figures/{}-c-after.png)\n",
            r.name, r.title, r.best_run, r.name, r.name, r.name, r.name
        );
        if let Some(p) = &r.pareto {
            let _ = writeln!(
                s,
                "NSGA-II over {}: the best run's last generation has {} individuals in its first front \
                 (the \"after\" individual is the one of them with the best mean fitness over the test lives). \
                 Its extremes:\n\n| {} |\n|{}",
                p.names.join(", "),
                p.front,
                p.names.join(" | "),
                "---|".repeat(p.names.len())
            );
            let front = &p.points[..p.front.min(p.points.len())];
            let mut shown: Vec<&Vec<f32>> = Vec::new();
            for k in 0..p.names.len() {
                if let Some(best) = front.iter().max_by(|a, b| a[k].total_cmp(&b[k]))
                    && !shown.contains(&best)
                {
                    shown.push(best);
                }
            }
            for q in shown {
                let cells: Vec<String> = q.iter().map(|v| format!("{v:.3}")).collect();
                let _ = writeln!(s, "| {} |", cells.join(" | "));
            }
            let _ = writeln!(s, "\n![(d) Pareto front](figures/{}-d-pareto.png)\n", r.name);
        }
    }
    s
}

fn report_csv(reports: &[ExperimentReport]) -> String {
    let mut s = String::from("experiment,runs");
    let generations: Vec<usize> =
        reports.first().map(|r| r.at.iter().map(|a| a.0).collect()).unwrap_or_default();
    for g in &generations {
        let _ = write!(s, ",best_mean_g{g},best_sd_g{g},average_mean_g{g},average_sd_g{g}");
    }
    s.push_str(
        ",best_run,test_lives,test_mean_fitness,test_kills,test_collisions,test_recharges,wall_secs\n",
    );
    for r in reports {
        let _ = write!(s, "{},{}", r.name, r.runs);
        for a in &r.at {
            let _ = write!(s, ",{},{},{},{}", a.1, a.2, a.3, a.4);
        }
        let _ = writeln!(
            s,
            ",{},{},{},{},{},{},{:.3}",
            r.best_run,
            r.test_lives,
            r.test_mean_fitness,
            r.test_kills,
            r.test_collisions,
            r.test_recharges,
            r.wall_secs
        );
    }
    s
}
