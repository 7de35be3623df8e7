//! The logging thread: it owns the `RecordingStream`, receives messages over a bounded channel, and
//! writes them to every sink. Dropping the sender ends it; joining it drops the stream, which
//! writes the `.rrd` footer.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;

use anyhow::Context as _;
use crossbeam_channel::{Receiver, Sender, bounded};
use rerun::RecordingStream;
use rerun::sink::LogSink;

use super::deferred::{Gate, GateHandle, RrdFile, RrdFileHandle};
use super::draw;
use super::live::{LiveSink, LiveStats};
use super::messages::LogMsg;
use super::precomputed;
use crate::error::InputError;
use crate::settings::RobotSettings;
use crate::sim::EnvironmentSpec;

pub const DEFAULT_CONNECT_URL: &str = rerun::DEFAULT_CONNECT_URL;
/// The recordings' application: blueprints are the viewer's per application.
pub const APPLICATION_ID: &str = "neurogen";
const VIEWER_INSTALL_HINT: &str =
    "install the viewer with `pip install rerun-sdk==0.36.3`, or save with --save FILE.rrd and open it later";
/// While a viewer watches, the generations' series (and the static fitness figure, redrawn whole)
/// go out at most this often: ten updates a second look live, and a fast run's hundreds of
/// generations a second would otherwise be hundreds of chunks, each costing the pipeline its fixed
/// share (`docs/performance.md`).
const LIVE_UPDATE_EVERY: std::time::Duration = std::time::Duration::from_millis(100);
/// Messages sent with [`Logger::send_soon`] (one a generation) are held on the sender's side and go
/// out together at most this often: the logging thread is woken once for them, not once a
/// generation (each wake-up cost it about 10 µs of CPU, 9 ms in a 1000-generation run), and a
/// viewer's updates only go out every `LIVE_UPDATE_EVERY` anyway.
const SEND_HELD_EVERY: std::time::Duration = std::time::Duration::from_millis(50);
/// Without a viewer, the generations' series go to the file in batches of this many.
const FILE_BATCH_GENERATIONS: usize = 250;
/// Messages in flight: a replay is one message, so this bounds memory, not throughput.
const CHANNEL_CAPACITY: usize = 256;

/// Where a recording goes: any of a file, a spawned viewer, a running viewer.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sinks {
    pub save: Option<PathBuf>,
    pub spawn: bool,
    pub connect: Option<String>,
}

impl Sinks {
    pub fn is_empty(&self) -> bool {
        self.save.is_none() && !self.spawn && self.connect.is_none()
    }

    /// Checks what can be checked before the run: the URL's form, the viewer on PATH.
    pub fn validate(&self) -> Result<(), InputError> {
        if self.spawn && !on_path("rerun") {
            return Err(InputError::Field {
                file: "command line".into(),
                field: "--spawn".into(),
                expected: format!("a `rerun` viewer on PATH: {VIEWER_INSTALL_HINT}"),
            });
        }
        if let Some(url) = &self.connect {
            if url.parse::<rerun::external::re_uri::ProxyUri>().is_err() {
                return Err(InputError::Field {
                    file: "command line".into(),
                    field: "--connect".into(),
                    expected: format!("a viewer URL like {DEFAULT_CONNECT_URL}, not `{url}`"),
                });
            }
        }
        if let Some(path) = &self.save {
            if path.extension().is_none_or(|e| e != "rrd") {
                return Err(InputError::Field {
                    file: "command line".into(),
                    field: "--save".into(),
                    expected: format!("a path ending in .rrd, not `{}`", path.display()),
                });
            }
        }
        Ok(())
    }
}

fn on_path(exe: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join(exe).is_file()))
}

