//! What a recording shows: the model's state as Rerun archetypes (the world, lives step by step,
//! the controller as a graph, the fitness figure, the genome over generations) and the default
//! layouts. The model is y-up and Rerun's 2D view y-down: every point is flipped here, and nowhere
//! else. The logging thread (`log`) calls these; they know nothing of threads or sinks.

mod archive;
mod bars;
mod blueprint;
mod figure;
mod genome;
mod layout;
mod maze;
mod net;
mod pareto;
pub mod paths;
mod rays;
mod replay;
mod style;
mod world;

pub use archive::{
    ArchiveFrame, ElitePath, log_archive_axes, log_archives, log_elite_paths, log_final_archive,
};
pub use blueprint::{evolution_blueprint, generation_blueprint, replay_blueprint, trials_blueprint};
pub use figure::{
    FITNESS_SERIES, FitnessFigure, SEARCH_SERIES, log_mean_curve_styles, log_search_styles, log_series_styles,
};
pub use genome::GenomeHistory;
pub use layout::{Layout, ViewProperty};
pub use maze::{WHEELS, log_maze_replay, log_maze_walls};
pub use pareto::{log_pareto, log_pareto_axes};
pub use replay::{Replay, TRAIL_STEPS};
pub use style::{lighter, log_legend, rank_color, rank_color_name};
pub use world::{log_world, under};

/// Every step of a replay, as columns (one chunk per entity, the `step` of each row in it): the
/// start at step 0, then one row per step lived; what does not change, static. Each task's
/// episode is drawn by its own module: the one place the drawing chooses.
pub fn log_replay(
    rec: &rerun::RecordingStream,
    env: &crate::spec::EnvironmentSpec,
    r: &Replay,
) -> rerun::RecordingStreamResult<()> {
    match &r.episode {
        crate::task::Episode::Khepera(life) => replay::log_khepera_life(rec, env, &life.robot, r, life),
        crate::task::Episode::Maze(m) => log_maze_replay(rec, env.arena.height_mm, r, m),
    }
}
