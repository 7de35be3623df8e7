//! The subcommands, each taking its arguments, validating them once, and running.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use indicatif::{ProgressBar, ProgressStyle};

use crate::cli::{BenchArgs, CrossoverArg, EvolveArgs, ExperimentArgs, MutationArg, TablesCommand};
use crate::error::InputError;
use crate::ga::{self, GenerationReport, Observer};
use crate::output::{self, GenomeFile, RunFolder};
use crate::sensors::{KindModel, SamTable, SensorModel, SensorTables};
use crate::settings::{EnvironmentSource, Settings};
use crate::sim::Sim;

pub const AVOIDER_GENOME: &str = include_str!("../assets/genomes/avoider.json");

/// The settings an experiment's flags describe: defaults, then `--config`, then the flags.
pub fn settings_from(args: &ExperimentArgs) -> Result<Settings, InputError> {
    let mut layers = Vec::new();
    if let Some(path) = &args.config {
        let text = std::fs::read_to_string(path).map_err(|e| InputError::Read {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        let origin = path.display().to_string();
        layers.push((origin.clone(), Settings::parse_layer(&text, &origin)?));
    }
    let mut flags = toml::Table::new();
    let mut ga = toml::Table::new();
    let set = |t: &mut toml::Table, k: &str, v: toml::Value| {
        t.insert(k.to_string(), v);
    };
    // The experiment is named after its environment unless named explicitly.
    let env_name = args.env.as_ref().map(|e| {
        Path::new(e).file_stem().map_or_else(|| e.clone(), |s| s.to_string_lossy().into_owned())
    });
    if let Some(v) = args.name.as_ref().or(env_name.as_ref()) {
        set(&mut flags, "name", v.clone().into());
    }
    if let Some(v) = &args.env {
        set(&mut flags, "environment", v.clone().into());
    }
    if let Some(v) = &args.tables {
        let abs = std::fs::canonicalize(v).unwrap_or_else(|_| v.clone());
        set(&mut flags, "tables", abs.display().to_string().into());
    }
    if let Some(v) = args.seed {
        set(&mut flags, "seed", toml::Value::Integer(v as i64));
    }
    for (k, v) in [
        ("population", args.population),
        ("generations", args.generations),
        ("life_steps", args.life_steps),
    ] {
        if let Some(v) = v {
            if v < 0 {
                return Err(flag_error(
                    &format!("--{}", k.replace('_', "-")),
                    "a number 0 or more",
                ));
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
    Settings::from_layers(&layers)
}

fn flag_error(flag: &str, expected: &str) -> InputError {
    InputError::Field {
        file: "command line".into(),
        field: flag.into(),
        expected: expected.into(),
    }
}

/// The sensor tables the settings name.
pub fn load_tables(settings: &Settings) -> Result<SensorTables, InputError> {
    let s = &settings.sensors;
    if settings.tables == "builtin" {
        SensorTables::builtin(s.distance_lookup)
    } else {
        SensorTables::from_dir(
            Path::new(&settings.tables),
            s.angle_index,
            s.distance_lookup,
        )
    }
}

/// The simulator the settings describe, with the environment written inline into the settings so
/// that they are a complete record of the experiment.
pub fn build_sim(mut settings: Settings) -> Result<Sim, InputError> {
    let env = settings.environment_spec()?;
    let tables = load_tables(&settings)?;
    settings.environment = EnvironmentSource::Inline(env.clone());
    Sim::new(settings, env, tables)
}

/// Shows progress on a terminal and can be stopped.
struct Progress {
    bar: ProgressBar,
}

impl Observer for Progress {
    fn generation(&mut self, r: &GenerationReport<'_>) -> ControlFlow<()> {
        self.bar.set_message(format!(
            "best {:.3}  mean {:.3}",
            r.stats.best, r.stats.mean
        ));
        self.bar.inc(1);
        ControlFlow::Continue(())
    }
}

fn progress_bar(len: u64, prefix: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) =
        ProgressStyle::with_template("{prefix} [{bar:30}] gen {pos}/{len} {msg} ({elapsed})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(prefix.to_string());
    bar
}

pub fn thread_pool(threads: usize) -> anyhow::Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("evaluate-{i}"))
        .build()
        .context("cannot start the evaluation threads")
}

pub fn evolve(args: EvolveArgs) -> anyhow::Result<ExitCode> {
    let settings = settings_from(&args.experiment)?;
    let sim = build_sim(settings)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(&sim.settings.name));
    let pool = thread_pool(args.threads)?;
    let folder = RunFolder::create(&out)?;
    folder.write(output::SETTINGS_FILE, &sim.settings.to_toml())?;

    let started = Instant::now();
    let bar = progress_bar(sim.settings.ga.generations as u64 + 1, &sim.settings.name);
    let mut progress = Progress { bar };
    let evolution = pool.install(|| ga::evolve(&sim, &mut progress));
    progress.bar.finish();

    folder.write(output::STATS_FILE, &output::stats_csv(&evolution.history))?;
    if let Some(last) = evolution.history.last() {
        let ga = &sim.settings.ga;
        let champion = pool.install(|| {
            ga::select_champion(
                &sim,
                &evolution.last,
                ga.final_candidates,
                ga.final_test_lives,
            )
        });
        folder.write(
            output::BEST_FILE,
            &output::best_json(&champion, last.generation, &sim.settings.name),
        )?;
        eprintln!(
            "{}: {} generations in {:.1} s; last generation best {:.4}, mean {:.4}; final best (rank {}) {:.4} over {} test lives, {} killed; outputs in {}",
            sim.settings.name,
            evolution.history.len(),
            started.elapsed().as_secs_f64(),
            last.best,
            last.mean,
            champion.rank,
            champion.test_mean_fitness,
            ga.final_test_lives,
            champion.test_kills,
            out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

pub fn tables(command: TablesCommand) -> anyhow::Result<ExitCode> {
    match command {
        TablesCommand::Fit { real, out } => {
            let load = |name: &str| -> Result<SamTable, InputError> {
                let path = real.join(format!("{name}.sam"));
                let text = std::fs::read_to_string(&path).map_err(|e| InputError::Read {
                    path: path.clone(),
                    reason: e.to_string(),
                })?;
                let t = SamTable::parse(&text, &path.display().to_string())?;
                for w in &t.warnings {
                    eprintln!("neurogen: warning: {w}");
                }
                if t.nsensors != crate::sensors::NUM_SENSORS {
                    return Err(InputError::Line {
                        file: path.display().to_string(),
                        line: 1,
                        message: format!("{} sensors: expected 8", t.nsensors),
                    });
                }
                Ok(t)
            };
            let names = ["wall", "round", "small", "light"];
            let real_tables = names.map(load);
            let mut fitted = Vec::new();
            for (name, table) in names.iter().zip(real_tables) {
                let table = table?;
                let started = Instant::now();
                let model = KindModel::fit(&table);
                let err = model.rms_error(&table);
                println!(
                    "{name:>5}: rms error {err:6.1} of 1023 ({:.1} %), decay {:.2} mm, shape {:.2}, lobe {:.1} deg, offset {:.3}, ceiling {:.3} ({:.1} s)",
                    100.0 * err / 1023.0,
                    model.decay_mm,
                    model.shape,
                    model.lobe_deg,
                    model.offset,
                    model.ceiling,
                    started.elapsed().as_secs_f64()
                );
                fitted.push(model);
            }
            let [wall, round, small, light]: [KindModel; 4] = fitted
                .try_into()
                .map_err(|_| anyhow::anyhow!("four models expected"))?;
            let model = SensorModel {
                wall,
                round,
                small,
                light,
            };
            std::fs::create_dir_all(&out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            let header = "# The analytic sensor model fitted to real Khepera tables by `neurogen tables fit`;\n\
                          # the .sam files beside it are what it predicts. See docs/model.md.\n";
            output::write_atomic(
                &out.join("model.toml"),
                (header.to_string() + &toml::to_string(&model)?).as_bytes(),
            )?;
            for (name, m) in
                names
                    .iter()
                    .zip([&model.wall, &model.round, &model.small, &model.light])
            {
                output::write_atomic(
                    &out.join(format!("{name}.sam")),
                    m.to_table().to_sam_string().as_bytes(),
                )?;
            }
            println!(
                "wrote model.toml and {} to {}",
                names.map(|n| format!("{n}.sam")).join(", "),
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub fn bench(args: BenchArgs) -> anyhow::Result<ExitCode> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "neurogen bench: {cores} cores; median of {} runs of {:.1} s each",
        args.repeats, args.seconds
    );
    let avoider: GenomeFile = serde_json::from_str(AVOIDER_GENOME)?;
    let avoider = avoider.genome("<builtin avoider.json>")?;
    for env in ["env1", "env2", "env3"] {
        let mut settings = Settings::defaults()?;
        settings.environment = EnvironmentSource::Named(env.into());
        let sim = build_sim(settings)?;
        // Robot-steps per second on one core: whole lives of the hand-made avoider, which lives all
        // 500 steps, so every stage of the step (kill check included) is timed.
        let mut steps_per_sec = Vec::new();
        for rep in 0..args.repeats.max(1) {
            let started = Instant::now();
            let mut steps = 0usize;
            let mut i = 0u64;
            while started.elapsed().as_secs_f64() < args.seconds {
                let mut rng = crate::rng::stream(rep as u64, &[crate::rng::Stream::Test as u64, i]);
                steps += ga::evaluate(&sim, &avoider, &mut rng, 0)
                    .outcome
                    .steps_lived;
                i += 1;
            }
            steps_per_sec.push(steps as f64 / started.elapsed().as_secs_f64());
        }
        // Evaluations per second: a Table 1 population bred for a few generations, on every core.
        let pool = thread_pool(0)?;
        let genomes = evolved_population(&sim, &pool);
        let mut evals_per_sec = Vec::new();
        let (mut lived, mut lives) = (0usize, 0usize);
        for rep in 0..args.repeats.max(1) {
            let started = Instant::now();
            let mut evals = 0usize;
            let mut g = 0;
            while started.elapsed().as_secs_f64() < args.seconds {
                let pop =
                    pool.install(|| ga::evaluate_population(&sim, &genomes, 1000 + rep * 1000 + g));
                evals += pop.len();
                lived += pop.iter().map(|e| e.outcome.steps_lived).sum::<usize>();
                lives += pop.len();
                g += 1;
            }
            evals_per_sec.push(evals as f64 / started.elapsed().as_secs_f64());
        }
        println!(
            "{env}: {:>6.2} M robot-steps/s per core (8 IR sensors, avoider genome, 500-step lives); \
             {:>7.0} evaluations/s on {cores} threads (a generation-10 population, {:.0} steps a life on average)",
            median(steps_per_sec) / 1e6,
            median(evals_per_sec),
            lived as f64 / lives.max(1) as f64
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The population after 10 generations of Table 1 evolution: a realistic mix of lives.
fn evolved_population(sim: &Sim, pool: &rayon::ThreadPool) -> Vec<crate::brain::Genome> {
    struct Quiet;
    impl Observer for Quiet {
        fn generation(&mut self, _: &GenerationReport<'_>) -> ControlFlow<()> {
            ControlFlow::Continue(())
        }
    }
    let mut short = Sim::new(
        Settings {
            ga: crate::settings::GaSettings {
                generations: 10,
                ..sim.settings.ga.clone()
            },
            ..sim.settings.clone()
        },
        sim.environment.clone(),
        sim.tables.clone(),
    );
    let evolution = match &mut short {
        Ok(s) => pool.install(|| ga::evolve(s, &mut Quiet)),
        Err(_) => return ga::initial_population(sim.settings.seed, &sim.settings.ga),
    };
    evolution.last.iter().map(|e| e.genome).collect()
}
