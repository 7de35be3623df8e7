//! The evaluation threads: a generation's lives run on them, each from its own seeded stream, so
//! results never depend on how many there are.

use anyhow::Context as _;

/// The most evaluation threads a run may start.
pub const MAX_THREADS: usize = 1024;

/// `threads` evaluation threads (`evaluate-N`), or one per core for 0.
pub fn thread_pool(threads: usize) -> anyhow::Result<rayon::ThreadPool> {
    anyhow::ensure!(threads <= MAX_THREADS, "at most {MAX_THREADS} evaluation threads, not {threads}");
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("evaluate-{i}"))
        .build()
        .context("cannot start the evaluation threads")
}
