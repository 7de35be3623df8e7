//! A run killed with SIGKILL and resumed ends with the very files an uninterrupted run writes.

mod common;

use std::time::{Duration, Instant};

use common::{neurogen, temp_dir};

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
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("cannot create output folder") && err.contains("a-file"), "{err}");
    assert!(!err.contains("panicked"));
}
