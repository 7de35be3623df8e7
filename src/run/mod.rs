//! A run: its files (settings, statistics, the whole population, the best genome, checkpoints),
//! each written whole or not at all; and, in the program, the engine that evolves a run into them.

mod archive;
#[cfg(feature = "viewer")]
mod engine;
mod files;
mod folder;
mod lock;
mod npz;

pub use archive::{
    ARCHIVE_FILE, ARCHIVE_NPZ_FILE, archive_csv, archive_npz, checked_archive, read_archive, write_archive,
};
#[cfg(feature = "viewer")]
pub use engine::{
    ELITE_PATHS, GenerationHook, INTERRUPTED, RunKind, RunOutcome, RunPlan, SERVING, catch_interrupt,
    elite_paths, every_nth_label, evolution_recording, record_life, record_replay, replay, replay_after,
    replay_before, replay_evaluated, replay_evaluated_life, run_one, send_other_lives, send_world,
    send_world_at,
};
pub use files::{
    BEST_FILE, CHECKPOINT_FILE, ChampionRecord, Checkpoint, FITNESS_FIGURE, FITNESS_FIGURE_FILES,
    HISTORY_FILE, HistoryLog, POPULATION_FILE, POPULATION_GZ_FILE, PopulationRow, PopulationWriter, RUN_FILE,
    RunRecord, SETTINGS_FILE, STATS_FILE, best_json, find_population_row, last_generation, parse_stats,
    partial_population_path, population_rows, read_population, settings_digest, stats_csv, write_atomic,
};
pub use folder::{
    CLI_OPTIONS, FolderState, OpenedRun, Options, RunFolder, RunRequest, checked_checkpoint,
    first_difference, fresh_folder, resume_folder, seed_genome_in, settings_of,
};
pub use lock::{FolderLock, LOCK_FILE};
