//! A run killed with SIGKILL and resumed ends with the very files an uninterrupted run writes.

use std::time::{Duration, Instant};

use crate::common::{neurogen, temp_dir};

const RUN: [&str; 8] =
    ["--env", "env3", "--seed", "21", "--generations", "60", "--no-recording", "--threads"];

#[cfg(unix)]
#[test]
fn a_killed_run_resumes_to_identical_results() {
    let dir = temp_dir("resume");
    let (whole, killed) = (dir.join("whole"), dir.join("killed"));
    let status = neurogen().args(["evolve", "--out"]).arg(&whole).args(RUN).arg("2").status().unwrap();
    assert!(status.success());

    // The same run, killed once its checkpoint has passed generation 5.
    let mut child = neurogen()
        .args(["evolve", "--out"])
        .arg(&killed)
        .args(RUN)
        .arg("1")
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    let at = loop {
        let cp = std::fs::read_to_string(killed.join("checkpoint.json")).ok();
        let next = cp
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["next_generation"].as_u64());
        if let Some(n) = next.filter(|n| *n >= 5) {
            break n;
        }
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it could be killed");
        assert!(Instant::now() < deadline, "no checkpoint past generation 5");
        std::thread::sleep(Duration::from_millis(5));
    };
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(!killed.join("best.json").exists(), "killed before the end (checkpoint at generation {at})");

    let o = neurogen()
        .args(["evolve", "--resume"])
        .arg(&killed)
        .args(["--no-recording", "--threads", "2"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("resuming at generation"));
    for f in ["stats.csv", "best.json", "population.csv", "settings.toml"] {
        let a = std::fs::read(whole.join(f)).unwrap();
        let b = std::fs::read(killed.join(f)).unwrap();
        assert!(a == b, "{f} differs after a kill at generation {at} and a resume");
    }
    assert!(!killed.join("checkpoint.json").exists(), "a finished run leaves no checkpoint");

    // A finished run cannot be resumed; the error says why.
    let o = neurogen().args(["evolve", "--resume"]).arg(&killed).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("checkpoint"));
}

