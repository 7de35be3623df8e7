//! Studies larger than one machine: a study's runs listed, run in shards (here as processes side
//! by side, as a job array would), and the report built from their folders, equal to the one a
//! single `reproduce` makes; and the bad input of each.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::common::{neurogen, temp_dir};

/// Two experiments crossed with two mutations, two replications each: 8 runs, quick ones.
const STUDY: &str = r#"
title = "A small study"
seed = 3
replications = 2
test_lives = 4
report_generations = [0, 2, 4]

[settings]
ga = { population = 16, generations = 4, final_candidates = 4, final_test_lives = 3 }

[grid]
"ga.mutation" = ["reset", "creep"]

[[experiments]]
name = "env2"
settings = { environment = "env2" }

[[experiments]]
name = "env3"
settings = { environment = "env3" }
"#;

fn study(dir: &Path) -> PathBuf {
    let path = dir.join("study.toml");
    std::fs::write(&path, STUDY).unwrap();
    path
}

/// `neurogen SUBCOMMAND --config CONFIG`, for the caller to add the rest.
fn with_config(subcommand: &str, config: &Path) -> Command {
    let mut c = neurogen();
    c.args([subcommand, "--config"]).arg(config);
    c
}

/// The stdout of a command that must succeed.
fn ok(o: Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The stderr (where the progress goes) of a command that must succeed.
fn ok_stderr(o: Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A report with its wall times (the one thing that differs from run to run) blanked.
fn without_times(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let line = line.to_string();
        // The markdown's "| 1.2 s |" cells and "Run time, ...: 3.4 s."; the CSV's last column.
        let line = match line.rfind(" s |") {
            Some(end) => {
                let start = line[..end].rfind("| ").map_or(0, |i| i + 2);
                format!("{}T{}", &line[..start], &line[end..])
            }
            None if line.starts_with("Run time") => "Run time: T".to_string(),
            None if path.extension().is_some_and(|e| e == "csv") => match line.rfind(',') {
                Some(i) => line[..i].to_string(),
                None => line,
            },
            None => line,
        };
        out.push_str(&line);
        out.push('\n');
    }
    out
}

#[test]
fn a_study_in_shards_reports_as_one_reproduce_does() {
    let dir = temp_dir("studies-shards");
    let config = study(&dir);
    let listed = ok(with_config("reproduce", &config)
        .arg("--list")
        .arg("--out")
        .arg(dir.join("shared"))
        .output()
        .unwrap());
    let lines: Vec<&str> = listed.lines().collect();
    assert_eq!(lines.len(), 8, "{listed}");
    for (i, l) in lines.iter().enumerate() {
        assert!(l.starts_with(&format!("{i}\t")), "a stable index first: {l}");
    }
    assert!(
        lines[3].contains("env2-g02\t2\t"),
        "run 3: env2 with the second mutation, replication 2: {}",
        lines[3]
    );

    // Three shards at once into one folder, as three jobs of an array on a shared file system.
    let shards: Vec<_> = (1..=3)
        .map(|i| {
            with_config("reproduce", &config)
                .args(["--shard", &format!("{i}/3"), "--threads", "1", "--out"])
                .arg(dir.join("shared"))
                .output()
                .unwrap()
        })
        .collect();
    for o in shards {
        ok(o);
    }
    assert!(!dir.join("shared/report.md").exists(), "a shard writes no report");
    ok(with_config("report", &config)
        .arg(dir.join("shared"))
        .arg("--recordings")
        .arg(dir.join("recordings"))
        .output()
        .unwrap());
    let rrd = crate::common::rrd::Rrd::read(&dir.join("recordings/env2-g02.rrd"));
    assert!(rrd.entity_paths().contains("/after/robot") && rrd.entity_paths().contains("/fitness/run_2"));
    ok(with_config("reproduce", &config)
        .arg("--out")
        .arg(dir.join("one"))
        .arg("--recordings")
        .arg(dir.join("recordings"))
        .output()
        .unwrap());
    for f in ["report.md", "report.csv"] {
        let (a, b) = (without_times(&dir.join("shared").join(f)), without_times(&dir.join("one").join(f)));
        assert_eq!(a, b, "{f}: the shards' report is the one reproduce makes");
        assert!(a.contains("env3-g02"), "{a}");
    }
    // Each run's own files are the same too, whichever job ran it.
    for run in ["env2-g01/run_1", "env3-g02/run_2"] {
        for f in ["stats.csv", "population.csv", "best.json"] {
            assert_eq!(
                std::fs::read(dir.join("shared").join(run).join(f)).unwrap(),
                std::fs::read(dir.join("one").join(run).join(f)).unwrap(),
                "{run}/{f}"
            );
        }
    }
    for f in ["env2-g01-a-fitness.png", "env3-g02-c-after.png"] {
        assert!(dir.join("shared/figures").join(f).is_file(), "{f}");
    }
}

#[test]
fn shards_and_reports_refuse_bad_input() {
    let dir = temp_dir("studies-bad");
    let config = study(&dir);
    for shard in ["0/0", "4/3", "0/2", "x"] {
        let out = dir.join(format!("shard-{}", shard.replace('/', "-")));
        let o =
            with_config("reproduce", &config).args(["--shard", shard, "--out"]).arg(&out).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "--shard {shard}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("--shard"));
        assert!(!out.exists(), "--shard {shard} wrote nothing");
    }
    let o = with_config("reproduce", &config)
        .args(["--run-index", "8", "--out"])
        .arg(dir.join("ri"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));

    // A study run in two halves, one with another seed: not one study.
    let half = |i: &str, seed: &str| {
        with_config("reproduce", &config)
            .args(["--shard", i, "--seed", seed, "--out"])
            .arg(dir.join("mixed"))
            .output()
            .unwrap()
    };
    ok(half("1/2", "3"));
    // The same shard with another seed does not overwrite the first one's folders.
    let settings = dir.join("mixed/env2-g01/run_1/settings.toml");
    let before = std::fs::read(&settings).unwrap();
    let o = half("1/2", "4");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("settings.toml") && stderr.contains("seed"), "{stderr}");
    assert_eq!(std::fs::read(&settings).unwrap(), before, "the first study's folder is kept");
    ok(half("2/2", "4"));
    let report = |dirs: &[PathBuf]| {
        with_config("report", &config)
            .args(dirs)
            .arg("--out")
            .arg(dir.join("report"))
            .arg("--recordings")
            .arg(dir.join("report-recordings"))
            .output()
            .unwrap()
    };
    let o = report(&[dir.join("mixed")]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("settings.toml") && stderr.contains("seed"),
        "names the folder and what differs: {stderr}"
    );
    assert!(!dir.join("report").exists(), "nothing written");

    // A missing run is named, with the command that runs it.
    ok(with_config("reproduce", &config)
        .args(["--shard", "1/1", "--out"])
        .arg(dir.join("whole"))
        .output()
        .unwrap());
    std::fs::remove_dir_all(dir.join("whole/env3-g01/run_2")).unwrap();
    let o = report(&[dir.join("whole")]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("run 5") && stderr.contains("--run-index 5"), "{stderr}");
    assert!(!dir.join("report").exists() && !dir.join("report-recordings").exists(), "nothing written");
    // Found in a second folder (another machine's copy), the report is whole again.
    ok(with_config("reproduce", &config)
        .args(["--run-index", "5", "--out"])
        .arg(dir.join("elsewhere"))
        .output()
        .unwrap());
    ok(report(&[dir.join("whole"), dir.join("elsewhere")]));
    assert!(dir.join("report/report.md").is_file());
}

