//! The `neurogen` program: the library's command line (`neurogen::run_program`, which the Python
//! package's `neurogen` command runs too).

use std::process::ExitCode;

fn main() -> ExitCode {
    ExitCode::from(neurogen::run_program(std::env::args_os()))
}
