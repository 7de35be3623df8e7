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

pub mod rrd;