/// A study of two slower runs, to stop one of them part way.
const SLOWER: &str = r#"
title = "Two runs"
seed = 21
replications = 2
test_lives = 3
report_generations = [0, 200]

[settings]
environment = "env3"
ga = { generations = 200, population = 300 }

[[experiments]]
name = "env3"
"#;

/// A job stopped by its scheduler (SIGTERM at a time limit) and started again goes on where it
/// stopped: the run under way from its checkpoint, to the files it would have written in one go,
/// and the runs done already kept; run once more, it does nothing.
#[cfg(unix)]
#[test]
fn a_stopped_shard_started_again_goes_on_where_it_stopped() {
    use std::time::{Duration, Instant};
    let dir = temp_dir("studies-requeue");
    let config = dir.join("slower.toml");
    std::fs::write(&config, SLOWER).unwrap();
    let shard = |out: &str, threads: &str| {
        let mut c = with_config("reproduce", &config);
        c.args(["--shard", "1/1", "--threads", threads, "--out"]).arg(dir.join(out));
        c
    };
    ok(shard("whole", "2").output().unwrap());

    let mut child = shard("stopped", "1").stderr(std::process::Stdio::piped()).spawn().unwrap();
    let checkpoint = dir.join("stopped/env3/run_2/checkpoint.json");
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let next = std::fs::read_to_string(&checkpoint)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["next_generation"].as_u64());
        if next.is_some_and(|n| n >= 5) {
            break;
        }
        assert!(child.try_wait().unwrap().is_none(), "the shard ended before it could be stopped");
        assert!(Instant::now() < deadline, "no checkpoint past generation 5 in run 2");
        std::thread::sleep(Duration::from_millis(5));
    }
    let term = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(term.success());
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted during run 1"), "{stderr}");

    let again = shard("stopped", "2").output().unwrap();
    let stderr = ok_stderr(again);
    assert!(stderr.contains("1 of the 2 runs are done already"), "{stderr}");
    assert!(stderr.contains("resuming at generation"), "{stderr}");
    for run in ["run_1", "run_2"] {
        for f in ["settings.toml", "stats.csv", "population.csv", "best.json"] {
            assert!(
                std::fs::read(dir.join("whole/env3").join(run).join(f)).unwrap()
                    == std::fs::read(dir.join("stopped/env3").join(run).join(f)).unwrap(),
                "{run}/{f}: stopped and started again, as run in one go"
            );
        }
    }
    assert!(!checkpoint.exists(), "a finished run leaves no checkpoint");
    let stderr = ok_stderr(shard("stopped", "2").output().unwrap());
    assert!(stderr.contains("2 of the 2 runs are done already") && stderr.contains("0 runs"), "{stderr}");
}

