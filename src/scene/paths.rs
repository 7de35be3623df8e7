//! The names a recording is logged under and its layout shows: the timelines and the entity
//! paths, in one place, so that a view always finds what the scene logged.

/// A life's steps: 0 is the start, then one per step lived.
pub const STEP: &str = "step";
/// An evolution's generations, from 0.
pub const GENERATION: &str = "generation";

/// Figure (a) drawn as geometry.
pub const FIGURE: &str = "figure";
/// The fitness series of a run (`fitness/{series}` when a recording holds several).
pub const FITNESS: &str = "fitness";
/// NSGA-II's objective space.
pub const PARETO: &str = "pareto";
/// The genome over the generations.
pub const GENOME: &str = "genome";
/// MAP-Elites' archive: its grid (`archive/cells`, or `archive/run_1/cells` when a recording
/// holds several runs) and its scales.
pub const ARCHIVE: &str = "archive";
/// MAP-Elites' measures, per generation: `qd/qd_score` and `qd/measures` (coverage, maximum
/// and mean fitness), under `qd/run_1` when a recording holds several runs.
pub const QD: &str = "qd";

/// Where the archive of the run `series` goes (None: the recording's only run).
pub fn archive_of(series: Option<&str>) -> String {
    series.map_or(ARCHIVE.to_string(), |s| format!("{ARCHIVE}/{s}"))
}

/// Where the QD-score and the other measures of the run `series` go.
pub fn qd_of(series: Option<&str>) -> (String, String) {
    let base = series.map_or(QD.to_string(), |s| format!("{QD}/{s}"));
    (format!("{base}/qd_score"), format!("{base}/measures"))
}
/// An evolution strategy's search distribution, per generation: its spread, its centre's size,
/// its centre's last move and its centre's fitness (`search`, under `search/run_1` when a recording holds several runs).
pub const SEARCH: &str = "search";

/// Where the search distribution's measures of the run `series` go.
pub fn search_of(series: Option<&str>) -> String {
    series.map_or(SEARCH.to_string(), |s| format!("{SEARCH}/{s}"))
}

/// The paths of a few of the archive's elites, in the arena (`elites/cell_N`).
pub const ELITES: &str = "elites";

/// The parts of one life's subtree, `/{label}/{part}`.
pub mod life {
    /// The controller as a graph.
    pub const CONTROLLER: &str = "controller";
    /// The net's two sums, per step.
    pub const NET: &str = "net";
    /// The net's outputs `y1`, `y2` (1 or 0), a state at each change.
    pub const OUTPUTS: [&str; 2] = ["outputs/y1", "outputs/y2"];
    /// The action the outputs choose, a state at each change.
    pub const ACTION: &str = "outputs/action";
    /// A robot's log: the action the robot took, a state at each change.
    pub const TAKEN: &str = "outputs/taken";
    /// A robot's log: where the action taken was not the net's, a mark from that step on.
    pub const DIFFERENT: &str = "different";
    /// The score: each step's increment and the cumulative fitness.
    pub const FITNESS: &str = "fitness";
    /// The cumulative fitness over the maximum life (its last value is the life's fitness).
    pub const CUMULATIVE_FITNESS: &str = "fitness/cumulative";
    /// The IR inputs as bars.
    pub const INPUTS: &str = "inputs";
    /// Modular mode: the ambient light sensors as bars.
    pub const LIGHT: &str = "light";
    /// Modular mode: the battery's level, in steps left.
    pub const BATTERY_LEVEL: &str = "battery/level";
    /// Modular mode: homing or avoiding obstacles, a state at each change.
    pub const HOMING: &str = "behaviour/task";
    /// Modular mode: following the light toward the charger or not, a state at each change.
    pub const FOLLOWING_LIGHT: &str = "behaviour/light";
    /// Modular mode: a mark where each recharge happened.
    pub const RECHARGES: &str = "recharges";
    /// Modular mode: the floor sensor, on the charging area or off it, a state at each change.
    pub const FLOOR: &str = "behaviour/floor";
}

/// The entity path of a life's sensor bars (`part`: [`life::INPUTS`] or [`life::LIGHT`]): under a
/// root of their own, so that a world view, which shows everything under a life's label, does not
/// draw them over the arena.
pub fn bars_of(label: &str, part: &str) -> String {
    format!("bars/{label}/{part}")
}

/// The label of life `k` (from 1) of the final best's evaluation, beside its first (`after`).
pub fn evaluation_life(k: usize) -> String {
    format!("after_life_{k:02}")
}

/// The prefix of training environment `env`'s world (from 1; environment 0 is the recording's own).
pub fn training_world(env: usize) -> String {
    format!("training_{env}")
}

/// The entity path of a life's `part` (one of [`life`]) under its `label`.
pub fn of(label: &str, part: &str) -> String {
    format!("{label}/{part}")
}

/// The entity path of a life's whole path when it is kept apart from its subtree
/// ([`crate::scene::Replay::path_apart`]): under a root of its own, out of the world views.
pub fn whole_path_of(label: &str) -> String {
    format!("whole_paths/{label}")
}
