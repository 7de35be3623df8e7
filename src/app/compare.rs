//! `neurogen compare`: runs or studies side by side, without a study file. Each argument is a
//! group (a run, a unit's runs, or each unit of a study's output): its fitness per generation, mean
//! and spread over its runs, in one figure, and its champion tested over the same lives as
//! `neurogen test --seed` gives it, in one table.

use crate::app::Exit;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::report::md_text;
use crate::cli::{Against, CompareArgs};
use crate::error::{InputError, check_output_dir, check_output_file};
use crate::ga::{self, GenerationStats, mean_sd, thread_pool, trial_rng};
use crate::run::{self, write_atomic};
use crate::sim::{KillCause, LifeOutcome};
use crate::spec::Settings;
use crate::task::OutcomeTerms;

/// One run of a group: its folder, settings and statistics.
struct Run {
    dir: PathBuf,
    settings: Settings,
    stats: Vec<GenerationStats>,
    /// Its final best's mean fitness over the run's own final test lives (`run.json`), once it has one.
    champion_score: Option<f64>,
}

/// A group: its name and its runs, all of one experiment (their settings differ only in seed).
struct Group {
    name: String,
    runs: Vec<Run>,
}

/// A group's champion over the test lives.
struct Tested {
    run: PathBuf,
    lives: Vec<LifeOutcome>,
    terms: OutcomeTerms,
}

const FILES: [&str; 4] = ["compare.md", "compare.csv", "compare-fitness.svg", "compare-fitness.png"];

pub fn run(args: CompareArgs) -> anyhow::Result<Exit> {
    check_output_dir("--out", &args.out)?;
    for f in FILES {
        check_output_file("--out", &args.out.join(f))?;
    }
    let found: Vec<Vec<Group>> = args.dirs.iter().map(|d| groups_in(d)).collect::<Result<_, _>>()?;
    let groups = named(found.into_iter().flatten().collect());
    let pool = thread_pool(args.threads)?;
    let tested: Vec<Tested> =
        groups.iter().map(|g| test_champion(g, &args, &pool)).collect::<Result<Vec<_>, _>>()?;
    std::fs::create_dir_all(&args.out)?;
    let drawn: Vec<crate::figures::Group> = groups.iter().map(|g| curves(g, args.against)).collect();
    let x_label = match args.against {
        Against::Generations => "generation",
        Against::Evaluations => "individuals evaluated",
    };
    crate::figures::side_by_side(&args.out.join("compare-fitness"), "Fitness side by side", x_label, &drawn)?;
    let md = markdown(&groups, &tested, &args);
    write_atomic(&args.out.join("compare.md"), md.as_bytes())?;
    write_atomic(&args.out.join("compare.csv"), csv(&groups, &tested).as_bytes())?;
    print!("{}", md.split("\n\n").nth(2).unwrap_or_default());
    println!("\ncompare.md, compare.csv and compare-fitness.svg/png in {}", args.out.display());
    Ok(Exit::SUCCESS)
}

/// The runs `dir` holds, as groups: a run folder is one group of one run; a folder of run folders
/// one group; a study's output (folders of run folders) a group per folder.
fn groups_in(dir: &Path) -> Result<Vec<Group>, InputError> {
    let name = |d: &Path| {
        d.file_name().map_or_else(|| d.display().to_string(), |n| n.to_string_lossy().into_owned())
    };
    if dir.join(run::SETTINGS_FILE).is_file() {
        return Ok(vec![Group { name: name(dir), runs: vec![read_run(dir)?] }]);
    }
    let runs_in = |d: &Path| -> Vec<PathBuf> {
        subfolders(d).into_iter().filter(|s| s.join(run::SETTINGS_FILE).is_file()).collect()
    };
    let here = runs_in(dir);
    if !here.is_empty() {
        return Ok(vec![group(name(dir), &here)?]);
    }
    let units: Vec<Group> = subfolders(dir)
        .into_iter()
        .filter_map(|u| {
            let runs = runs_in(&u);
            (!runs.is_empty()).then(|| group(name(&u), &runs))
        })
        .collect::<Result<_, _>>()?;
    if units.is_empty() {
        return Err(InputError::refused(
            dir.display().to_string(),
            "holds no run: give run folders (with settings.toml), folders of them, or a study's output",
        ));
    }
    Ok(units)
}

