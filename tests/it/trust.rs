//! Results that are never silently wrong, through the binary, class by class: one writer per
//! folder; a resumed run is the run it claims to be; a stopped run leaves what it promises; a
//! report only from finished, whole runs; a study checked whole before any run; outputs checked
//! before the work and written whole; settings that validate, run; names that never collide;
//! errors that blame the right place.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::common::{neurogen, temp_dir};

/// The output of a command, killed (and the test failed) if it runs past `secs`: a hang is a
/// failure, not a stuck test.
fn within(mut cmd: Command, secs: u64) -> Output {
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let deadline = Instant::now() + Duration::from_secs(secs);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("{cmd:?} ran past {secs} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts exit code 2, a message with every one of `expect`, and no panic.
fn refused(o: &Output, expect: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "exit code 2 expected: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for e in expect {
        assert!(err.contains(e), "the message lacks `{e}`: {err}");
    }
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", stderr(o));
}

/// An `evolve` long enough to be caught running (well over a second), into `out`.
fn long_evolve(out: &Path) -> Command {
    let mut c = neurogen();
    c.args(["evolve", "--env", "env3", "--generations", "3000", "--population", "60", "--no-recording"])
        .args(["--threads", "1", "--out"])
        .arg(out);
    c
}

/// Waits until `dir`'s checkpoint is at generation `at` or later.
fn wait_for_checkpoint(dir: &Path, at: u64, child: &mut Child) {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let next = std::fs::read_to_string(dir.join("checkpoint.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["next_generation"].as_u64());
        if next.is_some_and(|n| n >= at) {
            return;
        }
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it was caught running");
        assert!(Instant::now() < deadline, "no checkpoint at generation {at}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[cfg(unix)]
fn signal(child: &Child, name: &str) {
    let status = Command::new("kill").args([&format!("-{name}"), &child.id().to_string()]).status().unwrap();
    assert!(status.success());
}

/// A quick study: two experiments, two replications, runs of a few generations.
const STUDY: &str = r#"
seed = 5
replications = 2
test_lives = 3
report_generations = [0, 3]

[settings]
ga = { population = 12, generations = 3, final_candidates = 3, final_test_lives = 2 }

[[experiments]]
name = "a"
settings = { environment = "env2" }

[[experiments]]
name = "b"
settings = { environment = "env3" }
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, text).unwrap();
    path
}

fn reproduce(config: &Path) -> Command {
    let mut c = neurogen();
    c.args(["reproduce", "--threads", "1", "--config"]).arg(config);
    c
}

#[cfg(unix)]
#[test]
fn a_folder_has_one_writer_and_a_second_is_refused_naming_the_first() {
    let dir = temp_dir("trust-lock");
    let out = dir.join("run");
    let mut first = long_evolve(&out).stderr(Stdio::null()).spawn().unwrap();
    wait_for_checkpoint(&out, 2, &mut first);
    // Another evolve into the same folder: refused at once, naming the process that holds it.
    let o = within(long_evolve(&out), 20);
    refused(&o, &["in use", &format!("pid {}", first.id()), "neurogen evolve"]);
    // A resume of it, while it runs, too.
    let mut resume = neurogen();
    resume.args(["evolve", "--no-recording", "--resume"]).arg(&out);
    refused(&within(resume, 20), &["in use", &format!("pid {}", first.id())]);
    first.kill().unwrap();
    first.wait().unwrap();

    // The same shard started twice, and a plain reproduce over a running share.
    let study = write(&dir, "study.toml", &STUDY.replace("generations = 3,", "generations = 3000,"));
    let share = dir.join("share");
    let mut shard = reproduce(&study);
    shard.args(["--run-index", "0", "--out"]).arg(&share);
    let mut running = shard.stderr(Stdio::null()).spawn().unwrap();
    wait_for_checkpoint(&share.join("a/run_1"), 2, &mut running);
    let mut again = reproduce(&study);
    again.args(["--run-index", "0", "--out"]).arg(&share);
    refused(&within(again, 20), &["in use", "a/run_1", &format!("pid {}", running.id())]);
    let mut all = reproduce(&study);
    all.arg("--out").arg(&share);
    refused(&within(all, 20), &["in use", &format!("pid {}", running.id())]);
    running.kill().unwrap();
    running.wait().unwrap();
    // Once the holder is gone (killed outright) the folder is free again: the share goes on from
    // its checkpoint.
    let mut after = reproduce(&study);
    after.args(["--run-index", "0", "--out"]).arg(&share);
    let c = after.stderr(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    signal(&c, "TERM");
    let o = c.wait_with_output().unwrap();
    assert!(stderr(&o).contains("resuming at generation"), "{}", stderr(&o));
}

/// A run stopped with SIGTERM (a scheduler's time limit) after its checkpoint passed `at`.
#[cfg(unix)]
fn stopped_run(out: &Path, at: u64) -> Output {
    let mut child = long_evolve(out).stderr(Stdio::piped()).spawn().unwrap();
    wait_for_checkpoint(out, at, &mut child);
    signal(&child, "TERM");
    child.wait_with_output().unwrap()
}

#[cfg(unix)]
#[test]
fn a_stopped_run_leaves_what_it_promises_and_replay_names_the_real_cause() {
    let dir = temp_dir("trust-stopped");
    let out = dir.join("run");
    let o = stopped_run(&out, 5);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    // Every promised output, population.csv included, whole for the generations done.
    let stats = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    let last: usize = stats.lines().last().unwrap().split(',').next().unwrap().parse().unwrap();
    let population =
        std::fs::read_to_string(out.join("population.csv")).expect("population.csv after a stop");
    let rows = population.lines().skip(1).filter(|l| l.split(',').next() == Some(&last.to_string())).count();
    assert_eq!(rows, 60, "the last generation done ({last}) whole in population.csv");
    assert_eq!(population.lines().count(), 1 + 60 * (last + 1), "every generation done, and nothing more");
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(record["completed"], false);

    // A generation it did not reach: the real cause, and what to run.
    let mut replay = neurogen();
    replay.args(["replay", "--save"]).arg(dir.join("r.rrd")).arg("--run").arg(&out);
    replay.args(["--generation", &(last + 5).to_string()]);
    refused(&within(replay, 30), &["stopped after generation", "--resume"]);
    let mut beyond = neurogen();
    beyond.args(["replay", "--save"]).arg(dir.join("r.rrd")).arg("--run").arg(&out);
    beyond.args(["--generation", "5000"]);
    refused(&within(beyond, 30), &["--generation", "0 to 3000", "5000"]);
    // A generation it reached replays.
    let mut reached = neurogen();
    reached.args(["replay", "--save"]).arg(dir.join("r.rrd")).arg("--run").arg(&out);
    reached.args(["--generation", &last.to_string(), "--rank", "3"]);
    ok(&within(reached, 30));
}

/// A whole reproduction stopped by SIGTERM writes no report and no recording of the stopped
/// experiment; the same command goes on from where it stopped and then writes them.
#[cfg(unix)]
#[test]
fn a_stopped_reproduction_writes_no_report_and_goes_on() {
    let dir = temp_dir("trust-stopped-study");
    let study = write(&dir, "study.toml", &STUDY.replace("generations = 3,", "generations = 1500,"));
    let out = dir.join("out");
    let mut c = reproduce(&study);
    c.arg("--out").arg(&out);
    let mut child = c.stderr(Stdio::piped()).spawn().unwrap();
    wait_for_checkpoint(&out.join("a/run_1"), 3, &mut child);
    signal(&child, "TERM");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("the same command goes on"), "{}", stderr(&o));
    assert!(
        !out.join("report.md").exists() && !out.join("report.csv").exists(),
        "no report of unfinished runs"
    );
    let recordings: Vec<_> = std::fs::read_dir(out.join("recordings"))
        .map(|d| d.map(|e| e.unwrap().file_name()).collect())
        .unwrap_or_default();
    assert!(recordings.is_empty(), "no recording of the stopped experiment: {recordings:?}");
    let mut again = reproduce(&study);
    again.arg("--out").arg(&out);
    let o = within(again, 300);
    ok(&o);
    assert!(stderr(&o).contains("resuming at generation"), "{}", stderr(&o));
    assert!(out.join("report.md").is_file() && out.join("recordings/b.rrd").is_file());
}

#[cfg(unix)]
#[test]
fn a_resumed_run_is_the_run_it_claims_to_be() {
    let dir = temp_dir("trust-resume");
    let out = dir.join("run");
    let o = stopped_run(&out, 3);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let checkpoint = std::fs::read_to_string(out.join("checkpoint.json")).unwrap();
    let settings = std::fs::read_to_string(out.join("settings.toml")).unwrap();
    let cp: serde_json::Value = serde_json::from_str(&checkpoint).unwrap();
    let resume = |dir: &Path| {
        let mut c = neurogen();
        c.args(["evolve", "--no-recording", "--resume"]).arg(dir);
        within(c, 60)
    };
    // Each damage on its own copy of the stopped run: refused, naming the field.
    let damaged = |name: &str, edit: &dyn Fn(&mut serde_json::Value), settings_edit: Option<(&str, &str)>| {
        let copy = dir.join(name);
        std::fs::create_dir_all(&copy).unwrap();
        for entry in std::fs::read_dir(&out).unwrap() {
            let entry = entry.unwrap();
            std::fs::copy(entry.path(), copy.join(entry.file_name())).unwrap();
        }
        let mut v = cp.clone();
        edit(&mut v);
        std::fs::write(copy.join("checkpoint.json"), v.to_string()).unwrap();
        if let Some((from, to)) = settings_edit {
            std::fs::write(copy.join("settings.toml"), settings.replacen(from, to, 1)).unwrap();
        }
        copy
    };
    type Damage = Box<dyn Fn(&mut serde_json::Value)>;
    type Case<'a> = (&'a str, Damage, Option<(&'a str, &'a str)>, &'a str);
    let cases: Vec<Case> = vec![
        ("past-the-end", Box::new(|v| v["next_generation"] = 9999.into()), None, "next_generation"),
        ("zero", Box::new(|v| v["next_generation"] = 0.into()), None, "next_generation"),
        ("population", Box::new(|v| v["genomes"].as_array_mut().unwrap().truncate(7)), None, "genomes"),
        ("genes", Box::new(|v| v["genomes"][4].as_array_mut().unwrap().truncate(5)), None, "genomes[4]"),
        (
            "edited-settings",
            Box::new(|_| {}),
            Some(("population = 60", "population = 61")),
            "settings_digest",
        ),
        (
            "other-controller",
            Box::new(|_| {}),
            Some(("hidden_units = 0", "hidden_units = 2")),
            "settings_digest",
        ),
    ];
    for (name, edit, settings_edit, field) in &cases {
        let copy = damaged(name, edit.as_ref(), *settings_edit);
        let before = std::fs::read(copy.join("checkpoint.json")).unwrap();
        let o = resume(&copy);
        refused(&o, &[field]);
        let record = std::fs::read_to_string(copy.join("run.json")).unwrap();
        assert!(record.contains("\"completed\": false"), "{name}: never completed over a bad checkpoint");
        assert_eq!(std::fs::read(copy.join("checkpoint.json")).unwrap(), before, "{name}: left as it was");
    }
    // An experiment flag cannot go with --resume: it cannot change the run.
    for flag in [["--mode", "modular"], ["--pm", "0.5"], ["--life-steps", "10"], ["--name", "x"]] {
        let mut c = neurogen();
        c.args(["evolve", "--no-recording", "--resume"]).arg(&out).args(flag);
        refused(&within(c, 20), &["--resume", flag[0]]);
    }
    // The undamaged one resumes.
    ok(&resume(&out));
}

/// The study's shards run into `dir`, each a process.
fn run_study(config: &Path, dir: &Path) {
    for k in 0..4 {
        let mut c = reproduce(config);
        c.args(["--run-index", &k.to_string(), "--out"]).arg(dir);
        ok(&within(c, 120));
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &to.join(entry.file_name()));
        } else {
            std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
}

#[test]
fn a_report_is_made_only_from_finished_whole_runs() {
    let dir = temp_dir("trust-report");
    let study = write(&dir, "study.toml", STUDY);
    let runs = dir.join("runs");
    run_study(&study, &runs);
    let report = |runs: &Path| {
        let mut c = neurogen();
        c.args(["report", "--config"]).arg(&study).arg(runs);
        within(c, 120)
    };
    let edit = |runs: &Path, file: &str, f: &dyn Fn(String) -> String| {
        let path = runs.join(file);
        std::fs::write(&path, f(std::fs::read_to_string(&path).unwrap())).unwrap();
    };
    type Edit = Box<dyn Fn(&Path)>;
    let cases: Vec<(&str, Edit, Vec<&str>)> = vec![
        (
            "not finished",
            Box::new(move |r: &Path| edit(r, "a/run_2/run.json", &|t| t.replace("true", "false"))),
            vec!["a/run_2/run.json", "not finished", "--run-index 1"],
        ),
        (
            "truncated stats",
            Box::new(move |r: &Path| {
                edit(r, "b/run_1/stats.csv", &|t| t.lines().take(3).map(|l| format!("{l}\n")).collect())
            }),
            vec!["b/run_1/stats.csv", "generations", "--run-index 2"],
        ),
        (
            "empty stats",
            Box::new(move |r: &Path| edit(r, "b/run_2/stats.csv", &|_| String::new())),
            vec!["b/run_2/stats.csv"],
        ),
        (
            "NaN in stats",
            Box::new(move |r: &Path| {
                edit(r, "a/run_1/stats.csv", &|t| {
                    let mut lines: Vec<String> = t.lines().map(String::from).collect();
                    let mut f: Vec<String> = lines[2].split(',').map(String::from).collect();
                    f[2] = "NaN".into();
                    lines[2] = f.join(",");
                    lines.join("\n") + "\n"
                })
            }),
            vec!["a/run_1/stats.csv", "not a number"],
        ),
        (
            "another run's best.json",
            Box::new(|r: &Path| {
                std::fs::copy(r.join("a/run_1/best.json"), r.join("a/run_2/best.json")).unwrap();
            }),
            vec!["a/run_2/best.json"],
        ),
        (
            "run.json of another individual",
            Box::new(move |r: &Path| {
                edit(r, "b/run_2/run.json", &|t| {
                    let mut v: serde_json::Value = serde_json::from_str(&t).unwrap();
                    let i = v["champion"]["index"].as_u64().unwrap();
                    v["champion"]["index"] = ((i + 1) % 12).into();
                    v.to_string()
                })
            }),
            vec!["b/run_2/best.json"],
        ),
        (
            "other genes in best.json, with no population to compare",
            Box::new(move |r: &Path| {
                std::fs::remove_file(r.join("a/run_1/population.csv")).unwrap();
                edit(r, "a/run_1/best.json", &|t| {
                    let mut v: serde_json::Value = serde_json::from_str(&t).unwrap();
                    v["genes"] = serde_json::json!(vec![0.5; 18]);
                    v.to_string()
                })
            }),
            vec!["a/run_1/best.json", "test lives"],
        ),
        (
            "another run's stats.csv",
            Box::new(|r: &Path| {
                std::fs::copy(r.join("b/run_1/stats.csv"), r.join("b/run_2/stats.csv")).unwrap();
            }),
            vec!["b/run_2/stats.csv", "generation 0"],
        ),
        (
            "an impossible fitness",
            Box::new(move |r: &Path| {
                edit(r, "a/run_2/stats.csv", &|t| {
                    let mut lines: Vec<String> = t.lines().map(String::from).collect();
                    let mut f: Vec<String> = lines[3].split(',').map(String::from).collect();
                    f[1] = "1000000000".into();
                    lines[3] = f.join(",");
                    lines.join("\n") + "\n"
                })
            }),
            vec!["a/run_2/stats.csv", "best 1000000000"],
        ),
        (
            "a negative wall time",
            Box::new(move |r: &Path| {
                edit(r, "b/run_1/run.json", &|t| {
                    let mut v: serde_json::Value = serde_json::from_str(&t).unwrap();
                    v["wall_secs"] = (-5.0).into();
                    v.to_string()
                })
            }),
            vec!["b/run_1/run.json", "-5"],
        ),
        (
            "a missing best.json",
            Box::new(|r: &Path| std::fs::remove_file(r.join("a/run_2/best.json")).unwrap()),
            vec!["a/run_2/best.json", "--run-index 1"],
        ),
    ];
    for (what, damage, expect) in &cases {
        let copy = dir.join(what.replace(' ', "-"));
        copy_dir(&runs, &copy);
        damage(&copy);
        let o = report(&copy);
        refused(&o, expect);
        assert!(!copy.join("report.md").exists(), "{what}: no report written");
        assert!(!copy.join("figures").exists(), "{what}: no figure written");
        assert!(!copy.join("recordings").exists(), "{what}: no recording written");
    }
    // The whole runs report.
    ok(&report(&runs));
    assert!(runs.join("report.md").is_file() && runs.join("recordings/a.rrd").is_file());
}

#[test]
fn a_study_is_checked_whole_before_any_run() {
    let dir = temp_dir("trust-study");
    // The second experiment's environment file is missing: found before the first runs.
    let bad_env = STUDY.replace("environment = \"env3\"", "environment = \"missing-env.toml\"");
    let study = write(&dir, "bad-env.toml", &bad_env);
    for share in [None, Some("1/2")] {
        let out = dir.join("out");
        let mut c = reproduce(&study);
        c.arg("--out").arg(&out);
        if let Some(s) = share {
            c.args(["--shard", s]);
        }
        refused(&within(c, 60), &["bad-env.toml", "experiment `b`", "missing-env.toml"]);
        assert!(!out.exists(), "nothing run, nothing written ({share:?})");
    }
    // A seed genome file that is not there, in a grid cell.
    let grid = STUDY.to_string()
        + "\n[grid]\n\"ga.seed_genome\" = [\"assets/genomes/avoider.json\", \"no-such-genome.json\"]\n";
    let study = write(&dir, "bad-cell.toml", &grid);
    let mut c = reproduce(&study);
    c.current_dir(env!("CARGO_MANIFEST_DIR")).arg("--out").arg(dir.join("cell-out"));
    refused(&within(c, 60), &["bad-cell.toml", "grid cell 2", "no-such-genome.json"]);
    assert!(!dir.join("cell-out").exists());
    // A flag that would override a grid's setting in every cell, and a study's other odd values.
    let grid = STUDY.to_string() + "\n[grid]\n\"ga.population\" = [8, 200000]\n";
    let study = write(&dir, "flag-over-grid.toml", &grid);
    let mut c = reproduce(&study);
    c.args(["--population", "10", "--list"]);
    refused(&within(c, 30), &["--population", "ga.population"]);
    for (text, key) in [
        (
            STUDY.replace("report_generations = [0, 3]", "report_generations = [2, 0, 0]"),
            "report_generations",
        ),
        (STUDY.replace("report_generations = [0, 3]", "report_generations = [0, 9]"), "report_generations"),
        (STUDY.replace("test_lives = 3", "test_lives = 0"), "test_lives"),
        (STUDY.replace("name = \"b\"", "name = \"figures\""), "experiments[1].name"),
    ] {
        let study = write(&dir, "odd.toml", &text);
        let mut c = reproduce(&study);
        c.arg("--list");
        refused(&within(c, 30), &["odd.toml", key]);
    }
    // Keys a study sets itself.
    for (key, text) in [
        ("grid.seed", STUDY.to_string() + "\n[grid]\nseed = [1, 2]\n"),
        ("grid.name", STUDY.to_string() + "\n[grid]\nname = [\"x\", \"y\"]\n"),
        (
            "experiments[1].settings.seed",
            STUDY.replace("environment = \"env3\"", "environment = \"env3\", seed = 9"),
        ),
    ] {
        let study = write(&dir, "set-by-study.toml", &text);
        let mut c = reproduce(&study);
        c.arg("--list");
        refused(&within(c, 30), &["set-by-study.toml", key]);
    }
    // A plain reproduce over folders of other settings is refused; --replace replaces them.
    let study = write(&dir, "study.toml", STUDY);
    let out = dir.join("shared-out");
    let mut first = reproduce(&study);
    first.args(["--generations", "2", "--out"]).arg(&out);
    ok(&within(first, 120));
    let before = std::fs::read_to_string(out.join("a/run_1/stats.csv")).unwrap();
    let mut other = reproduce(&study);
    other.arg("--out").arg(&out);
    refused(&within(other, 60), &["a/run_1/settings.toml", "generations", "--replace"]);
    assert_eq!(std::fs::read_to_string(out.join("a/run_1/stats.csv")).unwrap(), before, "left as it was");
    let mut replace = reproduce(&study);
    replace.args(["--replace", "--out"]).arg(&out);
    ok(&within(replace, 120));
    assert_eq!(std::fs::read_to_string(out.join("a/run_1/stats.csv")).unwrap().lines().count(), 5);
}

#[test]
fn outputs_are_checked_before_the_work_and_written_whole() {
    let dir = temp_dir("trust-outputs");
    let a_file = write(&dir, "a-file", "not a folder");
    std::fs::create_dir_all(dir.join("folder.rrd")).unwrap();
    std::fs::create_dir_all(dir.join("runs-from-elsewhere")).unwrap();
    let study = write(&dir, "study.toml", STUDY);
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "evolve".into(),
                "--generations".into(),
                "2".into(),
                "--save".into(),
                s(&dir.join("folder.rrd")),
            ],
            "--save",
        ),
        (
            vec![
                "evolve".into(),
                "--generations".into(),
                "2".into(),
                "--save".into(),
                s(&a_file.join("x.rrd")),
            ],
            "--save",
        ),
        (
            vec![
                "evolve".into(),
                "--generations".into(),
                "2".into(),
                "--no-recording".into(),
                "--out".into(),
                s(&a_file),
            ],
            "--out",
        ),
        (vec!["reproduce".into(), "--config".into(), s(&study), "--out".into(), s(&a_file)], "--out"),
        (
            vec![
                "reproduce".into(),
                "--config".into(),
                s(&study),
                "--out".into(),
                s(&dir.join("o")),
                "--recordings".into(),
                s(&a_file),
            ],
            "--recordings",
        ),
        (
            vec![
                "report".into(),
                "--config".into(),
                s(&study),
                s(&dir.join("runs-from-elsewhere")),
                "--out".into(),
                s(&a_file),
            ],
            "--out",
        ),
        (vec!["report".into(), "--config".into(), s(&study), s(&a_file)], "DIR"),
        (
            vec![
                "tables".into(),
                "fit".into(),
                "--real".into(),
                s(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sensors")),
                "--out".into(),
                s(&a_file.join("x")),
            ],
            "--out",
        ),
        (
            vec![
                "test".into(),
                "--genome".into(),
                s(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/genomes/avoider.json")),
                "--out".into(),
                s(&a_file),
            ],
            "--out",
        ),
        (
            vec![
                "replay".into(),
                "--genome".into(),
                s(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/genomes/avoider.json")),
                "--save".into(),
                s(&dir.join("folder.rrd")),
            ],
            "--save",
        ),
    ];
    for (args, flag) in &cases {
        let mut c = neurogen();
        c.current_dir(&dir).args(args);
        let started = Instant::now();
        let o = within(c, 60);
        let path = args.iter().rfind(|a| a.contains("a-file") || a.contains("folder.rrd")).unwrap();
        refused(&o, &[flag, path.as_str()]);
        assert!(started.elapsed() < Duration::from_secs(10), "{args:?}: refused before the work");
        for made in ["runs", "recordings", "o"] {
            assert!(!dir.join(made).exists(), "{args:?} wrote {made}");
        }
    }
    // A figure of the report that cannot be written (its name taken by a folder): refused before
    // any run, not after them.
    let out = dir.join("figures-blocked");
    std::fs::create_dir_all(out.join("figures/a-a-fitness.png")).unwrap();
    let mut c = reproduce(&study);
    c.args(["--generations", "1", "--experiments", "a", "--out"]).arg(&out);
    refused(&within(c, 120), &["--out", "figures/a-a-fitness.png"]);
    assert!(!out.join("a").exists(), "nothing run");
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

#[test]
fn settings_that_validate_run_and_those_that_cannot_are_refused() {
    let dir = temp_dir("trust-bounds");
    let crowded = {
        let mut t = String::from("name = 'crowded'\n[arena]\nwidth_mm = 1000000.0\nheight_mm = 1000000.0\n");
        for i in 0..20_000 {
            let (x, y) = (100.0 + (i % 1000) as f32 * 900.0, 100.0 + (i / 1000) as f32 * 900.0);
            t.push_str(&format!(
                "[[obstacles]]\nshape = 'circle'\ncenter_mm = [{x}, {y}]\nradius_mm = 10.0\n"
            ));
        }
        write(&dir, "crowded.toml", &t)
    };
    let huge =
        write(&dir, "huge.toml", "name = 'huge'\n[arena]\nwidth_mm = 1000000.0\nheight_mm = 1000000.0\n");
    let configs = [
        ("tiny-cells.toml", "[kill]\ncell_size_mm = 0.0001\n", "kill.cell_size_mm"),
        (
            "coverage.toml",
            "environment = 'ENV'\n[ga]\nalgorithm = 'nsga2'\n[ga.nsga2]\nobjectives = ['navigation', 'coverage']\n[kill]\ncell_size_mm = 5.0\n",
            "kill.cell_size_mm",
        ),
        (
            "big-nets.toml",
            "[controller]\nhidden_units = 64\nrecurrent = 'hidden'\n[ga]\npopulation = 100000\n",
            "ga.population",
        ),
        ("nsga2.toml", "[ga]\nalgorithm = 'nsga2'\npopulation = 20000\n", "ga.population"),
    ];
    let evolve = |more: &[String]| -> Vec<String> {
        ["evolve", "--generations", "1", "--no-recording"]
            .map(String::from)
            .into_iter()
            .chain(more.iter().cloned())
            .collect()
    };
    let mut cases: Vec<(Vec<String>, &str)> = vec![
        (evolve(&["--threads".into(), "100000".into()]), "--threads"),
        (
            ["test", "--genome", "assets/genomes/avoider.json", "--threads", "5000"]
                .map(String::from)
                .to_vec(),
            "--threads",
        ),
        (evolve(&["--env".into(), s(&crowded)]), "obstacles"),
    ];
    for (name, text, field) in configs {
        let path = write(&dir, name, &text.replace("ENV", &s(&huge)));
        cases.push((evolve(&["--config".into(), s(&path)]), field));
    }
    for (args, field) in &cases {
        let mut c = neurogen();
        c.current_dir(env!("CARGO_MANIFEST_DIR")).args(args).arg("--out").arg(dir.join("out"));
        refused(&within(c, 60), &[field]);
        assert!(!dir.join("out").exists(), "{args:?}: nothing written");
    }
}

#[test]
fn names_never_collide_silently() {
    let dir = temp_dir("trust-names");
    let run = |args: &[&str]| {
        let mut c = neurogen();
        c.current_dir(&dir).args(args);
        within(c, 120)
    };
    let quick = ["--generations", "1", "--population", "8"];
    // A config that sets only the environment is named after it; flags that change a run name it.
    write(&dir, "only-env.toml", "environment = 'env3'\n");
    ok(&run(&[&["evolve", "--config", "only-env.toml"][..], &quick].concat()));
    assert!(dir.join("runs/env3-pop8-gen1/settings.toml").is_file());
    assert!(dir.join("recordings/env3-pop8-gen1.rrd").is_file());
    ok(&run(&[&["evolve", "--seed", "5"][..], &quick].concat()));
    assert!(dir.join("runs/env2-seed5-pop8-gen1/settings.toml").is_file());
    // A folder of another run is refused, not overwritten; --replace overwrites it.
    let again = run(&[&["evolve", "--out", "runs/env3-pop8-gen1"][..], &quick].concat());
    refused(&again, &["runs/env3-pop8-gen1", "other settings", "--replace"]);
    ok(&run(&[&["evolve", "--replace", "--out", "runs/env3-pop8-gen1"][..], &quick].concat()));
    // A folder of files that are no run's is never run into, with or without --replace.
    write(&dir, "notes/mine.txt", "my notes");
    for replace in [false, true] {
        let mut args = vec!["evolve", "--out", "notes"];
        if replace {
            args.push("--replace");
        }
        refused(&run(&[&args[..], &quick].concat()), &["notes", "mine.txt", "no run's"]);
    }
    assert_eq!(std::fs::read_dir(dir.join("notes")).unwrap().count(), 1, "left as it was");
    // --name cannot leave the output folder.
    for name in ["../escaped", "/tmp/abs", ".hidden", "a/b"] {
        let o = run(&[&["evolve", "--name", name][..], &quick].concat());
        refused(&o, &["--name"]);
    }
    assert!(!dir.join("escaped").exists() && !dir.parent().unwrap().join("escaped").exists());
    // A replay's default name says what it replays.
    ok(&run(&["replay", "--run", "runs/env2-seed5-pop8-gen1", "--generation", "1", "--rank", "2"]));
    assert!(dir.join("recordings/replay-env2-seed5-pop8-gen1-g1-r2.rrd").is_file());
    ok(&run(&["replay", "--genome", "runs/env2-seed5-pop8-gen1/best.json", "--env", "env3", "--seed", "7"]));
    assert!(dir.join("recordings/replay-best-env3-seed7.rrd").is_file());
    ok(&run(&["replay", "--genome", "runs/env2-seed5-pop8-gen1/best.json", "--pose", "500,200,90"]));
    assert!(dir.join("recordings/replay-best-env2-pose500_200_90.rrd").is_file());
    // Two studies with an experiment of the same name keep their own recordings, where their
    // reports link them.
    write(&dir, "one.toml", STUDY);
    write(&dir, "two.toml", &STUDY.replace("seed = 5", "seed = 6"));
    ok(&run(&["reproduce", "--config", "one.toml", "--experiments", "a", "--out", "one"]));
    ok(&run(&["reproduce", "--config", "two.toml", "--experiments", "a", "--out", "two"]));
    for study in ["one", "two"] {
        assert!(dir.join(study).join("recordings/a.rrd").is_file());
        let report = std::fs::read_to_string(dir.join(study).join("report.md")).unwrap();
        assert!(report.contains("(<recordings/a.rrd>)"), "{report}");
    }
    assert!(!dir.join("recordings/a.rrd").exists());
}

#[test]
fn errors_blame_the_right_place() {
    let dir = temp_dir("trust-blame");
    let run = |args: &[&str]| {
        let mut c = neurogen();
        c.current_dir(&dir).args(args).args(["--generations", "1", "--no-recording"]);
        within(c, 60)
    };
    write(&dir, "c.toml", "[ga]\ntruncation = 1.5\n");
    // The config's value, blamed on the config even with flags beside it.
    refused(&run(&["evolve", "--config", "c.toml", "--seed", "5"]), &["c.toml", "ga.truncation", "1.5"]);
    // The flag's value, blamed on the flag even with a config beside it.
    write(&dir, "ok.toml", "[ga]\nmutation_probability = 0.2\n");
    let o = run(&["evolve", "--config", "ok.toml", "--population", "0"]);
    refused(&o, &["command line", "--population"]);
    assert!(!stderr(&o).contains("ok.toml"), "{}", stderr(&o));
    let o = run(&["evolve", "--config", "ok.toml", "--name", "../x"]);
    refused(&o, &["--name", "../x"]);
    // An environment inline in a config: the config named.
    write(
        &dir,
        "inline.toml",
        "[environment]\nname = 'x'\n[environment.arena]\nwidth_mm = -5.0\nheight_mm = 500.0\n",
    );
    refused(&run(&["evolve", "--config", "inline.toml", "--seed", "2"]), &["inline.toml", "arena.width_mm"]);
    // A study's grid cell, named with its value.
    write(&dir, "grid.toml", &(STUDY.to_string() + "\n[grid]\n\"ga.truncation\" = [0.5, 2.0]\n"));
    let mut c = neurogen();
    c.current_dir(&dir).args(["reproduce", "--config", "grid.toml", "--list"]);
    refused(&within(c, 60), &["grid.toml", "grid.ga.truncation = 2", "ga.truncation"]);
    // Values out of range, with their real value.
    for (args, expect) in [
        (vec!["evolve", "--seed", "18446744073709551615"], "18446744073709551615"),
        (vec!["evolve", "--seed", "9223372036854775808"], "9223372036854775808"),
    ] {
        refused(&run(&args), &["--seed", expect]);
    }
    let mut c = neurogen();
    c.current_dir(&dir).args([
        "reproduce",
        "--config",
        "grid.toml",
        "--seed",
        "9223372036854775807",
        "--list",
    ]);
    refused(&within(c, 60), &["--seed", "9223372036854775807"]);
    for (args, flag, value) in [
        (vec!["bench", "--only", "steps", "--repeats", "0"], "--repeats", "0"),
        (vec!["bench", "--only", "steps", "--seconds", "NaN"], "--seconds", "NaN"),
        (vec!["bench", "--only", "steps", "--seconds=-1"], "--seconds", "-1"),
    ] {
        let mut c = neurogen();
        c.current_dir(&dir).args(args);
        refused(&within(c, 60), &[flag, value]);
    }
}

/// A short run into `dir/name` (generation 0 to 2, 10 individuals), its population kept.
fn small_run(dir: &Path, name: &str, env: &str) -> PathBuf {
    let out = dir.join(name);
    ok(&neurogen()
        .args(["evolve", "--env", env, "--generations", "2", "--population", "10", "--no-recording", "--out"])
        .arg(&out)
        .output()
        .unwrap());
    out
}

/// Rewrites `file` line by line.
fn edit_lines(file: &Path, edit: impl Fn(usize, &str) -> Option<String>) {
    let text = std::fs::read_to_string(file).unwrap();
    let lines: Vec<String> = text.lines().enumerate().filter_map(|(i, l)| edit(i, l)).collect();
    std::fs::write(file, lines.join("\n") + "\n").unwrap();
}

#[test]
fn a_replay_relives_only_the_population_the_run_wrote() {
    let dir = temp_dir("trust-replay-population");
    // A gene column gone: the genomes are no longer the run's controller's.
    let run = small_run(&dir, "genes", "env2");
    let population = run.join("population.csv");
    edit_lines(&population, |_, l| Some(l.rsplit_once(',').unwrap().0.to_string()));
    for args in [vec!["--rank", "0"], vec!["--all"]] {
        let o =
            neurogen().args(["replay", "--run"]).arg(&run).args(&args).current_dir(&dir).output().unwrap();
        refused(&o, &["population.csv", "genes", "remove the folder"]);
    }
    // The last generation's rows gone from a finished run: not the last generation it names.
    let run = small_run(&dir, "cut", "env2");
    edit_lines(&run.join("population.csv"), |i, l| (i == 0 || !l.starts_with("2,")).then(|| l.to_string()));
    let o = neurogen().current_dir(&dir).args(["replay", "--run"]).arg(&run).output().unwrap();
    refused(&o, &["population.csv", "ends at generation 1", "finished all 2"]);
    // One row gone: a generation with a rank missing.
    let run = small_run(&dir, "row", "env2");
    edit_lines(&run.join("population.csv"), |i, l| (i != 3).then(|| l.to_string()));
    let o = neurogen()
        .args(["replay", "--run"])
        .arg(&run)
        .args(["--generation", "0", "--all"])
        .current_dir(&dir)
        .output()
        .unwrap();
    refused(&o, &["population.csv", "generation 0 has 9 rows"]);
    // Ranks past the population are refused, not clipped.
    let run = small_run(&dir, "ranks", "env2");
    for ranks in ["0..10", "5..100"] {
        let o = neurogen()
            .args(["replay", "--run"])
            .arg(&run)
            .args(["--ranks", ranks])
            .current_dir(&dir)
            .output()
            .unwrap();
        refused(&o, &["--ranks", "0 to 9"]);
    }
    // NSGA-II ranks its survivors and their children (twice the population after generation 0):
    // a whole generation of it is the run's own.
    let nsga = write(
        &dir,
        "nsga.toml",
        "[ga]\nalgorithm = \"nsga2\"\n[ga.nsga2]\nobjectives = [\"navigation\", \"clearance\"]\n",
    );
    let multi = dir.join("nsga");
    ok(&neurogen()
        .args(["evolve", "--generations", "2", "--population", "10", "--no-recording", "--config"])
        .arg(&nsga)
        .arg("--out")
        .arg(&multi)
        .output()
        .unwrap());
    for args in [vec!["--all"], vec!["--rank", "19"], vec!["--generation", "0", "--all"]] {
        let o = neurogen()
            .current_dir(&dir)
            .args(["replay", "--run"])
            .arg(&multi)
            .args(&args)
            .arg("--save")
            .arg(dir.join("nsga.rrd"))
            .output()
            .unwrap();
        ok(&o);
    }
    let o = neurogen()
        .current_dir(&dir)
        .args(["replay", "--run"])
        .arg(&multi)
        .args(["--generation", "0", "--rank", "10"])
        .output()
        .unwrap();
    refused(&o, &["--rank", "0 to 9"]);
    // A shortened replay is a recording of its own, not the whole life's.
    let whole = neurogen().current_dir(&dir).args(["replay", "--run"]).arg(&run).output().unwrap();
    ok(&whole);
    let short = neurogen()
        .current_dir(&dir)
        .args(["replay", "--run"])
        .arg(&run)
        .args(["--steps", "5"])
        .output()
        .unwrap();
    ok(&short);
    let names: Vec<String> = std::fs::read_dir(dir.join("recordings"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    assert!(names.iter().any(|n| n.contains("-steps5")), "{names:?}");
}

#[test]
fn a_run_names_its_tables_wherever_it_is_repeated_from() {
    let dir = temp_dir("trust-tables-path");
    copy_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sensors").as_path(), &dir.join("sam"));
    write(&dir, "c.toml", "tables = \"sam\"\n");
    ok(&neurogen()
        .current_dir(&dir)
        .args(["evolve", "--generations", "1", "--population", "6", "--no-recording", "--config", "c.toml"])
        .args(["--out", "run"])
        .output()
        .unwrap());
    let settings = std::fs::read_to_string(dir.join("run/settings.toml")).unwrap();
    let tables = std::fs::canonicalize(dir.join("sam")).unwrap();
    assert!(
        settings.contains(&format!("tables = \"{}\"", tables.display())),
        "the run's settings name the tables by their absolute path: {settings}"
    );
    // Repeated from another folder, with the run's own settings, it finds the same tables.
    let elsewhere = temp_dir("trust-tables-path-elsewhere");
    let o =
        neurogen().current_dir(&elsewhere).args(["replay", "--run"]).arg(dir.join("run")).output().unwrap();
    ok(&o);
}

#[test]
fn a_test_is_the_same_whatever_else_the_command_tests() {
    let dir = temp_dir("trust-test-keys");
    let env1 = small_run(&dir, "env1-run", "env1");
    let env3 = small_run(&dir, "env3-run", "env3");
    let row_of = |out: &str, genome: &str, env: &str| -> String {
        let text = std::fs::read_to_string(dir.join(out).join("test.csv")).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<&str>>())
            .find(|f| f[col("genome")] == genome && f[col("environment")] == env)
            .map(|f| {
                f.iter()
                    .enumerate()
                    .filter(|(i, _)| *i != col("genome"))
                    .map(|(_, v)| *v)
                    .collect::<Vec<_>>()
                    .join(",")
            })
            .unwrap_or_else(|| panic!("no row for {genome} in {env}: {text}"))
    };
    let test = |out: &str, extra: &[&str]| {
        let mut c = neurogen();
        c.args(["test", "--lives", "4", "--out"]).arg(dir.join(out));
        // Another genome first: env1 is the second environment of the command then.
        c.args(extra);
        c.arg("--run").arg(&env1);
        ok(&c.output().unwrap());
    };
    test("alone", &[]);
    test("with-another", &["--run", env3.to_str().unwrap()]);
    assert_eq!(row_of("alone", "env1-run", "env1"), row_of("with-another", "env1-run", "env1"));
    // A run's best.json, given as a genome, is tested in that run's environment.
    ok(&neurogen()
        .args(["test", "--lives", "2", "--out"])
        .arg(dir.join("files"))
        .arg("--genome")
        .arg(env1.join("best.json"))
        .arg("--genome")
        .arg(env3.join("best.json"))
        .output()
        .unwrap());
    row_of("files", "env1-run-best", "env1");
    row_of("files", "env3-run-best", "env3");
}

#[test]
fn a_report_of_some_experiments_tests_them_as_the_whole_report_does() {
    let dir = temp_dir("trust-report-subset");
    let budget = ["--generations", "2", "--population", "10", "--replications", "1"];
    ok(&neurogen()
        .args(["reproduce", "--threads", "1"])
        .args(budget)
        .args(["--experiments", "set1-env1,set1-env2", "--out"])
        .arg(dir.join("study"))
        .output()
        .unwrap());
    let tested = |out: &str| -> String {
        let text = std::fs::read_to_string(dir.join(out).join("report.csv")).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| h.starts_with(name)).unwrap();
        let row: Vec<&str> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|f| f[0] == "set1-env2")
            .unwrap();
        format!("{} {}", row[col("test_mean_fitness")], row[col("test_collisions")])
    };
    let report = |out: &str, which: &str| {
        ok(&neurogen()
            .arg("report")
            .arg(dir.join("study"))
            .args(budget)
            .args(["--experiments", which, "--out"])
            .arg(dir.join(out))
            .output()
            .unwrap());
    };
    report("both", "set1-env1,set1-env2");
    report("one", "set1-env2");
    assert_eq!(tested("one"), tested("both"), "set1-env2's tested best, alone and beside set1-env1");
    // A reduced budget says so, and the table shows where the runs ended.
    let md = std::fs::read_to_string(dir.join("both/report.md")).unwrap();
    assert!(md.contains("reduced for a quicker look (--generations 2, --population 10)"), "{md}");
    let csv = std::fs::read_to_string(dir.join("both/report.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("best_mean_g2"), "the last generation's column: {csv}");
}
