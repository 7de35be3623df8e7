//! What the subcommands share: the settings and the sinks their flags describe, checked once; the
//! evaluation threads; the progress bar.

use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};

use crate::brain::{Genome, GenomeFile};
use crate::cli::{ExperimentArgs, RecordArgs, WebArgs};
use crate::error::{InputError, Origin};
use crate::log::{Sinks, WebServe};
use crate::spec::Settings;

/// The settings an experiment's flags describe: defaults, then `--config`, then the flags. A run
/// the flags do not name is named after what it is ([`derived_name`]).
pub fn settings_from(args: &ExperimentArgs) -> Result<Settings, InputError> {
    let mut layers = Vec::new();
    let mut config = None;
    if let Some(path) = &args.config {
        let text = crate::error::read_text(path)?;
        let origin = Origin::from(path.as_path());
        let layer = Settings::parse_layer(&text, &origin)?;
        config = Some(layer.clone());
        layers.push((origin, layer));
    }
    let flags = flags_layer(args)?;
    if !flags.is_empty() {
        layers.push((Origin::Flags, flags));
    }
    let mut settings = Settings::from_layers(&layers).map_err(name_the_flag)?;
    let config_names = config.as_ref().is_some_and(|c| c.contains_key("name"));
    if args.name.is_none() && !config_names {
        settings.name = derived_name(args, config.as_ref(), &settings);
    }
    Ok(settings)
}

/// The genome file at `path`, checked against the settings it is relived under
/// ([`genome_settings`]), those settings, and the run's folder it is in.
pub fn genome_with_settings<'a>(
    path: &'a Path,
    config: Option<&Path>,
) -> Result<(Settings, Genome, Option<&'a Path>), InputError> {
    let (settings, folder) = genome_settings(path, config)?;
    let genome = GenomeFile::load(path)?.genome_for(&path.display().to_string(), &settings)?;
    Ok((settings, genome, folder))
}

/// The settings to relive the genome file at `path` under: its run's (a best.json in a run
/// folder, unless `--config` is given), else the defaults and `--config`; and the run's folder.
pub fn genome_settings<'a>(
    path: &'a Path,
    config: Option<&Path>,
) -> Result<(Settings, Option<&'a Path>), InputError> {
    let folder = path.parent().filter(|d| config.is_none() && d.join(crate::run::SETTINGS_FILE).is_file());
    let settings = match folder {
        Some(dir) => crate::run::settings_of(dir)?,
        None => {
            settings_from(&ExperimentArgs { config: config.map(Path::to_path_buf), ..Default::default() })?
        }
    };
    Ok((settings, folder))
}

/// The settings each experiment flag sets, by its dotted path.
const FLAG_OF_SETTING: [(&str, &str); 14] = [
    ("name", "--name"),
    ("environment", "--env"),
    ("mode", "--mode"),
    ("tables", "--tables"),
    ("seed", "--seed"),
    ("ga.population", "--population"),
    ("ga.generations", "--generations"),
    ("ga.life_steps", "--life-steps"),
    ("sensors.used", "--sensors"),
    ("sensors", "--sensors"),
    ("ga.crossover", "--crossover"),
    ("ga.mutation", "--mutation"),
    ("ga.crossover_probability", "--pc"),
    ("ga.mutation_probability", "--pm"),
];

/// An error in the flags' layer, told as the flag's: `command line: field `--population`: ...`.
pub fn name_the_flag(e: InputError) -> InputError {
    match e {
        InputError::Field { file: Origin::Flags, field, expected } => {
            let flag = FLAG_OF_SETTING.iter().find(|(path, _)| *path == field).map(|(_, f)| f.to_string());
            InputError::Field { file: Origin::CommandLine, field: flag.unwrap_or(field), expected }
        }
        InputError::Syntax { file: Origin::Flags, message } => {
            InputError::Syntax { file: Origin::CommandLine, message }
        }
        other => other,
    }
}

/// The experiment flags as a settings layer.
fn flags_layer(args: &ExperimentArgs) -> Result<toml::Table, InputError> {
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
        set(&mut flags, "mode", spelt(m));
    }
    if let Some(v) = &args.tables {
        let abs = std::fs::canonicalize(v).unwrap_or_else(|_| v.clone());
        set(&mut flags, "tables", abs.display().to_string().into());
    }
    if let Some(v) = args.seed {
        // At most 2^63 - 1 (the flag's parser): a TOML integer.
        set(&mut flags, "seed", toml::Value::Integer(v as i64));
    }
    for (k, v) in
        [("population", args.population), ("generations", args.generations), ("life_steps", args.life_steps)]
    {
        if let Some(v) = v {
            if v < 0 {
                return Err(InputError::flag(
                    &format!("--{}", k.replace('_', "-")),
                    format!("a number 0 or more, not {v}"),
                ));
            }
            set(&mut ga, k, toml::Value::Integer(v));
        }
    }
    if let Some(c) = args.crossover {
        set(&mut ga, "crossover", spelt(c));
    }
    if let Some(m) = args.mutation {
        set(&mut ga, "mutation", spelt(m));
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
        if let Some(v) = list.iter().find(|v| **v < 0) {
            return Err(InputError::flag("--sensors", format!("sensor numbers 0..7, not {v}")));
        }
        let mut sensors = toml::Table::new();
        sensors.insert(
            "used".into(),
            toml::Value::Array(list.iter().map(|v| toml::Value::Integer(*v)).collect()),
        );
        flags.insert("sensors".into(), sensors.into());
    }
    Ok(flags)
}