/// The folders in `dir`, by name.
fn subfolders(dir: &Path) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| entries.filter_map(Result::ok).map(|e| e.path()).filter(|p| p.is_dir()).collect())
        .unwrap_or_default();
    found.sort();
    found
}

/// The runs `dirs` as one group: each of the same experiment as the first (its seed aside).
fn group(name: String, dirs: &[PathBuf]) -> Result<Group, InputError> {
    let runs: Vec<Run> = dirs.iter().map(|d| read_run(d)).collect::<Result<_, _>>()?;
    let experiment = |s: &Settings| {
        let mut s = s.clone();
        (s.seed, s.name) = (0, String::new());
        s.to_toml()
    };
    if let Some(other) = runs.iter().find(|r| experiment(&r.settings) != experiment(&runs[0].settings)) {
        return Err(InputError::refused(
            other.dir.display().to_string(),
            format!(
                "is not a run of the same experiment as {} (their settings differ in more than the seed): give \
                 each experiment's runs as a folder of their own",
                runs[0].dir.display()
            ),
        ));
    }
    Ok(Group { name, runs })
}

fn read_run(dir: &Path) -> Result<Run, InputError> {
    let settings = run::settings_of(dir)?;
    let stats_path = dir.join(run::STATS_FILE);
    let stats = run::parse_stats(&crate::error::read_text(&stats_path)?, &stats_path.display().to_string())?;
    if stats.is_empty() {
        return Err(InputError::refused(stats_path.display().to_string(), "holds no generation yet"));
    }
    let record = run::RunRecord::load(&dir.join(run::RUN_FILE)).ok();
    let champion_score = record.and_then(|r| r.champion).map(|c| c.test_mean_fitness);
    Ok(Run { dir: dir.to_path_buf(), settings, stats, champion_score })
}

/// Each group named once: a name two groups share is told apart by each one's first run's parent.
fn named(mut groups: Vec<Group>) -> Vec<Group> {
    let names: Vec<String> = groups.iter().map(|g| g.name.clone()).collect();
    for g in &mut groups {
        if names.iter().filter(|n| **n == g.name).count() > 1 {
            let parent = g.runs[0].dir.parent().and_then(|p| p.parent()).and_then(Path::file_name);
            if let Some(p) = parent {
                g.name = format!("{}/{}", p.to_string_lossy(), g.name);
            }
        }
    }
    groups
}

/// The group's best run as a report picks it (the one whose final best did best over its run's
/// own test lives; the first of equals), its champion over the test lives.
fn test_champion(g: &Group, args: &CompareArgs, pool: &rayon::ThreadPool) -> anyhow::Result<Tested> {
    let score = |r: &Run| r.champion_score.unwrap_or(f64::MIN);
    let best = g.runs.iter().fold(&g.runs[0], |b, r| if score(r) > score(b) { r } else { b });
    let (mut settings, genome) = super::trial::run_best(&best.dir)?;
    // A test life is one life, in the run's own environment.
    settings.evaluation.environments.clear();
    let task = crate::task::build(settings)?;
    let key = task.home().key();
    let lives = pool.install(|| {
        (0..args.lives as usize)
            .into_par_iter()
            .map(|l| ga::evaluate(&*task, 0, &genome, &mut trial_rng(args.seed, key, l), 0).outcome)
            .collect()
    });
    Ok(Tested { run: best.dir.clone(), lives, terms: task.outcome_terms() })
}

/// A group's curves: per run, each generation's (x, best, average).
fn curves(g: &Group, against: Against) -> crate::figures::Group {
    let runs = g
        .runs
        .iter()
        .map(|r| {
            let per = r.settings.ga.population as f64;
            r.stats
                .iter()
                .map(|s| {
                    let x = match against {
                        Against::Generations => s.generation as f64,
                        Against::Evaluations => (s.generation + 1) as f64 * per,
                    };
                    (x, s.best, s.mean)
                })
                .collect()
        })
        .collect();
    crate::figures::Group { name: g.name.clone(), runs }
}