/// A study with a seeded experiment: the source first.
const SEEDED: &str = r#"
title = "Seeded"
seed = 5
replications = 2
test_lives = 3
report_generations = [0, 4]

[settings]
ga = { population = 16, generations = 4, final_candidates = 4, final_test_lives = 3 }

[[experiments]]
name = "avoid"
settings = { environment = "env1" }

[[experiments]]
name = "home"
settings = { environment = "env1", mode = "modular" }
seed_from = "avoid"
"#;

/// Seeded experiments in two waves, as docs/studies.md runs them: a shard that reaches a seeded run
/// before its source is done stops before running anything; the sources, then the whole study
/// (keeping what is done), report as one `reproduce` does.
#[test]
fn a_seeded_study_runs_in_two_waves() {
    let dir = temp_dir("studies-waves");
    let config = dir.join("seeded.toml");
    std::fs::write(&config, SEEDED).unwrap();
    let shard = |extra: &[&str]| {
        with_config("reproduce", &config)
            .args(["--shard", "1/1", "--out"])
            .arg(dir.join("waves"))
            .args(extra)
            .output()
            .unwrap()
    };
    let o = shard(&[]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("`home` starts from the best of `avoid`'s runs"), "{stderr}");
    assert!(!dir.join("waves").exists(), "nothing run, nothing written");

    ok_stderr(shard(&["--experiments", "avoid"]));
    let stderr = ok_stderr(shard(&[]));
    assert!(stderr.contains("2 of the 4 runs are done already"), "{stderr}");
    let recordings = dir.join("recordings");
    ok(with_config("report", &config)
        .arg(dir.join("waves"))
        .arg("--recordings")
        .arg(&recordings)
        .output()
        .unwrap());
    ok(with_config("reproduce", &config)
        .arg("--out")
        .arg(dir.join("one"))
        .arg("--recordings")
        .arg(&recordings)
        .output()
        .unwrap());
    for f in ["report.md", "report.csv"] {
        let (a, b) = (without_times(&dir.join("waves").join(f)), without_times(&dir.join("one").join(f)));
        assert_eq!(a, b, "{f}: two waves report as one reproduce does");
    }
    assert!(
        without_times(&dir.join("waves/report.md")).contains("start from the best individual of `avoid`")
    );
}
