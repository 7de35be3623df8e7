//! Command-line arguments, turned once into validated configurations.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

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
    /// Reproduce the paper's Table 2: every experiment, its replications, recordings, a report
    /// (report.md, report.csv) and figures (SVG and PNG).
    Reproduce(ReproduceArgs),
    /// The report of a study (report.md, report.csv, figures, recordings) from its run folders,
    /// wherever they were run (`reproduce --shard`): checked to belong to the study.
    Report(ReportArgs),
    /// Replay one individual step by step into a recording: from a run folder by generation and
    /// rank, or from a genome file; in any environment, from a given or random pose.
    Replay(ReplayArgs),
    /// Test genomes: each lives many lives in each environment from the same seeded random poses;
    /// a table of fitness, kills, blocked moves and recharges (printed, and as CSV and Markdown).
    Test(TestArgs),
    /// Compare runs or studies side by side: fitness against generations or evaluations (each
    /// group's mean and spread over its runs) and their champions tested on the same lives.
    Compare(CompareArgs),
    /// Export a genome's controller to run on a robot: one C99 file and its header, computing as
    /// the simulator does, from the robot's raw sensor readings to its action and wheel speeds.
    Export(ExportArgs),
    /// Print robot-steps per second per core and evaluations per second for env1-3.
    Bench(BenchArgs),
    /// A web page of a study's output, a run folder or a folder of recordings: the report's table
    /// and figures, and each recording in Rerun's web viewer (built in), for any static web host.
    Share(ShareArgs),
    /// Serve a folder (one `share` wrote) on localhost for a quick look in a browser.
    Serve(ServeArgs),
    /// A gRPC server that accepts a recording and discards it: the tests' stand-in for a viewer.
    #[command(hide = true, name = "viewer-standin")]
    ViewerStandin {
        #[arg(long)]
        port: u16,
    },
}

/// Where a recording goes. Any combination; `evolve` saves to recordings/<name>.rrd when none is given.
#[derive(Args, Debug, Default, Clone)]
pub struct RecordArgs {
    /// Save the recording to this .rrd file.
    #[arg(long, value_name = "PATH.rrd")]
    pub save: Option<PathBuf>,
    /// Start a Rerun viewer (`rerun` on PATH) and stream to it.
    #[arg(long)]
    pub spawn: bool,
    /// Stream to a running viewer (default URL rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = crate::log::DEFAULT_CONNECT_URL)]
    pub connect: Option<String>,
    #[command(flatten)]
    pub web: WebArgs,
}

/// `--serve-web`: the run watched in a browser, served from this machine.
#[derive(Args, Debug, Default, Clone)]
pub struct WebArgs {
    /// Serve Rerun's web viewer and the recording from this machine (localhost): open the printed
    /// URL in a browser, here or through an SSH tunnel of both ports. A browser that joins late
    /// gets the whole recording so far; after the run, serving goes on until Ctrl-C.
    #[arg(long)]
    pub serve_web: bool,
    /// With --serve-web: the web viewer's port.
    #[arg(long, value_name = "PORT", requires = "serve_web", default_value_t = crate::log::DEFAULT_WEB_PORT, value_parser = port_value)]
    pub web_port: u16,
    /// With --serve-web: the recording stream's port (gRPC).
    #[arg(long, value_name = "PORT", requires = "serve_web", default_value_t = crate::log::DEFAULT_GRPC_PORT, value_parser = port_value)]
    pub grpc_port: u16,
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
    #[arg(long, value_name = "NAME|FILE", value_parser = env_value)]
    pub env: Option<String>,
    /// obstacle-avoidance (Set 1) or modular (Set 2; needs a lamp and a charging area, as env1).
    #[arg(long, value_enum)]
    pub mode: Option<Mode>,
    /// Folder with wall.sam, round.sam, small.sam and light.sam (default: the built-in tables).
    #[arg(long, value_name = "DIR")]
    pub tables: Option<PathBuf>,
    /// Seed of every random draw of the run (0 to 2^63 - 1).
    #[arg(long, value_parser = seed_value, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// Individuals per generation (Table 1: 100).
    #[arg(long, allow_negative_numbers = true, value_parser = whole_value)]
    pub population: Option<i64>,
    /// Generations bred after the random one (Table 1: 100).
    #[arg(long, allow_negative_numbers = true, value_parser = whole_value)]
    pub generations: Option<i64>,
    /// The maximum life, in steps (the paper: 500).
    #[arg(long = "life-steps", allow_negative_numbers = true, value_parser = whole_value)]
    pub life_steps: Option<i64>,
    /// The sensors that feed the net, e.g. 0,1,2,3,4,5 (the others are frozen).
    #[arg(long, value_delimiter = ',', value_name = "LIST", allow_negative_numbers = true)]
    pub sensors: Option<Vec<i64>>,
    /// The crossover operator (Table 1: one-point).
    #[arg(long, value_enum)]
    pub crossover: Option<CrossoverKind>,
    /// The mutation operator (Table 1: reset).
    #[arg(long, value_enum)]
    pub mutation: Option<MutationKind>,
    /// Crossover probability.
    #[arg(long = "pc", value_name = "P", allow_negative_numbers = true)]
    pub crossover_probability: Option<f64>,
    /// Mutation probability per gene.
    #[arg(long = "pm", value_name = "P", allow_negative_numbers = true)]
    pub mutation_probability: Option<f64>,
}

