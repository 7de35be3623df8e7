//! A study's report, from its run folders wherever they were run: `report.md` and `report.csv`
//! (fitness at the report's generations, mean and spread over the runs; the best individual tested
//! over fresh lives), the figures, and with `--recordings` one recording per experiment. Every
//! run's folder must hold the finished, whole run the study gives it, or the report says which
//! does not, before anything is written.

mod claims;
mod figure;
mod markdown;
mod passage;
mod recording;
mod runs;
mod unit;
mod write;

pub use markdown::md_text;
pub use recording::{close as close_recording, open as open_recording, send_run};
pub use runs::{expected_sim, read_run, read_unit, seed_of};
pub use unit::{ExperimentReport, experiment_report};
pub use write::{build, check_outputs, write_report};
