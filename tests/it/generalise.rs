//! Several lives and several environments per individual (`[evaluation]`): a combined fitness is
//! the combination of lives that can each be relived alone, whatever the thread count.

use std::path::Path;

use crate::common::rrd::Rrd;
use crate::common::{neurogen, temp_dir};

fn evolve(dir: &Path, config: &str, threads: &str) -> String {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("evaluation.toml"), config).unwrap();
    let o = neurogen()
        .args(["evolve", "--env", "env2", "--generations", "4", "--population", "20", "--seed", "5"])
        .args(["--no-recording", "--threads", threads, "--config"])
        .arg(dir.join("evaluation.toml"))
        .arg("--out")
        .arg(dir.join("run"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(dir.join("run/population.csv")).unwrap()
}

/// The fitness of each of the last generation's `ranks` in population.csv.
fn fitness_of(population: &str, generation: &str, rank: &str) -> f64 {
    let header: Vec<&str> = population.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let row = population
        .lines()
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|r| r[col("generation")] == generation && r[col("rank")] == rank)
        .unwrap();
    row[col("fitness")].parse().unwrap()
}

/// Life `k` of the best of generation 4, relived: its fitness, exactly (the recording's last
/// cumulative value).
fn life_fitness(dir: &Path, k: usize) -> f64 {
    let rrd = dir.join(format!("life{k}.rrd"));
    let o = neurogen()
        .args(["replay", "--run"])
        .arg(dir.join("run"))
        .args(["--life", &k.to_string(), "--save"])
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(said.contains(&format!(" life {k} of 4 in ")), "which life of how many: {said}");
    Rrd::read(&rrd).scalars("/replay/fitness/cumulative", "step").last().unwrap().1
}

