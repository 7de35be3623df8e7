//! Reports a reader can take at their word: the same champion scores the same wherever it is
//! tested, the paper's claims are checked, figures cover their data, every cell is keyed.

use std::path::{Path, PathBuf};

use crate::common::{column, neurogen, refused, run_ok, temp_dir};

fn study(dir: &Path, file: &str, experiments: &[(&str, &str)]) -> PathBuf {
    let mut text = String::from("seed = 3\nreplications = 1\ntest_lives = 30\nreport_generations = [0, 4]\n");
    for (name, env) in experiments {
        text.push_str(&format!(
            "[[experiments]]\nname = \"{name}\"\nsettings = {{ environment = \"{env}\" }}\n"
        ));
    }
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path
}

fn reproduce(config: &Path, out: &Path) -> String {
    run_ok(
        neurogen()
            .args(["reproduce", "--generations", "4", "--population", "12", "--config"])
            .arg(config)
            .arg("--out")
            .arg(out),
    );
    std::fs::read_to_string(out.join("report.csv")).unwrap()
}

/// A champion's test lives depend on its experiment (where its lives happen, the seed), never on
/// where it stands in the study file, and they are `neurogen test`'s: the same score in each.
#[test]
fn a_champion_scores_the_same_wherever_it_stands_and_in_test() {
    let dir = temp_dir("honest-poses");
    let first = study(&dir, "first.toml", &[("a", "env2"), ("b", "env3")]);
    let second = study(&dir, "second.toml", &[("b", "env3"), ("a", "env2")]);
    let (one, two) = (reproduce(&first, &dir.join("one")), reproduce(&second, &dir.join("two")));
    let score = |csv: &str, name: &str| {
        let row = column(csv, "experiment").iter().position(|n| n == name).unwrap();
        column(csv, "test_mean_fitness")[row].clone()
    };
    for name in ["a", "b"] {
        assert_eq!(score(&one, name), score(&two, name), "experiment {name} in either place");
    }
    // `neurogen test` of the champion's run, with the study's seed and lives, says the same.
    let run = dir.join("one/b/run_1");
    run_ok(
        neurogen()
            .args(["test", "--lives", "30", "--seed", "3", "--out"])
            .arg(dir.join("t"))
            .arg("--run")
            .arg(&run),
    );
    let tested = std::fs::read_to_string(dir.join("t/test.csv")).unwrap();
    let mean: f64 = column(&tested, "fitness_mean")[0].parse().unwrap();
    let reported: f64 = score(&one, "b").parse().unwrap();
    assert!((mean - reported).abs() < 1e-9, "test {mean} against the report's {reported}");
}