/// Starts a viewer from PATH and waits until it listens.
fn spawn_viewer() -> anyhow::Result<String> {
    if !on_path("rerun") {
        anyhow::bail!("--spawn: no `rerun` viewer on PATH; {VIEWER_INSTALL_HINT}");
    }
    let opts = rerun::SpawnOptions { wait_for_bind: true, hide_welcome_screen: true, ..Default::default() };
    let info = rerun::spawn(&opts).map_err(|e| anyhow::anyhow!("--spawn: {e}; {VIEWER_INSTALL_HINT}"))?;
    // spawn() returning Ok does not prove a viewer is up: check that something listens.
    let addr = std::net::SocketAddr::from(([127, 0, 0, 1], info.port));
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(15);
    while std::net::TcpStream::connect_timeout(&addr, std::time::Duration::from_millis(500)).is_err() {
        if std::time::Instant::now() > deadline {
            anyhow::bail!(
                "--spawn: the viewer started but is not listening on {addr} after 15 s; {VIEWER_INSTALL_HINT}"
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
    }
    Ok(format!("rerun+http://{addr}/proxy"))
}

/// Where a recording is written until it is whole: `NAME.rrd.PID.part`, this process's own, so
/// that runs saving to the same name at once (two seeds started side by side) never write into
/// one file; the last to finish leaves its recording under the name.
fn part_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(format!(".{}.part", std::process::id()));
    PathBuf::from(name)
}

/// Messages waiting on the sender's side (see [`SEND_HELD_EVERY`]), and when messages last went.
struct Held {
    msgs: Vec<LogMsg>,
    since: std::time::Instant,
}

impl Held {
    fn new() -> Mutex<Held> {
        Mutex::new(Held { msgs: Vec::new(), since: std::time::Instant::now() })
    }

    /// Hands every held message to the logging thread, in order.
    fn release(&mut self, tx: &Sender<LogMsg>) {
        for msg in self.msgs.drain(..) {
            // A logging thread that died has reported its error through join; drop the message.
            let _ = tx.send(msg);
        }
    }
}

/// A viewer's URL and what became of the messages sent to it.
type ViewerStats = (String, std::sync::Arc<LiveStats>);

pub struct Logger {
    /// None once closed: the logging thread then finishes the recording on its own.
    tx: Mutex<Option<Sender<LogMsg>>>,
    held: Mutex<Held>,
    enabled: bool,
    thread: Option<JoinHandle<anyhow::Result<()>>>,
    sinks: Sinks,
    file: Option<RrdFileHandle>,
    viewers: Option<GateHandle>,
    /// The viewers' delivery counts, reported at the end.
    viewer_stats: std::sync::Arc<Mutex<Vec<ViewerStats>>>,
    opened: bool,
    pub saved_to: Option<PathBuf>,
}

impl Logger {
    /// Starts the logging thread, which builds the stream and sends the blueprint while the caller
    /// goes on, and opens every sink. See [`Logger::prepare`] and [`Logger::open`].
    pub fn start(
        sinks: &Sinks,
        recording_name: &str,
        blueprint: rerun::blueprint::Blueprint,
    ) -> anyhow::Result<Logger> {
        let mut logger = Logger::prepare(sinks, recording_name, blueprint)?;
        logger.open()?;
        Ok(logger)
    }

    /// Starts the logging thread, which builds the stream and sends the blueprint, with nothing
    /// written outside the process: the file's bytes are kept in memory and the viewers' messages
    /// held until [`Logger::open`]. A logger dropped unopened leaves no trace, so a command can
    /// prepare its recording before it has checked its inputs.
    pub fn prepare(
        sinks: &Sinks,
        recording_name: &str,
        blueprint: rerun::blueprint::Blueprint,
    ) -> anyhow::Result<Logger> {
        let mut boxed: Vec<Box<dyn LogSink>> = Vec::new();
        let live = sinks.spawn || sinks.connect.is_some();
        // A file alone with a default blueprint gets it from the assets; the stream then sends none.
        let precomputed = if sinks.save.is_some() && !live { precomputed::lookup(&blueprint) } else { None };
        let blueprint = precomputed.is_none().then_some(blueprint);
        let file = match &sinks.save {
            Some(path) => {
                let (sink, handle) = RrdFile::split(precomputed)
                    .with_context(|| format!("cannot start the recording {}", path.display()))?;
                boxed.push(Box::new(sink));
                Some(handle)
            }
            None => None,
        };
        let viewers = if live {
            let (sink, handle) = Gate::split();
            boxed.push(Box::new(sink));
            Some(handle)
        } else {
            None
        };
        let viewer_stats = std::sync::Arc::new(Mutex::new(Vec::new()));
        let (tx, rx) = bounded(CHANNEL_CAPACITY);
        let recording_name = recording_name.to_string();
        let (save, thread_file, thread_stats) = (sinks.save.clone(), file.clone(), viewer_stats.clone());
        let thread = std::thread::Builder::new()
            .name("rerun-logger".into())
            .spawn(move || {
                yield_to_the_evolution();
                let mut builder =
                    rerun::RecordingStreamBuilder::new(APPLICATION_ID).recording_name(recording_name);
                if let Some(blueprint) = blueprint {
                    builder = builder.with_blueprint(blueprint);
                }
                let rec = builder.set_sinks(boxed).context("cannot start the recording")?;
                rec.set_log_time_enabled(false);
                run(rec, rx, live)?;
                report_viewers(&lock(&thread_stats));
                // The stream is dropped: the footer is written, the file closed.
                if let (Some(path), Some(file)) = (save, thread_file) {
                    if let Some(e) = file.error() {
                        anyhow::bail!("cannot write the recording {}: {e}", part_path(&path).display());
                    }
                    if file.is_open() {
                        // Renamed over an old recording, the new one would be written out by
                        // ext4 before the rename returns (its `auto_da_alloc`): 1-3 ms at the very
                        // end of the run. The old one goes first; the kernel writes the new one
                        // in its own time, and a recording under the name is still whole.
                        let _ = std::fs::remove_file(&path);
                        std::fs::rename(part_path(&path), &path).with_context(|| {
                            format!("cannot move the finished recording to {}", path.display())
                        })?;
                    }
                }
                Ok(())
            })
            .context("cannot start the logging thread")?;
        Ok(Logger {
            tx: Mutex::new(Some(tx)),
            held: Held::new(),
            enabled: true,
            thread: Some(thread),
            sinks: sinks.clone(),
            file,
            viewers,
            viewer_stats,
            opened: false,
            saved_to: sinks.save.clone(),
        })
    }

    /// Opens every sink: starts or connects the viewers, then creates the file's folder and the
    /// file (written as `NAME.rrd.PID.part`, renamed to `NAME.rrd` once its footer is written: a
    /// recording under its own name is whole), and hands them what was logged so far.
    pub fn open(&mut self) -> anyhow::Result<()> {
        if self.opened {
            return Ok(());
        }
        self.opened = true;
        if let Some(gate) = &self.viewers {
            let mut urls = Vec::new();
            if self.sinks.spawn {
                urls.push(spawn_viewer()?);
            }
            if let Some(url) = &self.sinks.connect {
                urls.push(url.clone());
            }
            // Viewers get what they can take: a lagging one misses messages rather than holding
            // up the run, and one that takes nothing at the end is given up on.
            let mut sinks: Vec<Box<dyn LogSink>> = Vec::new();
            for url in urls {
                let uri = url.parse().map_err(|e| anyhow::anyhow!("--connect {url}: {e}"))?;
                let (sink, stats) = LiveSink::new(uri).context("cannot start the viewer connection")?;
                sinks.push(Box::new(sink));
                lock(&self.viewer_stats).push((url, stats));
            }
            gate.open(sinks);
        }
        // The file last: a viewer that could not be started leaves no recording behind.
        if let (Some(path), Some(file)) = (&self.sinks.save, &self.file) {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
            }
            file.open(&part_path(path))
                .with_context(|| format!("cannot write the recording {}", path.display()))?;
        }
        Ok(())
    }

    /// A logger that records nothing: messages are dropped at once, and replays are not computed.
    pub fn disabled() -> Logger {
        Logger {
            tx: Mutex::new(None),
            held: Held::new(),
            enabled: false,
            thread: None,
            sinks: Sinks::default(),
            file: None,
            viewers: None,
            viewer_stats: Default::default(),
            opened: true,
            saved_to: None,
        }
    }

    pub fn is_enabled(&self) -> bool {
        self.enabled
    }

    /// A viewer watches (it was spawned or connected to), so messages are seen as they come.
    pub fn is_live(&self) -> bool {
        self.viewers.is_some()
    }

    /// Queues a message; blocks only while the logging thread is `CHANNEL_CAPACITY` behind. A
    /// message after [`Logger::close`] is dropped. Messages held by [`Logger::send_soon`] go
    /// first: the logging thread sees every message in the order sent.
    pub fn send(&self, msg: LogMsg) {
        let mut held = lock(&self.held);
        let tx = lock(&self.tx);
        if let Some(tx) = tx.as_ref() {
            held.release(tx);
            let _ = tx.send(msg);
        }
        held.since = std::time::Instant::now();
    }

    /// Queues a message that may wait: it goes out with the next [`Logger::send`], with the
    /// others held once `SEND_HELD_EVERY` has passed since messages last went, or at
    /// [`Logger::close`].
    pub fn send_soon(&self, msg: LogMsg) {
        if !self.enabled {
            return;
        }
        let mut held = lock(&self.held);
        if held.since.elapsed() < SEND_HELD_EVERY {
            held.msgs.push(msg);
            return;
        }
        drop(held);
        self.send(msg);
    }

    /// Sends nothing more: the logging thread logs what is queued (held messages too) and
    /// finishes the recording (its footer, the file's rename) while the caller goes on.
    /// [`Logger::finish`] waits for it.
    pub fn close(&self) {
        let mut held = lock(&self.held);
        let mut tx = lock(&self.tx);
        if let Some(tx) = tx.as_ref() {
            held.release(tx);
        }
        drop(tx.take());
    }

    /// Ends the recording: every queued message logged, the stream dropped (the footer written).
    pub fn finish(mut self) -> anyhow::Result<()> {
        self.shutdown()
    }

    fn shutdown(&mut self) -> anyhow::Result<()> {
        self.close();
        match self.thread.take() {
            Some(t) => t.join().map_err(|_| anyhow::anyhow!("the logging thread panicked"))?,
            None => Ok(()),
        }
    }

    pub fn saved_to(&self) -> Option<&Path> {
        self.saved_to.as_deref()
    }
}

