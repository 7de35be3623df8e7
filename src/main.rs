//! The `neurogen` program: its command line (`cli`) turned into one checked configuration per
//! subcommand and run (`app`), on the library's model, runs and recordings.

mod app;
mod cli;

use std::process::ExitCode;

use clap::Parser;
use neurogen::error::InputError;

use crate::cli::{Cli, Command};

fn run() -> anyhow::Result<ExitCode> {
    match Cli::parse().command {
        Command::Evolve(args) => app::evolve(args),
        Command::Tables { command } => app::tables(command),
        Command::Reproduce(args) => app::reproduce(args),
        Command::Report(args) => app::report(args),
        Command::Replay(args) => app::replay(args),
        Command::Test(args) => app::test(args),
        Command::Compare(args) => app::compare(args),
        Command::Bench(args) => app::bench(args),
        Command::Share(args) => app::share(args),
        Command::Serve(args) => app::serve(args),
        Command::ViewerStandin { port } => app::viewer_standin(port),
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(code) => code,
        Err(err) => {
            eprintln!("neurogen: {err:#}");
            if err.downcast_ref::<InputError>().is_some() { ExitCode::from(2) } else { ExitCode::FAILURE }
        }
    }
}