/// The built-in study's report opens with the paper's claims, each checked against the runs: the
/// verdicts follow what was measured, the counts are those of the champion's own test lives (as
/// `neurogen test` lives them), and a claim whose experiment is not in the report is not checked.
#[test]
fn the_report_checks_the_papers_claims() {
    let dir = temp_dir("honest-claims");
    let out = dir.join("out");
    run_ok(
        neurogen()
            .args(["reproduce", "--experiments", "set1-env3,set2-env1-modular", "--replications", "2"])
            .args(["--generations", "10", "--population", "20", "--out"])
            .arg(&out),
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let section = md.split("## The claims, checked").nth(1).expect("a claims section");
    let section = section.split("\n\n").nth(2).unwrap();
    // A claim a line (`- verdict: “words” (where)`), what was measured under it.
    let claims: Vec<Vec<&str>> = section.split("\n- ").map(|c| c.lines().collect()).collect();
    assert_eq!(claims.len(), 4, "{section}");
    assert!(
        md.find("## The claims, checked").unwrap() < md.find("| experiment | runs |").unwrap(),
        "claims first"
    );
    let verdict = |claim: &[&str]| claim[0].trim_start_matches("- ").split(": ").next().unwrap().to_string();
    for claim in &claims {
        assert!(
            ["**holds**", "**partly**", "**does not hold**"].contains(&verdict(claim).as_str()),
            "a verdict for {claim:?}"
        );
        assert!(
            claim.len() >= 2 && claim[1..].iter().all(|l| l.starts_with("  - ")),
            "measures under {claim:?}"
        );
    }
    // Set 2's recharges: the report's count of lives recharging twice or more is test's.
    let recharges = claims.iter().find(|c| c[0].contains("recharging area")).unwrap();
    let csv = std::fs::read_to_string(out.join("report.csv")).unwrap();
    let row = column(&csv, "experiment").iter().position(|n| n == "set2-env1-modular").unwrap();
    let best_run = &column(&csv, "best_run")[row];
    let run = out.join("set2-env1-modular").join(format!("run_{best_run}"));
    run_ok(
        neurogen()
            .args(["test", "--lives", "200", "--seed", "1", "--out"])
            .arg(dir.join("t"))
            .arg("--run")
            .arg(&run),
    );
    let lives = std::fs::read_to_string(dir.join("t/lives.csv")).unwrap();
    let twice = column(&lives, "recharges").iter().filter(|c| c.parse::<usize>().unwrap() >= 2).count();
    assert!(recharges[1].contains(&format!("; {twice} of 200 lives (")), "{twice} in {recharges:?}");
    let share = twice as f64 / 200.0;
    let expected = if share >= 0.5 {
        "**holds**"
    } else if twice > 0 {
        "**partly**"
    } else {
        "**does not hold**"
    };
    assert_eq!(verdict(recharges), expected);
    // The passage is measured on set1-env3's champion.
    let passage = claims.iter().find(|c| c[0].contains("Env3")).unwrap();
    assert!(
        passage[1].contains("set1-env3: ") && passage[1].contains("of its champion's 200 test lives"),
        "{passage:?}"
    );

    // Without set1-env3 in the report, its claim is listed, not checked.
    let only = dir.join("only");
    run_ok(
        neurogen()
            .args(["reproduce", "--experiments", "set1-env1", "--replications", "1", "--generations", "3"])
            .args(["--population", "10", "--out"])
            .arg(&only),
    );
    let md = std::fs::read_to_string(only.join("report.md")).unwrap();
    assert!(
        md.contains("- not checked: “Environment 3") && md.contains("  - set1-env3 is not in this report"),
        "{md}"
    );
}

/// A claim about an experiment the study does not have is refused before anything runs.
#[test]
fn a_claim_names_an_experiment_of_its_study() {
    let dir = temp_dir("honest-bad-claim");
    let path = study(&dir, "claims.toml", &[("a", "env2")]);
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str("[[claims]]\ncheck = \"passage\"\nexperiment = \"b\"\npaper = \"it passes\"\nsource = \"p. 1\"\nlives_share = 0.5\n");
    std::fs::write(&path, text).unwrap();
    let err =
        refused(neurogen().args(["reproduce", "--config"]).arg(&path).arg("--out").arg(dir.join("out")));
    assert!(err.contains("claims[0]") && err.contains("not `b`"), "{err}");
    assert!(!dir.join("out").exists(), "nothing written");
}

/// The numbers an SVG figure writes as text (its axes' tick labels among them).
fn numbers_in(svg: &str) -> Vec<f64> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| t.split('>').nth(1)?.split('<').next()?.trim().parse().ok())
        .collect()
}

/// The comparison's axes cover their data: the maze's fitness is negative, and every run's final
/// best and average lie within the ticks of their panel.
#[test]
fn the_comparison_axis_covers_negative_fitness() {
    let dir = temp_dir("honest-axis");
    let path = dir.join("maze.toml");
    std::fs::write(
        &path,
        "seed = 2\nreplications = 2\ntest_lives = 2\nreport_generations = [0, 3]\n\
         [[experiments]]\nname = \"m1\"\nsettings = { task = \"maze\" }\n\
         [[experiments]]\nname = \"m2\"\nsettings = { task = \"maze\", ga = { mutation_probability = 0.2 } }\n",
    )
    .unwrap();
    let out = dir.join("out");
    run_ok(
        neurogen()
            .args(["reproduce", "--generations", "3", "--population", "12", "--config"])
            .arg(&path)
            .arg("--out")
            .arg(&out),
    );
    let mut finals = Vec::new();
    for run in ["m1/run_1", "m1/run_2", "m2/run_1", "m2/run_2"] {
        let stats = std::fs::read_to_string(out.join(run).join("stats.csv")).unwrap();
        for col in ["best", "mean"] {
            finals.push(column(&stats, col).last().unwrap().parse::<f64>().unwrap());
        }
    }
    assert!(
        finals.iter().all(|f| *f <= 0.0) && finals.iter().any(|f| *f < -0.01),
        "the maze's fitness is negative: {finals:?}"
    );
    let svg = std::fs::read_to_string(out.join("figures/comparison.svg")).unwrap();
    let ticks = numbers_in(&svg);
    let (lo, hi) = finals.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    let (tick_lo, tick_hi) =
        ticks.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    assert!(tick_lo <= lo && hi <= tick_hi, "ticks {ticks:?} around {finals:?}");
}