#[test]
fn n_lives_in_several_environments_score_their_combination_whatever_the_threads() {
    let dir = temp_dir("generalise-mean");
    let config = "[evaluation]\nlives = 2\nenvironments = [\"env3\"]\n";
    let population = evolve(&dir.join("two"), config, "2");
    assert_eq!(population, evolve(&dir.join("one"), config, "1"), "the same bytes on 1 and 2 threads");
    let lives: Vec<f64> = (0..4).map(|k| life_fitness(&dir.join("two"), k)).collect();
    let mean = lives.iter().sum::<f64>() / 4.0;
    let recorded = fitness_of(&population, "4", "0");
    assert!((mean - recorded).abs() < 1e-12, "mean of {lives:?} = {mean}, population.csv says {recorded}");
    assert!(lives.windows(2).any(|w| w[0] != w[1]), "the lives differ: {lives:?}");

    // The worst life instead of the mean: a different ranking of the same lives.
    let min = evolve(&dir.join("min"), &format!("{config}combine = \"min\"\n"), "2");
    let worst: Vec<f64> = (0..4).map(|k| life_fitness(&dir.join("min"), k)).collect();
    let least = worst.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(fitness_of(&min, "4", "0"), least, "the best's fitness is its worst life's");

    // `test --as-evaluated` tests the run's best where its run trained: env2 and env3.
    let o = neurogen()
        .args(["test", "--run"])
        .arg(dir.join("two/run"))
        .args(["--as-evaluated", "--lives", "3", "--out"])
        .arg(dir.join("tested"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("tested/test.csv")).unwrap();
    for env in ["env2", "env3"] {
        assert!(csv.lines().any(|l| l.contains(&format!(",{env},"))), "{env} in {csv}");
    }
    assert_eq!(csv.lines().count(), 3, "a header and two environments: {csv}");

    // A run whose settings.toml was edited no longer lives the lives population.csv scored:
    // `--life` refuses it rather than relive lives the run never lived.
    let edited = dir.join("edited");
    std::fs::create_dir_all(&edited).unwrap();
    for f in ["settings.toml", "population.csv", "stats.csv", "best.json", "run.json"] {
        if dir.join("two/run").join(f).exists() {
            std::fs::copy(dir.join("two/run").join(f), edited.join(f)).unwrap();
        }
    }
    let settings = std::fs::read_to_string(edited.join("settings.toml")).unwrap();
    std::fs::write(edited.join("settings.toml"), settings.replace("lives = 2", "lives = 3")).unwrap();
    let o = neurogen().args(["replay", "--run"]).arg(&edited).args(["--life", "5"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("were its settings edited?"));

    // A life the evaluation does not have is refused, naming the flag and the range.
    let o =
        neurogen().args(["replay", "--run"]).arg(dir.join("two/run")).args(["--life", "4"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--life") && err.contains("0 to 3"), "{err}");
}

#[test]
fn one_life_in_one_environment_is_the_papers_evaluation() {
    let dir = temp_dir("generalise-one");
    let explicit =
        evolve(&dir.join("explicit"), "[evaluation]\nlives = 1\nenvironments = []\ncombine = \"min\"\n", "2");
    let default = evolve(&dir.join("default"), "", "2");
    assert_eq!(explicit, default, "one life, however it is combined, is the paper's single life");
}

#[test]
fn a_study_tests_every_runs_best_in_environments_it_never_trained_in() {
    let dir = temp_dir("generalise-study");
    let study = |test_environments: &str| {
        format!(
            "seed = 3\nreplications = 2\ntest_lives = 5\ntest_environments = {test_environments}\n\
             report_generations = [0, 3]\n[settings]\nenvironment = \"env2\"\n\
             ga = {{ population = 12, generations = 3, final_candidates = 3, final_test_lives = 2 }}\n\
             [[experiments]]\nname = \"one\"\n[[experiments]]\nname = \"two\"\n\
             settings = {{ evaluation = {{ lives = 2 }} }}\n"
        )
    };
    std::fs::write(dir.join("study.toml"), study("[\"env3\", \"env4\"]")).unwrap();
    let o = neurogen()
        .args(["reproduce", "--config"])
        .arg(dir.join("study.toml"))
        .arg("--out")
        .arg(dir.join("out"))
        .arg("--recordings")
        .arg(dir.join("rec"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(dir.join("out/report.md")).unwrap();
    let section = md.split("## Transfer to environments").nth(1).expect("a transfer section");
    assert!(
        section
            .contains("| env3 (± sd over runs) | killed in env3 | env4 (± sd over runs) | killed in env4 |"),
        "{section}"
    );
    for name in ["one", "two"] {
        let row =
            section.lines().find(|l| l.starts_with(&format!("| {name} |"))).expect("a row per experiment");
        // Two runs' bests, five lives each, in each unseen environment.
        assert_eq!(row.matches(" of 10").count(), 2, "{row}");
    }
    let csv = std::fs::read_to_string(dir.join("out/report.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.contains(",test_mean_fitness,test_sd_fitness,"), "{csv}");
    assert!(header.ends_with(",env4_lives,env4_killed,wall_secs"), "the transfer's numbers too: {header}");
    let columns = header.split(',').count();
    assert!(
        csv.lines().skip(1).all(|l| l.split(',').count() == columns),
        "every row has every column: {csv}"
    );
    // Two experiments' run_1 side by side in `test`: each labelled by its experiment too.
    let o = neurogen()
        .args(["test", "--run"])
        .arg(dir.join("out/one/run_1"))
        .arg("--run")
        .arg(dir.join("out/two/run_1"))
        .args(["--env", "env3", "--lives", "2", "--out"])
        .arg(dir.join("side"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let side = std::fs::read_to_string(dir.join("side/test.csv")).unwrap();
    assert!(side.contains("\none-run_1,") && side.contains("\ntwo-run_1,"), "{side}");

    // Refused before anything runs, naming where: an environment that is not there, one an
    // experiment trains in (the table is of unseen ones), one named twice, one the modular mode
    // cannot live in.
    let modular =
        study("[\"env3\"]").replace("environment = \"env2\"", "environment = \"env1\"\nmode = \"modular\"");
    for (file, why) in [
        (study("[\"env9\"]"), "test_environments[0]"),
        (study("[\"env2\"]"), "experiment `one` trains there"),
        (study("[\"env3\", \"env3\"]"), "test_environments[1]"),
        (modular, "a [lamp]"),
    ] {
        std::fs::write(dir.join("bad.toml"), &file).unwrap();
        let o = neurogen()
            .args(["reproduce", "--config"])
            .arg(dir.join("bad.toml"))
            .arg("--out")
            .arg(dir.join("bad-out"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(why) && err.contains("bad.toml"), "{why}: {err}");
        assert!(!dir.join("bad-out").exists(), "{why}: nothing written");
    }
}

#[test]
fn the_recording_shows_every_life_of_the_final_best() {
    let dir = temp_dir("generalise-recording");
    std::fs::write(dir.join("e.toml"), "[evaluation]\nlives = 2\nenvironments = [\"env3\"]\n").unwrap();
    let rrd_path = dir.join("run.rrd");
    let o = neurogen()
        .args(["evolve", "--env", "env2", "--generations", "3", "--population", "12", "--config"])
        .arg(dir.join("e.toml"))
        .arg("--out")
        .arg(dir.join("run"))
        .arg("--save")
        .arg(&rrd_path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rrd = Rrd::read(&rrd_path);
    let paths = rrd.entity_paths();
    // The first life is "after"; the other three beside it, the last two in env3's own world.
    for k in 1..4 {
        assert!(paths.contains(&format!("/after_life_{k:02}/robot")), "life {k}");
    }
    assert!(!paths.contains("/after_life_04/robot"), "four lives, no more");
    assert!(paths.iter().any(|p| p.starts_with("/training_1/world")), "env3's world");
    let events = rrd.texts("/events", "generation");
    let combined =
        events.iter().find(|(_, t)| t.contains("evaluated over 4 lives")).expect("the lives' event");
    // "...: a, b, c, d; combined (mean): x": the combined fitness is the mean of the lives beside it.
    let (lives, mean) =
        combined.1.split_once(" lives: ").unwrap().1.split_once("; combined (mean): ").unwrap();
    let lives: Vec<f64> = lives.split(", ").map(|v| v.parse().unwrap()).collect();
    assert_eq!(lives.len(), 4);
    let mean: f64 = mean.trim().parse().unwrap();
    assert!((lives.iter().sum::<f64>() / 4.0 - mean).abs() < 1e-3, "{}", combined.1);
}