impl Drop for Logger {
    fn drop(&mut self) {
        if let Err(e) = self.shutdown() {
            eprintln!("neurogen: recording: {e:#}");
        }
    }
}

/// The recording runs in the CPU the evolution leaves (the gaps between generations and lives):
/// this thread, Rerun's batcher and forwarder which it starts (threads inherit the policy), and a
/// viewer's sending thread with its gRPC runtime run at Linux's idle priority, so they never
/// pre-empt an evaluation thread in mid-generation; the bounded channel keeps them from falling
/// far behind. (With the viewer's threads left at normal priority, as in round 6, a frozen viewer
/// cost the evolution +4.7 % against +2.3 %: `docs/performance.md`, round 7.) The gaps are not
/// free on these virtual machines: a busy loop at this priority still slowed `evolve` by 14-18 %
/// (round 8), so what the recording costs is its CPU time.
pub(super) fn yield_to_the_evolution() {
    #[cfg(target_os = "linux")]
    {
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: a plain system call on the calling thread (pid 0) with a valid parameter.
        // Best effort: if it fails the recording runs at normal priority.
        let _ = unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) };
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Warns about a viewer that missed messages or was given up on at the end.
fn report_viewers(viewers: &[ViewerStats]) {
    use std::sync::atomic::Ordering;
    for (url, stats) in viewers {
        let dropped = stats.dropped.load(Ordering::Relaxed);
        if dropped > 0 {
            eprintln!(
                "neurogen: warning: the viewer at {url} did not keep up: {dropped} messages were not sent to it; \
                 save with --save FILE.rrd to keep everything"
            );
        }
        if stats.abandoned.load(Ordering::SeqCst) {
            eprintln!(
                "neurogen: warning: the viewer at {url} stopped taking data (or was never there): gave up on it \
                 at the end; the run's files and any --save recording are complete"
            );
        }
    }
}