/// At the last generation every run of the group has: (generation, best mean, sd, average mean, sd).
fn last(g: &Group) -> (usize, f64, f64, f64, f64) {
    let at = g.runs.iter().map(|r| r.stats.len()).min().unwrap_or(1) - 1;
    let (b, bs) = mean_sd(&g.runs.iter().map(|r| r.stats[at].best).collect::<Vec<_>>());
    let (a, asd) = mean_sd(&g.runs.iter().map(|r| r.stats[at].mean).collect::<Vec<_>>());
    (g.runs[0].stats[at].generation, b, bs, a, asd)
}

/// The test lives' counts: (mean fitness, sd, killed, blocked, recharges).
fn counts(t: &Tested) -> (f64, f64, usize, usize, usize) {
    let (mean, sd) = mean_sd(&t.lives.iter().map(|o| o.fitness).collect::<Vec<_>>());
    let killed = t.lives.iter().filter(|o| o.kill.is_some_and(|k| k != KillCause::BatteryEmpty)).count();
    let blocked = t.lives.iter().map(|o| o.collisions).sum();
    let recharges = t.lives.iter().map(|o| o.charges).sum();
    (mean, sd, killed, blocked, recharges)
}

fn markdown(groups: &[Group], tested: &[Tested], args: &CompareArgs) -> String {
    let terms = OutcomeTerms::of_all(tested.iter().map(|t| t.terms));
    let mut s = format!(
        "# Comparison\n\nColumns: each group's runs, its best and average fitness at the last generation all its runs \
         have (mean ± sample sd over the runs, of several), and its champion (the best of its runs' final bests, its `best.json`) \
         tested over {} lives in its own environment from the poses `neurogen test --seed {}` draws, so that \
         champions of one environment are tested on the same lives: mean fitness ± sd over the lives, and what it \
         did in them.\n\n| group | runs | generation | best | average | tested: fitness ± sd |",
        args.lives, args.seed
    );
    let mut rule = String::from("|---|---|---|---|---|---|");
    for h in terms.counted(["killed", terms.blocked.words, "recharges"]) {
        let _ = write!(s, " {h} |");
        rule.push_str("---|");
    }
    let _ = writeln!(s, " champion's run |\n{rule}---|");
    for (g, t) in groups.iter().zip(tested) {
        let (generation, b, bs, a, asd) = last(g);
        let (mean, sd, killed, blocked, recharges) = counts(t);
        // One run has no spread over runs: its value alone.
        let over_runs = |v: f64, sd: f64| {
            if g.runs.len() > 1 { format!("{v:.3} ± {sd:.3}") } else { format!("{v:.3}") }
        };
        let _ = write!(
            s,
            "| {} | {} | {generation} | {} | {} | {mean:.3} ± {sd:.3} |",
            md_text(&g.name),
            g.runs.len(),
            over_runs(b, bs),
            over_runs(a, asd)
        );
        for cell in terms.counted([
            format!("{killed} of {}", t.lives.len()),
            blocked.to_string(),
            recharges.to_string(),
        ]) {
            let _ = write!(s, " {cell} |");
        }
        let _ = writeln!(s, " {} |", md_text(&t.run.display().to_string()));
    }
    let _ = writeln!(
        s,
        "\n![fitness side by side](compare-fitness.png)\n\nEach group's best (left) and population average \
         (right) fitness per {}, the mean over its runs with a band of ±1 sample sd.",
        match args.against {
            Against::Generations => "generation",
            Against::Evaluations => "individuals evaluated",
        }
    );
    s
}

fn csv(groups: &[Group], tested: &[Tested]) -> String {
    let mut s = String::from(
        "group,runs,generation,best_mean,best_sd,average_mean,average_sd,test_lives,test_mean_fitness,\
         test_sd_fitness,test_kills,test_blocked,test_recharges,champion_run\n",
    );
    for (g, t) in groups.iter().zip(tested) {
        let (generation, b, bs, a, asd) = last(g);
        let (mean, sd, killed, blocked, recharges) = counts(t);
        let quoted = |text: &str| format!("\"{}\"", text.replace('"', "\"\""));
        let _ = writeln!(
            s,
            "{},{},{generation},{b},{bs},{a},{asd},{},{mean},{sd},{killed},{blocked},{recharges},{}",
            quoted(&g.name),
            g.runs.len(),
            t.lives.len(),
            quoted(&t.run.display().to_string())
        );
    }
    s
}
