//! Studies larger than one machine: a study's runs listed, run in shards (here as processes side
//! by side, as a job array would), and the report built from their folders, equal to the one a
//! single `reproduce` makes; and the bad input of each.

use std::path::{Path, PathBuf};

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

fn ok(o: std::process::Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A report with its wall times (the one thing that differs from run to run) blanked.
fn without_times(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let line = line.to_string();
        // The markdown's "| 1.2 s |" cells and "Total wall time: 3.4 s."; the CSV's last column.
        let line = match line.rfind(" s |") {
            Some(end) => {
                let start = line[..end].rfind("| ").map_or(0, |i| i + 2);
                format!("{}T{}", &line[..start], &line[end..])
            }
            None if line.starts_with("Total wall time") => "Total wall time: T".to_string(),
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
    let listed = ok(neurogen()
        .args(["reproduce", "--list", "--config"])
        .arg(&config)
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
            neurogen()
                .args(["reproduce", "--config"])
                .arg(&config)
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
    ok(neurogen()
        .args(["report", "--config"])
        .arg(&config)
        .arg(dir.join("shared"))
        .arg("--recordings")
        .arg(dir.join("recordings-shards"))
        .output()
        .unwrap());
    ok(neurogen()
        .args(["reproduce", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(dir.join("one"))
        .arg("--recordings")
        .arg(dir.join("recordings-one"))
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
    let rrd = crate::common::rrd::Rrd::read(&dir.join("recordings-shards/env2-g02.rrd"));
    assert!(rrd.entity_paths().contains("/after/robot") && rrd.entity_paths().contains("/fitness/run_2"));
}

#[test]
fn shards_and_reports_refuse_bad_input() {
    let dir = temp_dir("studies-bad");
    let config = study(&dir);
    for shard in ["0/0", "4/3", "0/2", "x"] {
        let out = dir.join(format!("shard-{}", shard.replace('/', "-")));
        let o = neurogen()
            .args(["reproduce", "--config"])
            .arg(&config)
            .args(["--shard", shard, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "--shard {shard}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("--shard"));
        assert!(!out.exists(), "--shard {shard} wrote nothing");
    }
    let o = neurogen()
        .args(["reproduce", "--config"])
        .arg(&config)
        .args(["--run-index", "8", "--out"])
        .arg(dir.join("ri"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));

    // A study run in two halves, one with another seed: not one study.
    let half = |i: &str, seed: &str| {
        neurogen()
            .args(["reproduce", "--config"])
            .arg(&config)
            .args(["--shard", i, "--seed", seed, "--out"])
            .arg(dir.join("mixed"))
            .output()
            .unwrap()
    };
    ok(half("1/2", "3"));
    ok(half("2/2", "4"));
    let report = |dirs: &[PathBuf]| {
        neurogen()
            .args(["report", "--config"])
            .arg(&config)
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
    ok(neurogen()
        .args(["reproduce", "--config"])
        .arg(&config)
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
    ok(neurogen()
        .args(["reproduce", "--config"])
        .arg(&config)
        .args(["--run-index", "5", "--out"])
        .arg(dir.join("elsewhere"))
        .output()
        .unwrap());
    ok(report(&[dir.join("whole"), dir.join("elsewhere")]));
    assert!(dir.join("report/report.md").is_file());
}
