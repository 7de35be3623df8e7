use std::process::ExitCode;

use clap::Parser;
use neurogen::cli::{Cli, Command};
use neurogen::error::InputError;

fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Evolve(args) => neurogen::app::evolve(args),
        Command::Tables { command } => neurogen::app::tables(command),
        Command::Reproduce(args) => neurogen::app::reproduce(args),
        Command::Report(args) => neurogen::app::report(args),
        Command::Replay(args) => neurogen::app::replay(args),
        Command::Test(args) => neurogen::app::test(args),
        Command::Bench(args) => neurogen::app::bench(args),
        Command::ViewerStandin { port } => neurogen::app::viewer_standin(port),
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