#[test]
fn an_output_folder_that_cannot_be_written_is_a_clear_error() {
    let dir = temp_dir("unwritable");
    std::fs::write(dir.join("a-file"), "not a folder").unwrap();
    let o = neurogen()
        .args(["evolve", "--generations", "1", "--no-recording", "--out"])
        .arg(dir.join("a-file").join("run"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--out") && err.contains("a-file is a file"), "{err}");
    assert!(!err.contains("panicked"));
}

/// What a checkpoint and the statistics log keep must read back to the bit: a last-digit slip in
/// one mean made a resumed run's stats.csv differ now and then.
#[test]
fn checkpointed_numbers_read_back_to_the_bit() {
    use neurogen::rng::{Stream, stream};
    use rand::Rng;
    let mut rng = stream(7, &[Stream::Test as u64, 900]);
    for _ in 0..20_000 {
        let x: f64 = rng.random::<f64>() * 10f64.powi(rng.random_range(-3..3));
        let y: f32 = rng.random::<f32>() * 2.0 - 1.0;
        let text = serde_json::to_string(&(x, y)).unwrap();
        let (x2, y2): (f64, f32) = serde_json::from_str(&text).unwrap();
        assert_eq!((x.to_bits(), y.to_bits()), (x2.to_bits(), y2.to_bits()), "{text}");
    }
}

/// Killed after the last generation but before stats.csv and best.json: the checkpoint is still
/// there, and the resumed run ends with the very files of an uninterrupted one. The run is stopped
/// in-process at that moment by the engine's test hook, as a kill would stop it.
#[test]
fn a_run_killed_between_its_last_generation_and_its_last_files_resumes() {
    use neurogen::run::{RunFolder, RunKind, RunPlan, run_one};
    use neurogen::spec::Settings;
    let dir = temp_dir("resume-late");
    let (whole, killed) = (dir.join("whole"), dir.join("killed"));
    let status = neurogen().args(["evolve", "--out"]).arg(&whole).args(RUN).arg("2").status().unwrap();
    assert!(status.success());

    // The same run (its resolved settings rerun it bit for bit), stopped where a kill would be.
    let text = std::fs::read_to_string(whole.join("settings.toml")).unwrap();
    let settings = Settings::from_layers(&[(
        "settings.toml".into(),
        Settings::parse_layer(&text, "settings.toml").unwrap(),
    )])
    .unwrap();
    let sim = neurogen::sim::Sim::from_settings(settings).unwrap();
    let pool = neurogen::ga::thread_pool(2).unwrap();
    let logger = neurogen::log::Logger::disabled();
    let kill =
        || -> anyhow::Result<()> { anyhow::bail!("killed between the last generation and the last files") };
    let plan = RunPlan {
        kind: RunKind::Single,
        logger: &logger,
        replay_every: None,
        bar: indicatif::ProgressBar::hidden(),
        before_last_files: Some(&kill),
        on_generation: None,
    };
    let stopped = run_one(&sim, &pool, &RunFolder::create(&killed).unwrap(), &plan, None);
    assert!(stopped.is_err_and(|e| e.to_string().contains("killed between")));
    assert!(!killed.join("best.json").exists() && killed.join("checkpoint.json").exists());

    let o = neurogen().args(["evolve", "--resume"]).arg(&killed).args(["--no-recording"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["stats.csv", "best.json", "population.csv", "settings.toml"] {
        assert!(
            std::fs::read(whole.join(f)).unwrap() == std::fs::read(killed.join(f)).unwrap(),
            "{f} differs"
        );
    }
    assert!(!killed.join("checkpoint.json").exists() && !killed.join(".history.jsonl").exists());
}

/// A run folder written before each algorithm's settings had their own section of `[ga]`
/// (`fixtures/old-map-elites-run`: MAP-Elites, stopped after its last generation, its
/// `settings.toml` flat and its checkpoint's digest that text's) resumes, ends with the files of a
/// fresh run of its settings, and is still a run of those settings.
#[test]
fn a_run_folder_of_the_older_flat_settings_resumes() {
    let fixture =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/it/fixtures/old-map-elites-run");
    let dir = temp_dir("resume-flat");
    let (old, fresh) = (dir.join("old"), dir.join("fresh"));
    std::fs::create_dir_all(&old).unwrap();
    for entry in std::fs::read_dir(&fixture).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, old.join(path.file_name().unwrap())).unwrap();
    }
    let flat = std::fs::read_to_string(old.join("settings.toml")).unwrap();
    assert!(flat.contains("\ndescriptors = [\"speed\", \"clearance\"]\n") && !flat.contains("[ga."));

    let o = neurogen().args(["evolve", "--resume"]).arg(&old).arg("--no-recording").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("resuming at generation"));
    let o = neurogen()
        .args(["evolve", "--no-recording", "--config"])
        .arg(fixture.join("settings.toml"))
        .arg("--out")
        .arg(&fresh)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["stats.csv", "best.json", "population.csv", "archive.csv", "archive.npz"] {
        assert!(std::fs::read(old.join(f)).unwrap() == std::fs::read(fresh.join(f)).unwrap(), "{f} differs");
    }
    assert_eq!(std::fs::read_to_string(old.join("settings.toml")).unwrap(), flat, "the folder's own");
    assert!(std::fs::read_to_string(fresh.join("settings.toml")).unwrap().contains("\n[ga.map_elites]\n"));

    // Relived from its files, and judged a run of the same settings (run again, not refused).
    let o = neurogen()
        .args(["replay", "--run"])
        .arg(&old)
        .args(["--cell", "0", "--save"])
        .arg(dir.join("cell.rrd"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = neurogen()
        .args(["evolve", "--no-recording", "--config"])
        .arg(fixture.join("settings.toml"))
        .arg("--out")
        .arg(&old)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