/// What the logging thread keeps between messages.
struct State {
    rec: RecordingStream,
    /// The arena and the robot the replays happen in, from `LogMsg::World`.
    world: Option<(EnvironmentSpec, RobotSettings)>,
    /// The series whose styles are logged.
    styled: Vec<String>,
    /// The replays whose styles were logged with the world.
    styled_replays: Vec<String>,
    curves: draw::FitnessFigure,
    /// A viewer is being streamed to (else only files).
    live: bool,
    pending: Vec<PendingGeneration>,
    /// When a watching viewer was last sent the series and the figure.
    last_live_update: std::time::Instant,
    /// The figure in the recording shows every generation received.
    figure_current: bool,
}

/// One generation's series values and summary, waiting to be sent as columns.
struct PendingGeneration {
    prefix: String,
    generation: i64,
    values: [f64; 3],
    text: String,
}

fn run(rec: RecordingStream, rx: Receiver<LogMsg>, live: bool) -> anyhow::Result<()> {
    draw::log_legend(&rec)?;
    let mut state = State {
        rec,
        world: None,
        styled: Vec::new(),
        styled_replays: Vec::new(),
        curves: draw::FitnessFigure::default(),
        live,
        pending: Vec::new(),
        last_live_update: std::time::Instant::now(),
        figure_current: true,
    };
    let profile = std::env::var_os("NEUROGEN_PROFILE_LOGGER").is_some();
    let mut busy = std::time::Duration::ZERO;
    for msg in rx {
        let started = std::time::Instant::now();
        state.handle(msg)?;
        busy += started.elapsed();
    }
    let started = std::time::Instant::now();
    state.flush_generations()?;
    if !state.figure_current {
        state.log_figure()?;
    }
    // Dropping the last clone of the stream flushes every sink and writes the .rrd footer.
    drop(state);
    if profile {
        eprintln!("logger: {busy:?} handling messages, {:?} closing the recording", started.elapsed());
    }
    Ok(())
}

