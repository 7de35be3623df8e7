//! What the evolution thread tells the logging thread. Each message carries its own time.

use crate::ga::{GeneStats, GenerationStats, Pareto};
use crate::scene::{ArchiveFrame, ElitePath, Replay};
use crate::spec::EnvironmentSpec;

/// A message to the logging thread: something to draw in the recording.
#[derive(Debug, Clone)]
pub enum LogMsg {
    /// A static world under `prefix` (`""`: the recording's only world), once before its
    /// replays.
    World {
        /// The entity path the world goes under.
        prefix: String,
        /// The environment to draw.
        environment: EnvironmentSpec,
    },
    /// A maze task's walls in the world `prefix`, sent after it.
    MazeWalls {
        /// The world's entity prefix.
        prefix: String,
        /// Every wall, the arena's sides included, from one end to the other.
        walls: Vec<[[f32; 2]; 2]>,
        /// The target a task steers to, its centre and radius in mm.
        target: Option<([f32; 2], f32)>,
    },
    /// One generation's statistics and genes (with NSGA-II, its objectives too), on the
    /// `generation` timeline. `series` names the run when a recording holds several (e.g.
    /// `run_1`); None for a single run.
    Generation {
        /// The run's series name.
        series: Option<String>,
        /// The generation's fitness statistics.
        stats: Box<GenerationStats>,
        /// How many of the generation's lives were killed.
        killed: usize,
        /// The population's gene statistics.
        genes: GeneStats,
        /// The generation in objective space (NSGA-II only).
        pareto: Option<Pareto>,
        /// The archive after the generation (MAP-Elites only).
        archive: Option<Box<ArchiveFrame>>,
    },
    /// MAP-Elites' archive at the end of the run, and the paths of a few of its elites, drawn in
    /// the recording's world.
    FinalArchive {
        /// The archive after the last generation.
        frame: Box<ArchiveFrame>,
        /// The elites' paths.
        elites: Vec<ElitePath>,
    },
    /// A mean curve over several runs, on the `generation` timeline.
    MeanCurve {
        /// The generation.
        generation: usize,
        /// The mean over the runs of their best fitness.
        best: f64,
        /// The mean over the runs of their mean fitness.
        mean: f64,
    },
    /// A life to replay step by step, on the `step` timeline.
    Replay(Box<Replay>),
    /// A run's generations are all sent: what waits for them goes out now, while the run's final
    /// tests are evaluated, rather than at the end (the series, and with `figure` the fitness
    /// figure and the genome heatmaps: the recording's last run says so).
    GenerationsDone {
        /// Whether the fitness figure and the genome heatmaps go out too (the recording's last
        /// run).
        figure: bool,
    },
    /// A line for the event log, at a generation (or static when None).
    Event {
        /// The generation it happened at; None: static.
        generation: Option<usize>,
        /// The line.
        text: String,
    },
}
