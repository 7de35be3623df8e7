//! What the subcommands share: the settings and the sinks their flags describe, checked once; the
//! evaluation threads; the progress bar.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use indicatif::{ProgressBar, ProgressStyle};

use crate::cli::{CrossoverArg, ExperimentArgs, ModeArg, MutationArg, RecordArgs};
use crate::error::InputError;
use crate::log::Sinks;
use crate::spec::{EnvironmentSource, Settings};

pub const AVOIDER_GENOME: &str = include_str!("../../assets/genomes/avoider.json");

/// The settings an experiment's flags describe: defaults, then `--config`, then the flags.
pub fn settings_from(args: &ExperimentArgs) -> Result<Settings, InputError> {
    let mut layers = Vec::new();
    if let Some(path) = &args.config {
        let text = crate::error::read_text(path)?;
        let origin = path.display().to_string();
        layers.push((origin.clone(), Settings::parse_layer(&text, &origin)?));
    }
    let mut flags = toml::Table::new();
    let mut ga = toml::Table::new();
    let set = |t: &mut toml::Table, k: &str, v: toml::Value| {
        t.insert(k.to_string(), v);
    };
    if let Some(v) = &args.name {
        set(&mut flags, "name", v.clone().into());
    }
    if let Some(v) = &args.env {
        set(&mut flags, "environment", v.clone().into());
    }
    if let Some(m) = args.mode {
        let name = match m {
            ModeArg::ObstacleAvoidance => "obstacle_avoidance",
            ModeArg::Modular => "modular",
        };
        set(&mut flags, "mode", name.into());
    }
    if let Some(v) = &args.tables {
        let abs = std::fs::canonicalize(v).unwrap_or_else(|_| v.clone());
        set(&mut flags, "tables", abs.display().to_string().into());
    }
    if let Some(v) = args.seed {
        set(&mut flags, "seed", toml::Value::Integer(v as i64));
    }
    for (k, v) in
        [("population", args.population), ("generations", args.generations), ("life_steps", args.life_steps)]
    {
        if let Some(v) = v {
            if v < 0 {
                return Err(flag_error(&format!("--{}", k.replace('_', "-")), "a number 0 or more"));
            }
            set(&mut ga, k, toml::Value::Integer(v));
        }
    }
    if let Some(c) = args.crossover {
        let name = match c {
            CrossoverArg::OnePoint => "one_point",
            CrossoverArg::Eir => "eir",
        };
        set(&mut ga, "crossover", name.into());
    }
    if let Some(m) = args.mutation {
        let name = match m {
            MutationArg::Reset => "reset",
            MutationArg::Creep => "creep",
        };
        set(&mut ga, "mutation", name.into());
    }
    if let Some(p) = args.crossover_probability {
        set(&mut ga, "crossover_probability", toml::Value::Float(p));
    }
    if let Some(p) = args.mutation_probability {
        set(&mut ga, "mutation_probability", toml::Value::Float(p));
    }
    if !ga.is_empty() {
        flags.insert("ga".into(), ga.into());
    }
    if let Some(list) = &args.sensors {
        if list.iter().any(|v| *v < 0) {
            return Err(flag_error("--sensors", "sensor numbers 0..7"));
        }
        let mut sensors = toml::Table::new();
        sensors.insert(
            "used".into(),
            toml::Value::Array(list.iter().map(|v| toml::Value::Integer(*v)).collect()),
        );
        flags.insert("sensors".into(), sensors.into());
    }
    if !flags.is_empty() {
        layers.push(("command-line flags".to_string(), flags));
    }
    let mut settings = Settings::from_layers(&layers)?;
    // Named after its environment (and mode) when those come from flags and no name does.
    if args.name.is_none() && (args.env.is_some() || args.mode.is_some()) {
        let env = match &settings.environment {
            EnvironmentSource::Named(e) => {
                Path::new(e).file_stem().map_or_else(|| e.clone(), |s| s.to_string_lossy().into_owned())
            }
            EnvironmentSource::Inline(spec) => spec.name.clone(),
        };
        settings.name = if settings.is_modular() { format!("{env}-modular") } else { env };
    }
    Ok(settings)
}

fn flag_error(flag: &str, expected: &str) -> InputError {
    InputError::Field { file: "command line".into(), field: flag.into(), expected: expected.into() }
}

/// The sinks the flags name; `default_save` when they name none.
pub fn sinks_from(args: &RecordArgs, default_save: PathBuf) -> anyhow::Result<Sinks> {
    let mut sinks = Sinks { save: args.save.clone(), spawn: args.spawn, connect: args.connect.clone() };
    if sinks.is_empty() {
        sinks.save = Some(default_save);
    }
    sinks.validate()?;
    Ok(sinks)
}

pub fn progress_bar(len: u64, prefix: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("{prefix} [{bar:30}] gen {pos}/{len} {msg} ({elapsed})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(prefix.to_string());
    bar
}

/// The evaluation threads: `threads` of them, or one per core for 0. Results never depend on how
/// many there are.
pub fn thread_pool(threads: usize) -> anyhow::Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("evaluate-{i}"))
        .build()
        .context("cannot start the evaluation threads")
}