#[derive(Args, Debug)]
pub struct EvolveArgs {
    #[command(flatten)]
    pub experiment: ExperimentArgs,
    /// Worker threads for evaluation (0: one per core; at most 1024). Results do not depend on it.
    #[arg(long, default_value_t = 0, value_parser = threads_value, allow_negative_numbers = true)]
    pub threads: usize,
    /// Output folder (default: runs/<name>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue a run that was stopped (killed, or Ctrl-C) from its folder's last checkpoint: the
    /// results are those the uninterrupted run would have had. Its settings are the folder's own,
    /// so no experiment flag goes with it.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["ExperimentArgs", "out", "replace"])]
    pub resume: Option<PathBuf>,
    /// Overwrite a run of other settings in the output folder (without it, such a folder is
    /// refused).
    #[arg(long)]
    pub replace: bool,
    #[command(flatten)]
    pub record: RecordArgs,
    /// Record nothing (no default recordings/<name>.rrd).
    #[arg(long, conflicts_with_all = ["save", "spawn", "connect", "serve_web", "replay_every"])]
    pub no_recording: bool,
    /// Also replay the best of every Nth generation into the recording.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1_000_000), allow_negative_numbers = true)]
    pub replay_every: Option<u64>,
}

#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// A run's output folder (from `evolve`): replays one of its individuals (by default the last
    /// generation's best; of a MAP-Elites run, its champion's elite in the archive).
    #[arg(long, value_name = "DIR", conflicts_with = "genome", required_unless_present = "genome")]
    pub run: Option<PathBuf>,
    /// With --run: the generation (default: the last).
    #[arg(long, requires = "run", conflicts_with = "genome", allow_negative_numbers = true)]
    pub generation: Option<usize>,
    /// With --run: the rank in that generation, 0 = best (default 0).
    #[arg(long, requires = "run", conflicts_with = "genome", allow_negative_numbers = true, value_parser = index_value)]
    pub rank: Option<usize>,
    /// With --run of a MAP-Elites run: the elite of archive cell N (archive.csv's `cell`), its own
    /// evaluated life.
    #[arg(long, value_name = "N", requires = "run", conflicts_with_all = ["genome", "generation", "rank", "all", "ranks"], allow_negative_numbers = true, value_parser = index_value)]
    pub cell: Option<usize>,
    /// With --run: every individual of the generation, all in one view, each exactly as evaluated.
    #[arg(long, requires = "run", conflicts_with_all = ["genome", "rank", "ranks", "pose", "seed", "env", "steps"])]
    pub all: bool,
    /// With --run: the individuals ranked A to B (both included, 0 = best) of the generation, all in
    /// one view, each exactly as evaluated.
    #[arg(long, value_name = "A..B", value_parser = ranks_value, requires = "run", conflicts_with_all = ["genome", "rank", "pose", "seed", "env", "steps"], allow_negative_numbers = true)]
    pub ranks: Option<RanksArg>,
    /// A genome file (JSON with `genes`, as best.json). One in a run's folder is relived under
    /// that run's settings, unless --config is given.
    #[arg(long, value_name = "FILE")]
    pub genome: Option<PathBuf>,
    /// Settings for a --genome replay (default: the built-in defaults); a --run replay uses the run's.
    #[arg(long, value_name = "FILE", conflicts_with = "run")]
    pub config: Option<PathBuf>,
    /// Environment: env1, env2, env3 or a file (default: the run's, or the settings').
    #[arg(long, value_name = "NAME|FILE", value_parser = env_value)]
    pub env: Option<String>,
    /// Start pose `x_mm,y_mm,heading_deg` (default: the individual's own start in its generation
    /// for --run, else a random collision-free pose from --seed).
    #[arg(long, value_name = "X,Y,DEG", value_parser = pose_value, allow_hyphen_values = true)]
    pub pose: Option<PoseArg>,
    /// Seed of the random pose and of sensor noise (default: the run's evaluation, or 1).
    #[arg(long, value_parser = seed_value, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// Life steps (default: the settings' life_steps; 1 to 1000000).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1_000_000), allow_negative_numbers = true)]
    pub steps: Option<u64>,
    /// With --run: life K of the individual's evaluation, exactly as lived there (0 = the first;
    /// `evaluation.lives` per training environment, environment by environment; default 0)
    #[arg(long, value_name = "K", requires = "run", conflicts_with_all = ["all", "ranks", "genome", "pose", "seed", "env"], allow_negative_numbers = true)]
    pub life: Option<usize>,
    /// A log of a run on a real robot (CSV: step, ir0..ir7 raw counts, optionally action and
    /// x_mm, y_mm, heading_deg; docs/usage.md): relived through --genome's net step by step, each
    /// step where the robot's action is not the net's marked in the events.
    #[arg(long, value_name = "FILE.csv", requires = "genome", conflicts_with_all = ["run", "pose", "seed", "steps", "life"])]
    pub log: Option<PathBuf>,
    #[command(flatten)]
    pub record: RecordArgs,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// A genome file (JSON with `genes`, as best.json). One in a run's folder is exported under
    /// that run's settings, unless --config is given.
    #[arg(long, value_name = "FILE", conflicts_with = "run")]
    pub genome: Option<PathBuf>,
    /// A run's output folder: its best.json, under the run's settings.
    #[arg(long, value_name = "DIR")]
    pub run: Option<PathBuf>,
    /// Settings for a --genome file (default: the built-in defaults); a --run uses its own.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Where neurogen_controller.h, .c and .onnx go.
    #[arg(long, value_name = "DIR", default_value = "export")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Run folders (each with its settings.toml), folders of runs (a study's unit: run_1, run_2,
    /// ...) or a study's output (a group per unit): each is a group, its runs its spread.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// The figure's x axis: generations, or individuals evaluated (the population times the
    /// generations so far).
    #[arg(long, value_enum, default_value = "generations")]
    pub against: Against,
    /// Test lives per champion in its own environment, from the poses `neurogen test --seed`
    /// draws (1 to 100000).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=100_000), allow_negative_numbers = true)]
    pub lives: u64,
    /// Seed of the test lives' start poses (and sensor noise): the same lives for every champion
    /// of one environment.
    #[arg(long, default_value_t = 1, value_parser = seed_value, allow_negative_numbers = true)]
    pub seed: u64,
    /// Where compare.md, compare.csv and compare-fitness.svg/png go.
    #[arg(long, value_name = "DIR", default_value = "comparison")]
    pub out: PathBuf,
    /// Worker threads (0: one per core; at most 1024). Results do not depend on it.
    #[arg(long, default_value_t = 0, value_parser = threads_value, allow_negative_numbers = true)]
    pub threads: usize,
}

