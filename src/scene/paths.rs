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

/// The parts of one life's subtree, `/{label}/{part}`.
pub mod life {
    pub const CONTROLLER: &str = "controller";
    pub const NET: &str = "net";
    pub const FITNESS: &str = "fitness";
    pub const CUMULATIVE_FITNESS: &str = "fitness/cumulative";
    pub const INPUTS: &str = "inputs";
    pub const LIGHT: &str = "light";
    pub const BATTERY: &str = "battery";
    pub const BATTERY_LEVEL: &str = "battery/level";
    pub const HOMING: &str = "battery/homing";
    pub const FLOOR: &str = "floor";
}

/// The entity path of a life's `part` (one of [`life`]) under its `label`.
pub fn of(label: &str, part: &str) -> String {
    format!("{label}/{part}")
}