/// A grid study keys every cell to what it sets: the report says which settings each `gNN`
/// stands for, and each figure names them beside the unit.
#[test]
fn a_grid_cell_is_keyed_to_its_settings_in_the_report_and_figures() {
    let dir = temp_dir("honest-grid");
    let path = dir.join("grid.toml");
    std::fs::write(
        &path,
        "seed = 1\nreplications = 1\ntest_lives = 2\nreport_generations = [0, 2]\n\
         [grid]\n\"ga.mutation\" = [\"reset\", \"creep\"]\n\
         [[experiments]]\nname = \"a\"\nsettings = { environment = \"env2\" }\n",
    )
    .unwrap();
    let out = dir.join("out");
    run_ok(
        neurogen()
            .args(["reproduce", "--generations", "2", "--population", "10", "--config"])
            .arg(&path)
            .arg("--out")
            .arg(&out),
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("`g01`: ga.mutation = reset; `g02`: ga.mutation = creep."), "{md}");
    let comparison = std::fs::read_to_string(out.join("figures/comparison.svg")).unwrap();
    assert!(comparison.contains("mutation = reset") && comparison.contains("mutation = creep"), "rows keyed");
    for (cell, words) in [("g01", "reset"), ("g02", "creep")] {
        for part in ["b-before", "c-after"] {
            let svg = std::fs::read_to_string(out.join(format!("figures/a-{cell}-{part}.svg"))).unwrap();
            assert!(svg.contains(&format!("a-{cell} (mutation = {words})")), "{cell} {part}'s title");
        }
    }
}