/// What `compare`'s figure (and a study's `side_by_side`) draws fitness against.
#[derive(clap::ValueEnum, serde::Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Against {
    /// The generation.
    Generations,
    /// The individuals evaluated so far: the population times the generations lived.
    Evaluations,
}

#[derive(Args, Debug)]
pub struct TestArgs {
    /// A genome file (JSON with `genes`, as best.json) to test; several compare side by side. One
    /// in a run's folder is tested under that run's settings, unless --config is given.
    #[arg(long = "genome", value_name = "FILE")]
    pub genomes: Vec<PathBuf>,
    /// A run's output folder: its best.json, under the run's settings. Several may be given.
    #[arg(long = "run", value_name = "DIR")]
    pub runs: Vec<PathBuf>,
    /// Environments: env1, env2, env3 or files, comma-separated (default: each genome's own).
    #[arg(long, value_delimiter = ',', value_name = "LIST", value_parser = env_value)]
    pub env: Option<Vec<String>>,
    /// Each genome in every environment its settings train in (`environment` and
    /// `evaluation.environments`), as its run evaluated it
    #[arg(long, conflicts_with = "env")]
    pub as_evaluated: bool,
    /// Lives per genome and environment (1 to 100000).
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=100_000), allow_negative_numbers = true)]
    pub lives: u64,
    /// Seed of the start poses (and sensor noise): the same poses for every genome.
    #[arg(long, default_value_t = 1, value_parser = seed_value, allow_negative_numbers = true)]
    pub seed: u64,
    /// Settings for the --genome files (default: the built-in defaults); a --run uses its own.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Where test.md, test.csv and lives.csv go.
    #[arg(long, value_name = "DIR", default_value = "test-results")]
    pub out: PathBuf,
    /// With a recording: only each genome's K worst lives in each environment.
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..), allow_negative_numbers = true)]
    pub worst: Option<u64>,
    /// Worker threads (0: one per core; at most 1024). Results do not depend on it.
    #[arg(long, default_value_t = 0, value_parser = threads_value, allow_negative_numbers = true)]
    pub threads: usize,
    /// Record the lives (nothing is recorded without one of these).
    #[command(flatten)]
    pub record: RecordArgs,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Seconds to measure each figure for (above 0, at most 3600).
    #[arg(long, default_value_t = 1.0, value_parser = seconds_value, allow_negative_numbers = true)]
    pub seconds: f64,
    /// Repetitions; the median is printed (1 to 1000).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=1000), allow_negative_numbers = true)]
    pub repeats: u64,
    /// Only these figures (default: all).
    #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
    pub only: Option<Vec<BenchPart>>,
    /// Only live this many whole lives of the avoider in env2 on one thread and print the steps:
    /// the workload for `valgrind --tool=callgrind` instruction counts per robot-step.
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub profile_lives: Option<usize>,
}

