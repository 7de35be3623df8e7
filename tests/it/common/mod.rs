//! Helpers shared by the integration tests.

#[path = "../../common/sims.rs"]
mod sims;
pub use sims::*;

/// A fresh temporary folder under the target directory.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The binary under test: this build's, or `NEUROGEN_TEST_BIN` (another build, to show that a
/// test fails there).
pub fn neurogen() -> std::process::Command {
    let bin = std::env::var_os("NEUROGEN_TEST_BIN").unwrap_or_else(|| env!("CARGO_BIN_EXE_neurogen").into());
    std::process::Command::new(bin)
}

/// Runs `cmd`, which must succeed (its stderr shown when it does not); its stdout.
pub fn run_ok(cmd: &mut std::process::Command) -> String {
    let o = cmd.output().expect("run neurogen");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Runs `cmd`, which must be refused as bad input (exit code 2); its stderr.
pub fn refused(cmd: &mut std::process::Command) -> String {
    let o = cmd.output().expect("run neurogen");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    err
}

/// The column `name` of a CSV file's text (no quoted commas), its header line first.
pub fn column(csv: &str, name: &str) -> Vec<String> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i =
        header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    lines.map(|l| l.split(',').nth(i).unwrap().to_string()).collect()
}

pub mod rrd;