/// Off a terminal (a cluster's log, this pipe), a study says a line as each run ends, in order,
/// before the report: a log shows life while the study runs.
#[test]
fn off_a_terminal_each_finished_run_says_a_line() {
    let dir = temp_dir("honest-progress");
    let o = neurogen()
        .args(["reproduce", "--experiments", "set1-env1,set1-env2", "--replications", "2"])
        .args(["--generations", "3", "--population", "10", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    let done: Vec<&str> = err.lines().filter(|l| l.contains(": done in ")).collect();
    let names: Vec<&str> = done.iter().map(|l| l.split(": done in ").next().unwrap()).collect();
    assert_eq!(
        names,
        ["set1-env1 run 1 of 2", "set1-env1 run 2 of 2", "set1-env2 run 1 of 2", "set1-env2 run 2 of 2"],
        "{err}"
    );
    assert!(done.iter().all(|l| l.contains("at generation 3")), "{err}");
    let report = err.find("reproduction in").unwrap();
    assert!(err.rfind(": done in ").unwrap() < report, "each line before the study's end: {err}");
}

/// Every flag of every command says what it does in `-h` (not only its possible values).
#[test]
fn every_flag_has_a_help_text() {
    let top = run_ok(neurogen().arg("-h"));
    let commands: Vec<&str> = top
        .split("Commands:")
        .nth(1)
        .unwrap()
        .split("Options:")
        .next()
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(commands.contains(&"evolve") && commands.len() >= 8, "{commands:?}");
    let mut bare = Vec::new();
    for command in commands {
        let help = run_ok(neurogen().args([command, "-h"]));
        for line in help.lines().map(str::trim_start).filter(|l| l.starts_with("--") || l.starts_with('-')) {
            // `--flag <VALUE>   What it does`: the text after two spaces or more.
            let text = line.split("  ").skip(1).map(str::trim).find(|t| !t.is_empty()).unwrap_or("");
            if text.is_empty() || text.starts_with("[possible values") {
                bare.push(format!("{command}: {line}"));
            }
        }
    }
    assert!(bare.is_empty(), "flags without a help text: {bare:#?}");
}

/// Every file of `assets/experiments` reads as what it is: a study (`[[experiments]]`) lists its
/// runs, a settings file runs an experiment (tiny here). `default.toml` is neither: it is the layer
/// under every other, with every task's sections.
#[test]
fn every_built_in_experiment_file_reads() {
    let dir = temp_dir("honest-assets");
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/experiments");
    let mut files: Vec<_> = std::fs::read_dir(&assets).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    for file in files.into_iter().filter(|f| !f.ends_with("default.toml")) {
        let text = std::fs::read_to_string(&file).unwrap();
        if text.contains("[[experiments]]") {
            run_ok(neurogen().args(["reproduce", "--list", "--config"]).arg(&file));
        } else {
            let out = dir.join(file.file_stem().unwrap());
            run_ok(
                neurogen()
                    .args(["evolve", "--generations", "1", "--population", "4", "--no-recording", "--config"])
                    .arg(&file)
                    .arg("--out")
                    .arg(&out),
            );
        }
    }
}

/// The report of `experiment` of assets/experiments/qd.toml, reduced to `generations` and
/// `replications`, in a folder of the test's own (`name`): its output folder.
fn qd_report(name: &str, experiment: &str, generations: usize, replications: usize) -> PathBuf {
    let out = temp_dir(name).join("out");
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/experiments/qd.toml");
    run_ok(
        neurogen()
            .args(["reproduce", "--experiments", experiment])
            .arg("--generations")
            .arg(generations.to_string())
            .arg("--replications")
            .arg(replications.to_string())
            .arg("--config")
            .arg(&config)
            .arg("--out")
            .arg(&out),
    );
    out
}

/// A quality-diversity report names batch and archive apart, draws the archive's measures over
/// the generations, and says why a champion tests far below its score in evolution.
#[test]
fn a_qd_report_explains_its_numbers() {
    let out = qd_report("honest-qd", "me-env2-position", 30, 2);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("of the generation's batch of children, not of the archive"), "{md}");
    assert!(md.contains("| archive: max fitness | archive: mean fitness |"), "{md}");
    assert!(md.contains("figures/me-env2-position-e-measures.png"), "{md}");
    // (f): where the elites went, each path labelled with its cell and fitness.
    assert!(md.contains("figures/me-env2-position-f-elites.png"), "{md}");
    let elites = std::fs::read_to_string(out.join("figures/me-env2-position-f-elites.svg")).unwrap();
    let labels = elites.lines().filter(|l| l.trim_start().starts_with("cell ")).count();
    assert!(
        labels >= 2 && elites.contains("(f) elites&apos; paths"),
        "(f) draws the elites: {labels} labels"
    );
    let svg = std::fs::read_to_string(out.join("figures/me-env2-position-e-measures.svg")).unwrap();
    for axis in ["QD-score", "coverage (share of cells)", "max fitness of the archive", "generation"] {
        assert!(svg.contains(axis), "(e) names its axis {axis}");
    }
    let csv = std::fs::read_to_string(out.join("report.csv")).unwrap();
    let tested: f64 = column(&csv, "test_mean_fitness")[0].parse().unwrap();
    let best: f64 = column(&csv, "best_mean_g30")[0].parse().unwrap();
    let said = md.contains("Its champion scores") && md.contains("`[evaluation] lives = 1`");
    assert_eq!(said, best - tested >= 0.25 * best, "tested {tested} against {best}: {md}");
}

/// On the maze, where the best of a MAP-Elites archive stands still (Kheperax's fitness only costs
/// motion), the report draws no (b) and (c), two identical dots, and says why; (f) is there.
#[test]
fn a_maze_qd_report_draws_no_dots_for_paths() {
    let out = qd_report("honest-maze-qd", "me-maze-position", 10, 1);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("both stay within a body's radius of their start"), "{md}");
    assert!(!md.contains("me-maze-position-b-before") && !md.contains("me-maze-position-c-after"), "{md}");
    for part in ["b-before", "c-after"] {
        assert!(!out.join(format!("figures/me-maze-position-{part}.png")).exists(), "{part} was drawn");
    }
    assert!(out.join("figures/me-maze-position-f-elites.png").is_file());
}