/// The figures `neurogen bench` prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchPart {
    /// Robot-steps per second on one core and evaluations per second, env1-3.
    Steps,
    /// One generation on 1 thread against every core.
    Parallel,
    /// A whole `evolve` with `--save` against `--no-recording`.
    Recording,
    /// The whole default `reproduce`: wall time and peak memory.
    Reproduce,
    /// One generation under `[evaluation]`: cost against lives x environments.
    Evaluation,
    /// The maze task (Kheperax's standard maze): robot-steps per second per core.
    Maze,
}

/// A study: its file and the flags that change its runs. Every share of a study (`--shard`,
/// `--run-index`) and its report take the same.
#[derive(Args, Debug, Clone, Default)]
pub struct StudyArgs {
    /// A study file (default: the built-in assets/experiments/table2.toml, the paper's Table 2).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Only these experiments, by name (e.g. set1-env2,set2-env1-modular).
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub experiments: Option<Vec<String>>,
    /// Replications per experiment (1 to 1000).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1000), allow_negative_numbers = true)]
    pub replications: Option<u64>,
    /// Seed of the first replication (replication r uses seed + r).
    #[arg(long, value_parser = seed_value, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// For a quicker look: generations per run (the report's generations past it are left out).
    #[arg(long, allow_negative_numbers = true)]
    pub generations: Option<usize>,
    /// For a quicker look: individuals per generation.
    #[arg(long, allow_negative_numbers = true, value_parser = index_value)]
    pub population: Option<usize>,
}