/// A flag's value (one of the settings' own enums) as a settings file spells it
/// (`obstacle_avoidance`).
fn spelt(value: impl serde::Serialize) -> toml::Value {
    // A unit variant serialises to its name; were it ever refused, the settings would refuse the
    // text, naming the flag.
    toml::Value::try_from(value).unwrap_or_else(|e| toml::Value::String(e.to_string()))
}

/// A flag's value as the command line spells it (`one-point`), for a run's name.
fn as_typed(value: impl clap::ValueEnum) -> Option<String> {
    value.to_possible_value().map(|v| v.get_name().to_string())
}

/// The name of a run that neither `--name` nor its `--config` names: what it is, so that runs of
/// other settings get folders and recordings of their own. The environment (and `-modular`), or
/// the config file's name when it sets more than those; then one word for each flag that changes
/// the run: `env3`, `env1-modular`, `hidden-env3`, `env2-seed5-pop50`, `env2-tables-khepera`.
pub fn derived_name(args: &ExperimentArgs, config: Option<&toml::Table>, settings: &Settings) -> String {
    let mut parts = Vec::new();
    let number = |prefix: &str, v: Option<i64>| v.map(|v| format!("{prefix}{v}"));
    parts.extend(
        [
            number("seed", args.seed.map(|v| v as i64)),
            number("pop", args.population),
            number("gen", args.generations),
            number("life", args.life_steps),
        ]
        .into_iter()
        .flatten(),
    );
    if let Some(list) = &args.sensors {
        parts.push(format!("sensors{}", list.iter().map(i64::to_string).collect::<Vec<_>>().join("")));
    }
    parts.extend(args.crossover.and_then(as_typed));
    parts.extend(args.mutation.and_then(as_typed));
    parts.extend(args.crossover_probability.map(|p| format!("pc{p}")));
    parts.extend(args.mutation_probability.map(|p| format!("pm{p}")));
    if let Some(dir) = &args.tables {
        let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.clone());
        parts.push(format!("tables-{}", dir.file_name().map_or("dir".into(), |n| n.to_string_lossy())));
    }
    let file = args.config.as_deref().zip(config);
    crate::spec::derived_name(file, args.env.is_some() || args.mode.is_some(), settings, parts)
}

/// `text` as a name that can name a folder and a file ([`crate::spec::file_name`]).
pub fn file_name(text: &str) -> String {
    crate::spec::file_name(text)
}

/// The sinks the flags name; `default_save` when they name none (`--serve-web` alone saves too:
/// the browser's view is gone when serving stops, the file stays).
pub fn sinks_from(args: &RecordArgs, default_save: PathBuf) -> anyhow::Result<Sinks> {
    let mut sinks =
        Sinks { save: args.save.clone(), spawn: args.spawn, connect: args.connect.clone(), web: None };
    if sinks.is_empty() {
        sinks.save = Some(default_save);
    }
    sinks.validate()?;
    sinks.web = web_server(&args.web)?;
    Ok(sinks)
}

/// The web viewer's servers `--serve-web` asks for, started (before any work: a taken port is
/// refused at once), with the URL to open printed.
pub fn web_server(args: &WebArgs) -> anyhow::Result<Option<WebServe>> {
    if !args.serve_web {
        return Ok(None);
    }
    let web = WebServe::start(args.web_port, args.grpc_port)?;
    eprintln!(
        "neurogen: watch in a browser: {} (from another machine: ssh -L {p}:localhost:{p} -L {g}:localhost:{g} HOST, \
         then the same URL)",
        web.viewer_url(),
        p = args.web_port,
        g = args.grpc_port
    );
    Ok(Some(web))
}

/// After a run that completed, a web viewer's servers go on serving what was recorded until
/// Ctrl-C; a stopped run (Ctrl-C already) ends at once.
pub fn keep_serving(web: Option<&WebServe>) {
    use std::sync::atomic::Ordering;
    let Some(web) = web else { return };
    if crate::run::INTERRUPTED.load(Ordering::SeqCst) {
        return;
    }
    serving();
    eprintln!("neurogen: the run is done; still serving it at {}: Ctrl-C to stop", web.viewer_url());
    until_interrupted();
}

/// Waits for Ctrl-C (or SIGTERM), looking every 100 ms: the servers serve from threads of their
/// own, and stop when dropped after this returns.
pub fn until_interrupted() {
    while !crate::run::INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst) {
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
}

/// From here on the process only serves (`--serve-web` after its run, `serve`): Ctrl-C stops the
/// serving, and says so.
pub fn serving() {
    crate::run::catch_interrupt();
    crate::run::SERVING.store(true, std::sync::atomic::Ordering::SeqCst);
}

