//! What the evolution thread tells the logging thread. Each message carries its own time.

use crate::ga::{GeneStats, GenerationStats, Pareto};
use crate::scene::Replay;
use crate::spec::{EnvironmentSpec, RobotSettings};

#[derive(Debug, Clone)]
pub enum LogMsg {
    /// A static world and the robot the replays in it happen with, under `prefix` (`""`: the
    /// recording's only world), once before its replays.
    World {
        prefix: String,
        environment: EnvironmentSpec,
        robot: RobotSettings,
    },
    /// One generation's statistics and genes (with NSGA-II, its objectives too), on the
    /// `generation` timeline. `series` names the run when a recording holds several (e.g.
    /// `run_1`); None for a single run.
    Generation {
        series: Option<String>,
        stats: GenerationStats,
        killed: usize,
        genes: GeneStats,
        pareto: Option<Pareto>,
    },
    /// A mean curve over several runs, on the `generation` timeline.
    MeanCurve {
        generation: usize,
        best: f64,
        mean: f64,
    },
    Replay(Box<Replay>),
    /// A run's generations are all sent: what waits for them goes out now, while the run's final
    /// tests are evaluated, rather than at the end (the series, and with `figure` the fitness
    /// figure and the genome heatmaps: the recording's last run says so).
    GenerationsDone {
        figure: bool,
    },
    /// A line for the event log, at a generation (or static when None).
    Event {
        generation: Option<usize>,
        text: String,
    },
}