/// `evolve` leaves a figure of its run's fitness in the run's folder, and the run's page shows it.
#[test]
fn an_evolve_run_has_its_fitness_figure_and_its_page_shows_it() {
    let dir = temp_dir("honest-evolve-figure");
    let run = dir.join("run");
    run_ok(
        neurogen()
            .args(["evolve", "--env", "env2", "--generations", "5", "--population", "10", "--name", "fig"])
            .arg("--save")
            .arg(dir.join("fig.rrd"))
            .arg("--out")
            .arg(&run),
    );
    let svg = std::fs::read_to_string(run.join("fitness.svg")).unwrap();
    assert!(
        svg.contains("fig: fitness per generation") && svg.contains("generation"),
        "the figure's title and axis"
    );
    assert!(svg.matches("<polyline").count() >= 2, "the best and the average");
    assert!(run.join("fitness.png").is_file());
    std::fs::copy(dir.join("fig.rrd"), run.join("fig.rrd")).unwrap();
    run_ok(neurogen().arg("share").arg(&run).arg("--out").arg(dir.join("site")));
    let page = std::fs::read_to_string(dir.join("site/index.html")).unwrap();
    assert!(page.contains("<img src=\"fitness.png\" alt=\"fitness per generation\""), "{page}");
    assert_eq!(
        std::fs::read(dir.join("site/fitness.png")).unwrap(),
        std::fs::read(run.join("fitness.png")).unwrap()
    );
}

/// `compare` draws runs and studies side by side without a study file, and tests their champions
/// on `neurogen test`'s lives: a study's units, compared with its seed and lives, score as its report.
#[test]
fn compare_puts_runs_and_studies_side_by_side() {
    let dir = temp_dir("honest-compare");
    let study = dir.join("study");
    run_ok(
        neurogen()
            .args(["reproduce", "--experiments", "set1-env1,set1-env2", "--replications", "2", "--seed", "4"])
            .args(["--generations", "6", "--population", "10", "--out"])
            .arg(&study),
    );
    let one = dir.join("one");
    run_ok(
        neurogen()
            .args([
                "evolve",
                "--env",
                "env3",
                "--generations",
                "4",
                "--population",
                "10",
                "--no-recording",
                "--out",
            ])
            .arg(&one),
    );
    let out = dir.join("cmp");
    run_ok(
        neurogen()
            .args(["compare", "--lives", "200", "--seed", "4", "--against", "evaluations", "--out"])
            .arg(&out)
            .arg(&study)
            .arg(&one),
    );
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    assert_eq!(column(&csv, "group"), ["\"set1-env1\"", "\"set1-env2\"", "\"one\""]);
    assert_eq!(column(&csv, "runs"), ["2", "2", "1"]);
    let report = std::fs::read_to_string(study.join("report.csv")).unwrap();
    for row in 0..2 {
        let ours: f64 = column(&csv, "test_mean_fitness")[row].parse().unwrap();
        let reported: f64 = column(&report, "test_mean_fitness")[row].parse().unwrap();
        assert!((ours - reported).abs() < 1e-12, "row {row}: {ours} against the report's {reported}");
    }
    let svg = std::fs::read_to_string(out.join("compare-fitness.svg")).unwrap();
    for label in
        ["set1-env1 (mean of 2 runs, band ±1 sd)", "one (1 run)", "individuals evaluated", "best fitness"]
    {
        assert!(svg.contains(label), "the figure names {label}");
    }
    assert!(
        std::fs::read_to_string(out.join("compare.md"))
            .unwrap()
            .contains("![fitness side by side](compare-fitness.png)")
    );

    // A folder without runs, and runs of two experiments as one group, are refused.
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let err = refused(neurogen().args(["compare", "--out"]).arg(dir.join("x")).arg(&empty));
    assert!(err.contains("holds no run"), "{err}");
    let mixed = dir.join("mixed");
    for (name, from) in [("a", study.join("set1-env1/run_1")), ("b", study.join("set1-env2/run_1"))] {
        let to = mixed.join(name);
        std::fs::create_dir_all(&to).unwrap();
        for f in std::fs::read_dir(&from).unwrap() {
            let f = f.unwrap();
            if f.path().is_file() {
                std::fs::copy(f.path(), to.join(f.file_name())).unwrap();
            }
        }
    }
    let err = refused(neurogen().args(["compare", "--out"]).arg(dir.join("y")).arg(&mixed));
    assert!(err.contains("not a run of the same experiment"), "{err}");
    assert!(!dir.join("x").exists() && !dir.join("y").exists(), "nothing written");
}