/// A run's progress bar over `len` generations, `prefix` naming the run. Off a terminal (a
/// cluster's log, a pipe) it draws nothing: [`Progress`] writes lines there instead.
pub fn progress_bar(len: u64, prefix: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("{prefix} [{bar:30}] gen {pos}/{len} {msg} ({elapsed})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(prefix.to_string());
    bar
}

/// How one run shows life: its bar on a terminal; elsewhere, where a bar draws nothing, a line at
/// each tenth of its generations (at least 10 apart) once `LINE_SECS` have passed since the last
/// line (a run of a few seconds says nothing until it ends), then one when it ends.
pub struct Progress {
    pub bar: ProgressBar,
    name: String,
    /// The generations between two lines off a terminal; None on a terminal.
    every: Option<usize>,
    last: usize,
    started: std::time::Instant,
    /// When the last line was written.
    said: std::sync::Mutex<std::time::Instant>,
}

/// The least time between two lines of a run's progress off a terminal.
const LINE_SECS: f64 = 5.0;

/// Whether generation `g` of `0..=last` gets a line, `every` generations apart, `since_secs`
/// after the last line.
fn line_due(g: usize, every: usize, last: usize, since_secs: f64) -> bool {
    g > 0 && g.is_multiple_of(every) && g < last && since_secs >= LINE_SECS
}

impl Progress {
    /// The progress of run `name` over generations 0..=`last`.
    pub fn new(last: usize, name: &str) -> Progress {
        use std::io::IsTerminal as _;
        let every = (!std::io::stderr().is_terminal()).then(|| last.div_ceil(10).max(10));
        let bar = if every.is_some() { ProgressBar::hidden() } else { progress_bar(last as u64 + 1, name) };
        let now = std::time::Instant::now();
        Progress { bar, name: name.to_string(), every, last, started: now, said: std::sync::Mutex::new(now) }
    }

    /// What the engine calls after each generation: off a terminal, a line every `every`.
    pub fn line(&self, r: &crate::ga::GenerationReport<'_>) -> std::ops::ControlFlow<()> {
        let g = r.stats.generation;
        let Some(every) = self.every else { return std::ops::ControlFlow::Continue(()) };
        let Ok(mut said) = self.said.lock() else { return std::ops::ControlFlow::Continue(()) };
        if line_due(g, every, self.last, said.elapsed().as_secs_f64()) {
            *said = std::time::Instant::now();
            eprintln!(
                "{}: generation {g} of {}, best {:.3} mean {:.3} ({:.1} s)",
                self.name,
                self.last,
                r.stats.best,
                r.stats.mean,
                self.started.elapsed().as_secs_f64()
            );
        }
        std::ops::ControlFlow::Continue(())
    }

    /// Says `line` above the bar on a terminal, or as a line of the log elsewhere.
    pub fn say(&self, line: &str) {
        if self.every.is_some() { eprintln!("{line}") } else { self.bar.println(line) }
    }

    /// The run's end: its bar gives way to its line.
    pub fn done(&self, summary: &str) {
        self.bar.finish_and_clear();
        eprintln!("{}: done in {:.1} s: {summary}", self.name, self.started.elapsed().as_secs_f64());
    }
}

/// `3 spinning, 1 stuck`, in the order the causes first came; `none` for none.
pub fn tally(kills: &[&str]) -> String {
    let mut causes: Vec<(&str, usize)> = Vec::new();
    for k in kills {
        match causes.iter_mut().find(|c| c.0 == *k) {
            Some(c) => c.1 += 1,
            None => causes.push((k, 1)),
        }
    }
    if causes.is_empty() {
        return "none".into();
    }
    causes.iter().map(|(k, n)| format!("{n} {k}")).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::{CrossoverKind, Mode, MutationKind};
    use clap::ValueEnum;

    #[test]
    fn a_long_run_says_a_line_at_each_tenth_once_time_has_passed() {
        // 1000 generations: a line at 100, 200, …, 900, when 5 s have passed since the last.
        assert!(line_due(100, 100, 1000, 6.0) && line_due(900, 100, 1000, 5.0));
        assert!(!line_due(150, 100, 1000, 60.0), "between tenths");
        assert!(!line_due(200, 100, 1000, 1.0), "too soon after the last line");
        assert!(!line_due(1000, 100, 1000, 60.0) && !line_due(0, 100, 1000, 60.0), "the end says its own");
    }

    /// Every value a flag takes is the setting's own, spelt as the settings file spells it.
    fn each_reads_back<T>()
    where
        T: ValueEnum + serde::Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug,
    {
        for v in T::value_variants() {
            assert_eq!(&spelt(v.clone()).try_into::<T>().unwrap(), v);
        }
    }

    #[test]
    fn flags_take_the_settings_own_values() {
        each_reads_back::<Mode>();
        each_reads_back::<CrossoverKind>();
        each_reads_back::<MutationKind>();
        assert_eq!(spelt(Mode::ObstacleAvoidance), toml::Value::String("obstacle_avoidance".into()));
        assert_eq!(as_typed(CrossoverKind::IsoLine).as_deref(), Some("iso-line"));
    }
}