impl State {
    /// Into the file now what was logged row by row (the statics): the batcher would hold it for
    /// 200 ms, longer than a default run, and it would all be encoded at the end, where the
    /// command waits for it. (A viewer's batcher sends at once anyway, and a flush would wait for
    /// the viewer.)
    fn encode_now(&self) -> anyhow::Result<()> {
        if !self.live {
            self.rec.flush_async()?;
        }
        Ok(())
    }

    fn log_figure(&mut self) -> anyhow::Result<()> {
        self.rec.reset_time();
        self.curves.log(&self.rec)?;
        self.figure_current = true;
        Ok(())
    }

    /// Sends the pending generations: per series, one column chunk of best, mean and worst, and
    /// one of the event log, on the `generation` timeline.
    fn flush_generations(&mut self) -> anyhow::Result<()> {
        let pending = std::mem::take(&mut self.pending);
        let mut prefixes: Vec<&str> = pending.iter().map(|p| p.prefix.as_str()).collect();
        prefixes.dedup();
        for prefix in prefixes {
            let rows: Vec<&PendingGeneration> = pending.iter().filter(|p| p.prefix == prefix).collect();
            let times = || rerun::TimeColumn::new_sequence("generation", rows.iter().map(|p| p.generation));
            self.rec.send_columns(
                prefix,
                [times()],
                rerun::Scalars::new(rows.iter().flat_map(|p| p.values))
                    .columns(std::iter::repeat_n(draw::FITNESS_SERIES.len(), rows.len()))?,
            )?;
            self.rec.send_columns(
                "events",
                [times()],
                rerun::TextLog::update_fields()
                    .with_many_text(rows.iter().map(|p| p.text.clone()))
                    .columns_of_unit_batches()?,
            )?;
        }
        Ok(())
    }