#[derive(Args, Debug)]
pub struct ReproduceArgs {
    #[command(flatten)]
    pub study: StudyArgs,
    /// Output folder: per-run outputs, report.md, report.csv, figures/.
    #[arg(long, value_name = "DIR", default_value = "reproduction")]
    pub out: PathBuf,
    /// Where the recordings go, one per experiment (default: OUT/recordings, where the report
    /// links them).
    #[arg(long, value_name = "DIR")]
    pub recordings: Option<PathBuf>,
    /// Worker threads for evaluation (0: one per core; at most 1024).
    #[arg(long, default_value_t = 0, value_parser = threads_value, allow_negative_numbers = true)]
    pub threads: usize,
    /// Run over run folders of other settings, replacing them (without it, such folders are
    /// refused before any run).
    #[arg(long, conflicts_with_all = ["list", "report_only"])]
    pub replace: bool,
    /// Also start a viewer and stream every experiment to it.
    #[arg(long)]
    pub spawn: bool,
    /// Also stream every experiment to a running viewer.
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = crate::log::DEFAULT_CONNECT_URL)]
    pub connect: Option<String>,
    #[command(flatten)]
    pub web: WebArgs,
    /// Print the study's runs, one a line (tab-separated): index, experiment, replication, folder,
    /// title with the grid cell; run nothing.
    #[arg(long, conflicts_with_all = ["shard", "run_index", "report_only"])]
    pub list: bool,
    /// Run only shard I of N (1 <= I <= N): the runs whose index is I - 1 modulo N, each into its
    /// folder, with neither recording nor report.
    #[arg(long, value_name = "I/N", value_parser = shard_value, conflicts_with_all = ["run_index", "report_only"], allow_negative_numbers = true)]
    pub shard: Option<ShardArg>,
    /// Run only run K (its index from --list).
    #[arg(long, value_name = "K", conflicts_with = "report_only", allow_negative_numbers = true)]
    pub run_index: Option<usize>,
    /// Build the report, figures and recordings from the run folders under --out; run nothing.
    #[arg(long)]
    pub report_only: bool,
}

#[derive(Args, Debug)]
pub struct ShareArgs {
    /// A study's output (report.md, figures/, recordings/), a run folder (settings.toml,
    /// stats.csv, best.json) or a folder of .rrd recordings.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// The folder to write (default: DIR-web beside DIR).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also show this recording (repeatable): a run folder's recording lives elsewhere
    /// (recordings/NAME.rrd by default).
    #[arg(long, value_name = "FILE.rrd")]
    pub recording: Vec<PathBuf>,
    /// Replace --out if it is a folder `share` wrote before.
    #[arg(long)]
    pub replace: bool,
    /// Leave out, with a note, what share refuses otherwise: a link that leads out of DIR, a
    /// FIFO or device, an .rrd that is not a whole recording.
    #[arg(long)]
    pub skip_unsafe: bool,
}

#[derive(Args, Debug)]
pub struct ServeArgs {
    /// The folder to serve: one `neurogen share` wrote (it has index.html).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// The port on localhost.
    #[arg(long, default_value_t = 8000, value_parser = port_value)]
    pub port: u16,
}

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// The study's file and flags, as its runs were given them (`--experiments` reports only those).
    #[command(flatten)]
    pub study: StudyArgs,
    /// The folders that hold the study's run folders (`EXPERIMENT/run_R/`), e.g. one per machine
    /// (default: reproduction). A run is taken from the first that has it.
    #[arg(value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where report.md, report.csv and figures/ go (default: the first DIR).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Where the recordings go, one per experiment (default: OUT/recordings, where the report
    /// links them).
    #[arg(long, value_name = "DIR")]
    pub recordings: Option<PathBuf>,
}

use crate::ga::MAX_THREADS;
use crate::spec::{CrossoverKind, MAX_SEED, Mode, MutationKind};

fn seed_value(text: &str) -> Result<u64, String> {
    match text.trim().parse::<u64>() {
        Ok(v) if v <= MAX_SEED => Ok(v),
        Ok(v) => Err(format!("a seed from 0 to {MAX_SEED} (2^63 - 1), not {v}")),
        Err(_) => Err(format!("a whole number from 0 to {MAX_SEED}, not `{text}`")),
    }
}

