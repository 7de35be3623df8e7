//! Command-line arguments, turned once into validated configurations.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

#[derive(Parser, Debug)]
#[command(name = "neurogen", version, about = "Evolve neural controllers for a simulated Khepera robot", long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Evolve a controller: writes settings.toml, stats.csv and best.json to the output folder.
    Evolve(EvolveArgs),
    /// Sensor tables: fit the analytic model to real .sam tables and write the default tables.
    Tables {
        #[command(subcommand)]
        command: TablesCommand,
    },
    /// Print robot-steps per second per core and evaluations per second for env1-3.
    Bench(BenchArgs),
}

#[derive(Subcommand, Debug)]
pub enum TablesCommand {
    /// Fit the model to wall.sam, round.sam, small.sam and light.sam in --real; write the model and
    /// the tables it generates to --out (the project's defaults live in assets/sensors).
    Fit {
        #[arg(long, value_name = "DIR")]
        real: PathBuf,
        #[arg(long, value_name = "DIR", default_value = "assets/sensors")]
        out: PathBuf,
    },
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum CrossoverArg {
    OnePoint,
    Eir,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum MutationArg {
    Reset,
    Creep,
}

/// Settings that change the experiment; each overrides the config file, which overrides the defaults.
#[derive(Args, Debug, Default, Clone)]
pub struct ExperimentArgs {
    /// An experiment settings file (TOML), e.g. a run's settings.toml to rerun it.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Experiment name (names the output folder).
    #[arg(long)]
    pub name: Option<String>,
    /// Environment: env1, env2, env3, or a path to an environment file.
    #[arg(long, value_name = "NAME|FILE")]
    pub env: Option<String>,
    /// Folder with wall.sam, round.sam, small.sam and light.sam (default: the built-in tables).
    #[arg(long, value_name = "DIR")]
    pub tables: Option<PathBuf>,
    #[arg(long)]
    pub seed: Option<u64>,
    #[arg(long)]
    pub population: Option<i64>,
    #[arg(long)]
    pub generations: Option<i64>,
    #[arg(long = "life-steps")]
    pub life_steps: Option<i64>,
    /// The sensors that feed the net, e.g. 0,1,2,3,4,5 (the others are frozen).
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub sensors: Option<Vec<i64>>,
    #[arg(long, value_enum)]
    pub crossover: Option<CrossoverArg>,
    #[arg(long, value_enum)]
    pub mutation: Option<MutationArg>,
    /// Crossover probability.
    #[arg(long = "pc", value_name = "P")]
    pub crossover_probability: Option<f64>,
    /// Mutation probability per gene.
    #[arg(long = "pm", value_name = "P")]
    pub mutation_probability: Option<f64>,
}

#[derive(Args, Debug)]
pub struct EvolveArgs {
    #[command(flatten)]
    pub experiment: ExperimentArgs,
    /// Worker threads for evaluation (0: one per core). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Output folder (default: runs/<name>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Seconds to measure each figure for.
    #[arg(long, default_value_t = 1.0)]
    pub seconds: f64,
    /// Repetitions; the median is printed.
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
}
