//! What the evolution thread tells the logging thread. Each message carries its own time.

use crate::ga::GenerationStats;
use crate::sim::Trajectory;
use crate::spec::{EnvironmentSpec, RobotSettings};

/// One life, step by step, to be logged under its own entity subtree on the `step` timeline.
#[derive(Debug, Clone)]
pub struct Replay {
    /// The entity subtree: `before`, `after`, `generation_010`, `replay`.
    pub label: String,
    /// A title for the text log, e.g. "best of generation 0".
    pub title: String,
    pub generation: Option<usize>,
    pub life: Trajectory,
}

#[derive(Debug, Clone)]
pub enum LogMsg {
    /// The static world and the robot the replays happen in, once at the start.
    World {
        environment: EnvironmentSpec,
        robot: RobotSettings,
    },
    /// One generation's statistics, on the `generation` timeline. `series` names the run when a
    /// recording holds several (e.g. `run_1`); None for a single run.
    Generation {
        series: Option<String>,
        stats: GenerationStats,
        killed: usize,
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
    /// figure: the recording's last run says so).
    GenerationsDone {
        figure: bool,
    },
    /// A line for the event log, at a generation (or static when None).
    Event {
        generation: Option<usize>,
        text: String,
    },
}