/// A whole number (its range is checked with the settings, which name it).
fn whole_value(text: &str) -> Result<i64, String> {
    text.trim().parse().map_err(|_| format!("a whole number, not `{text}`"))
}

/// A count or an index: a whole number, 0 or more (its range is checked with the settings).
fn index_value(text: &str) -> Result<usize, String> {
    text.trim().parse().map_err(|_| format!("a whole number, 0 or more, not `{text}`"))
}

/// One environment's name or file: never empty (`--env ''`, or `env1,,env2` in a list).
fn env_value(text: &str) -> Result<String, String> {
    if text.trim().is_empty() {
        return Err(
            "an environment (env1, env2, env3, env4 or an environment file's path), not an empty name".into(),
        );
    }
    Ok(text.to_string())
}

fn port_value(text: &str) -> Result<u16, String> {
    match text.parse::<u16>() {
        Ok(p) if p >= 1 => Ok(p),
        _ => Err(format!("a TCP port from 1 to 65535, not `{text}`")),
    }
}

fn threads_value(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(v) if v <= MAX_THREADS => Ok(v),
        _ => Err(format!("a number of threads from 0 (one per core) to {MAX_THREADS}, not `{text}`")),
    }
}

fn seconds_value(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 3600.0 => Ok(v),
        _ => Err(format!("a number of seconds above 0 and at most 3600, not `{text}`")),
    }
}

/// `--pose x_mm,y_mm,heading_deg`: three finite numbers, the heading within one turn either way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseArg {
    pub x_mm: f32,
    pub y_mm: f32,
    pub heading_deg: f32,
}

fn pose_value(text: &str) -> Result<PoseArg, String> {
    let v: Vec<Option<f32>> =
        text.split(',').map(|p| p.trim().parse::<f32>().ok().filter(|v| v.is_finite())).collect();
    match v[..] {
        [Some(x_mm), Some(y_mm), Some(heading_deg)] if heading_deg.abs() <= 360.0 => {
            Ok(PoseArg { x_mm, y_mm, heading_deg })
        }
        _ => Err(format!("three finite numbers x_mm,y_mm,heading_deg (heading -360 to 360), not `{text}`")),
    }
}

/// `--ranks A..B`: ranks A to B, both included, A <= B.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RanksArg {
    pub first: usize,
    pub last: usize,
}

fn ranks_value(text: &str) -> Result<RanksArg, String> {
    let bad = || format!("two ranks A..B with A <= B (0 = best), not `{text}`");
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    match (a.trim().parse::<usize>(), b.trim().parse::<usize>()) {
        (Ok(first), Ok(last)) if first <= last => Ok(RanksArg { first, last }),
        _ => Err(bad()),
    }
}

/// `--shard I/N`: shard I (from 1) of N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShardArg {
    pub index: usize,
    pub count: usize,
}

fn shard_value(text: &str) -> Result<ShardArg, String> {
    let bad = || format!("I/N with 1 <= I <= N (shard I of N), not `{text}`");
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    match (i.trim().parse::<usize>(), n.trim().parse::<usize>()) {
        (Ok(index), Ok(count)) if index >= 1 && index <= count => Ok(ShardArg { index, count }),
        _ => Err(bad()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_ranks_and_poses_are_parsed_and_checked() {
        assert_eq!(shard_value("2/3"), Ok(ShardArg { index: 2, count: 3 }));
        for bad in ["0/0", "4/3", "0/3", "1", "a/b", "1/0"] {
            assert!(shard_value(bad).is_err(), "{bad}");
        }
        assert_eq!(ranks_value("3..7"), Ok(RanksArg { first: 3, last: 7 }));
        for bad in ["7..3", "3", "a..b", "..4"] {
            assert!(ranks_value(bad).is_err(), "{bad}");
        }
        assert_eq!(pose_value("500,-20.5,90"), Ok(PoseArg { x_mm: 500.0, y_mm: -20.5, heading_deg: 90.0 }));
        assert!(pose_value("500,200,1e30").is_err(), "a heading of many turns is refused");
        for bad in ["5,10", "1,2,3,4", "1,nan,2", "1,inf,2", "a,b,c"] {
            assert!(pose_value(bad).is_err(), "{bad}");
        }
    }
}