    fn handle(&mut self, msg: LogMsg) -> anyhow::Result<()> {
        let rec = &self.rec;
        match msg {
            LogMsg::World { environment, robot, replays, generations } => {
                rec.reset_time();
                draw::log_world(rec, &environment)?;
                for label in replays {
                    draw::log_replay_styles(rec, &robot, &label)?;
                    self.styled_replays.push(label);
                }
                if let Some(generations) = generations {
                    self.curves.log_frame(rec, generations)?;
                }
                self.world = Some((environment, robot));
                self.encode_now()?;
            }
            LogMsg::Generation { series, stats, killed } => {
                let prefix = match &series {
                    Some(s) => format!("fitness/{s}"),
                    None => "fitness".to_string(),
                };
                if !self.styled.contains(&prefix) {
                    draw::log_series_styles(rec, &prefix, series.as_deref())?;
                    self.styled.push(prefix.clone());
                }
                let text = format!(
                    "{}generation {}: best {:.4}, mean {:.4}, worst {:.4}; {killed} of the population killed; best lived {} steps{}",
                    series.as_ref().map_or(String::new(), |s| format!("{s} ")),
                    stats.generation,
                    stats.best,
                    stats.mean,
                    stats.worst,
                    stats.best_individual.outcome.steps_lived,
                    stats
                        .best_individual
                        .outcome
                        .kill
                        .map_or(String::new(), |k| format!(" (killed: {})", k.name()))
                );
                self.curves.push(series.as_deref(), &stats);
                self.figure_current = false;
                self.pending.push(PendingGeneration {
                    prefix,
                    generation: stats.generation as i64,
                    values: [stats.best, stats.mean, stats.worst],
                    text,
                });
                // A viewer watching gets the generations ten times a second with the figure redrawn
                // whole; a file gets them in batches, and the figure once the run's generations are
                // done (`GenerationsDone`) or at the end.
                if self.live && self.last_live_update.elapsed() >= LIVE_UPDATE_EVERY {
                    self.flush_generations()?;
                    self.log_figure()?;
                    self.last_live_update = std::time::Instant::now();
                } else if self.pending.len() >= FILE_BATCH_GENERATIONS {
                    self.flush_generations()?;
                }
            }
            LogMsg::MeanCurve { generation, best, mean } => {
                const MEAN_OF_RUNS: &str = "fitness/mean_of_runs";
                if !self.styled.iter().any(|s| s == MEAN_OF_RUNS) {
                    draw::log_mean_curve_styles(rec, MEAN_OF_RUNS)?;
                    self.styled.push(MEAN_OF_RUNS.to_string());
                }
                rec.reset_time();
                rec.set_time_sequence("generation", generation as i64);
                rec.log(MEAN_OF_RUNS, &rerun::Scalars::new([best, mean]))?;
            }
            LogMsg::Replay(r) => {
                let (env, robot) =
                    self.world.as_ref().context("a replay was sent before the world it happens in")?;
                let styled = self.styled_replays.contains(&r.label);
                draw::log_replay(rec, env, robot, &r, styled)?;
                self.encode_now()?;
            }
            LogMsg::GenerationsDone { figure } => {
                self.flush_generations()?;
                if figure {
                    self.log_figure()?;
                }
                self.encode_now()?;
            }
            LogMsg::Event { generation, text } => {
                rec.reset_time();
                match generation {
                    Some(g) => {
                        rec.set_time_sequence("generation", g as i64);
                        rec.log("events", &rerun::TextLog::new(text))?;
                    }
                    None => rec.log_static("events/run", &rerun::TextLog::new(text))?,
                }
            }
        }
        Ok(())
    }
}
