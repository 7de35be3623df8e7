//! `neurogen.evolve`: a run of the settings' algorithm (the paper's GA, NSGA-II, ...) from
//! Python, into the same run folder `neurogen evolve` writes, with a callback after each
//! generation.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::Mutex;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors;
use crate::settings::{Sources, resolve};
use neurogen::ga::{GenerationReport, thread_pool};
use neurogen::log::Sinks;
use neurogen::run::{self, RunKind, RunPlan};

/// How Python names the options a run folder's messages mention.
const PYTHON_OPTIONS: run::Options<'static> = run::Options {
    replace: "replace=True",
    resume: |dir| format!("neurogen.evolve(resume={:?})", dir.display().to_string()),
};

/// A generation as `evolve`'s callback sees it: its statistics, its best genome, and under
/// MAP-Elites the archive's measures (None otherwise).
#[pyclass(module = "neurogen", frozen, get_all)]
pub struct Generation {
    /// Its number, from 0.
    generation: usize,
    /// Its best, mean and worst fitness.
    best: f64,
    mean: f64,
    worst: f64,
    /// How many of its lives were killed.
    killed: usize,
    /// Its best individual's genes, float64.
    best_genome: Py<PyArray1<f64>>,
    /// MAP-Elites: the archive's QD-score, coverage (a fraction), max and mean fitness, elites.
    qd_score: Option<f64>,
    coverage: Option<f64>,
    max_fitness: Option<f64>,
    mean_fitness: Option<f64>,
    elites: Option<usize>,
}

impl Generation {
    fn of(py: Python<'_>, r: &GenerationReport<'_>) -> Generation {
        let s = r.stats;
        let genes: Vec<f64> = s.best_individual.genome.0.iter().map(|g| f64::from(*g)).collect();
        Generation {
            generation: s.generation,
            best: s.best,
            mean: s.mean,
            worst: s.worst,
            killed: r.ranked.iter().filter(|e| e.outcome.kill.is_some()).count(),
            best_genome: PyArray1::from_vec(py, genes).unbind(),
            qd_score: s.qd.map(|m| m.qd_score),
            coverage: s.qd.map(|m| m.coverage),
            max_fitness: s.qd.map(|m| m.max_fitness),
            mean_fitness: s.qd.map(|m| m.mean_fitness),
            elites: s.qd.map(|m| m.elites),
        }
    }
}

#[pymethods]
impl Generation {
    /// `generation["best"]`: an attribute by name, as the dict this class replaces gave it.
    fn __getitem__<'py>(slf: &Bound<'py, Self>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        attribute(slf.as_any(), key)
    }

    fn __repr__(&self) -> String {
        format!(
            "Generation({}: best {:.4}, mean {:.4}, worst {:.4})",
            self.generation, self.best, self.mean, self.worst
        )
    }
}

/// What `evolve` returns: the folder, whether the run completed, its curves, its summary and
/// recording, its final best, and under MAP-Elites the archive's curves and file (None otherwise).
#[pyclass(module = "neurogen", frozen, get_all)]
pub struct Run {
    /// The run folder.
    folder: String,
    /// False when the callback, an error or Ctrl-C stopped it (it can be resumed).
    completed: bool,
    /// Generations evaluated.
    generations: usize,
    /// Each generation's best and mean fitness.
    best: Vec<f64>,
    mean: Vec<f64>,
    /// The run in one line (None for a run stopped before its final best was chosen).
    summary: Option<String>,
    /// The recording's path, when one was saved.
    recording: Option<String>,
    /// The final best's mean fitness over the final test lives, and its genes.
    test_fitness: Option<f64>,
    best_genome: Option<Py<PyArray1<f64>>>,
    /// MAP-Elites: each generation's QD-score and coverage, and the path of archive.npz.
    qd_score: Option<Vec<f64>>,
    coverage: Option<Vec<f64>>,
    archive: Option<String>,
}

#[pymethods]
impl Run {
    /// `run["folder"]`: an attribute by name, as the dict this class replaces gave it.
    fn __getitem__<'py>(slf: &Bound<'py, Self>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        attribute(slf.as_any(), key)
    }

    fn __repr__(&self) -> String {
        format!("Run({}: {} generations, completed {})", self.folder, self.generations, self.completed)
    }
}

/// The attribute `key` of `object`, or the KeyError a dict raises for a key it does not hold.
fn attribute<'py>(object: &Bound<'py, PyAny>, key: &str) -> PyResult<Bound<'py, PyAny>> {
    if key.starts_with('_') {
        return Err(pyo3::exceptions::PyKeyError::new_err(key.to_string()));
    }
    object.getattr(key).map_err(|_| pyo3::exceptions::PyKeyError::new_err(key.to_string()))
}

/// Evolves one run of the settings `env`, `settings`, `overrides` describe into `out` (default
/// `runs/NAME`), as `neurogen evolve` does: settings.toml, stats.csv, population.csv, best.json,
/// run.json; a recording at `record` (a `.rrd` path) if given. `resume=DIR` goes on with the
/// stopped run in DIR from its checkpoint, as `neurogen evolve --resume DIR` does. `callback(generation)` is called
/// after each generation with a `Generation` (generation, best, mean, worst, killed, best_genome;
/// under MAP-Elites also qd_score, coverage, max_fitness, mean_fitness, elites); it
/// stops the run by returning False, and an exception it raises stops the run and is raised
/// again. Ctrl-C stops it after the generation under way. Returns the run's summary, a `Run`.
#[pyfunction]
#[pyo3(signature = (env=None, *, settings=None, overrides=None, out=None, resume=None, record=None, threads=None, replace=false, callback=None))]
#[allow(clippy::too_many_arguments)]
pub fn evolve(
    py: Python<'_>,
    env: Option<String>,
    settings: Option<PathBuf>,
    overrides: Option<Bound<'_, PyDict>>,
    out: Option<PathBuf>,
    resume: Option<PathBuf>,
    record: Option<PathBuf>,
    threads: Option<Bound<'_, PyAny>>,
    replace: bool,
    callback: Option<Py<PyAny>>,
) -> PyResult<Run> {
    let threads = errors::threads(threads.as_ref())?;
    if let Some(f) = callback.as_ref().filter(|f| !f.bind(py).is_callable()) {
        return Err(errors::argument(
            "callback",
            format!("a function of one generation, not {}", errors::repr(f.bind(py))),
        ));
    }
    let sinks = match record {
        Some(path) => Some(Sinks {
            save: Some(errors::recording_path("record", path)?),
            spawn: false,
            connect: None,
            web: None,
        }),
        None => None,
    };
    let request = match resume {
        Some(dir) => {
            if env.is_some() || settings.is_some() || overrides.is_some() || out.is_some() {
                return Err(errors::argument(
                    "resume",
                    "a stopped run's folder alone: it goes on under its own settings, into itself (no env, settings, overrides or out)",
                ));
            }
            run::RunRequest::Resume(dir)
        }
        None => {
            let settings = resolve(&Sources { env, settings, run: None, overrides })?;
            run::RunRequest::Fresh { settings: Box::new(settings), out, replace }
        }
    };
    let run::OpenedRun { task: sim, folder, checkpoint } =
        request.open("out", &PYTHON_OPTIONS, |_, _| Ok(())).map_err(errors::any)?;
    let pool = thread_pool(threads).map_err(errors::any)?;
    let logger = run::evolution_recording(&*sim, sinks.as_ref(), None).map_err(errors::any)?;
    let failure: Mutex<Option<PyErr>> = Mutex::new(None);
    let on_generation = |r: &GenerationReport<'_>| after_generation(r, callback.as_ref(), &failure);
    let plan = RunPlan {
        kind: if checkpoint.is_some() { RunKind::Resumed } else { RunKind::Single },
        logger: &logger,
        replay_every: None,
        bar: indicatif::ProgressBar::hidden(),
        before_last_files: None,
        on_generation: Some(&on_generation),
    };
    let outcome = py.detach(|| run::run_one(&*sim, &pool, &folder, &plan, checkpoint));
    let saved = logger.saved_to().map(|p| p.display().to_string());
    let finished = logger.finish();
    let outcome = outcome.map_err(errors::any)?;
    finished.map_err(errors::any)?;
    if let Some(e) = failure.lock().ok().and_then(|mut f| f.take()) {
        return Err(e);
    }
    Ok(summary(py, &folder.dir, &outcome, saved))
}

/// After each generation: Ctrl-C heard, then the callback's answer. None goes on; anything else
/// goes on when it is true (False, np.False_ and 0 stop). An error is kept to raise at the end.
fn after_generation(
    r: &GenerationReport<'_>,
    callback: Option<&Py<PyAny>>,
    failure: &Mutex<Option<PyErr>>,
) -> ControlFlow<()> {
    Python::attach(|py| {
        let called = py.check_signals().and_then(|()| match callback {
            Some(f) => f.call1(py, (Generation::of(py, r),)).and_then(|v| {
                let v = v.bind(py);
                if v.is_none() { Ok(true) } else { v.is_truthy() }
            }),
            None => Ok(true),
        });
        match called {
            Ok(true) => ControlFlow::Continue(()),
            Ok(false) => ControlFlow::Break(()),
            Err(e) => {
                if let Ok(mut slot) = failure.lock() {
                    slot.get_or_insert(e);
                }
                ControlFlow::Break(())
            }
        }
    })
}

/// What `evolve` returns, from the run's outcome.
fn summary(py: Python<'_>, dir: &std::path::Path, outcome: &run::RunOutcome, saved: Option<String>) -> Run {
    // MAP-Elites: the archive's measures per generation, and its grid in archive.npz.
    let qd: Vec<_> = outcome.history.iter().filter_map(|g| g.qd).collect();
    let archived = qd.len() == outcome.history.len() && !qd.is_empty();
    let curve = |f: fn(&neurogen::ga::QdMetrics) -> f64| archived.then(|| qd.iter().map(f).collect());
    let champion = outcome.champion.as_ref();
    Run {
        folder: dir.display().to_string(),
        completed: outcome.completed,
        generations: outcome.history.len(),
        best: outcome.history.iter().map(|g| g.best).collect(),
        mean: outcome.history.iter().map(|g| g.mean).collect(),
        summary: outcome.summary.clone(),
        recording: saved,
        test_fitness: champion.map(|c| c.test_mean_fitness),
        best_genome: champion.map(|c| {
            let genes: Vec<f64> = c.individual.genome.0.iter().map(|g| f64::from(*g)).collect();
            PyArray1::from_vec(py, genes).unbind()
        }),
        qd_score: curve(|m| m.qd_score),
        coverage: curve(|m| m.coverage),
        archive: archived.then(|| dir.join(run::ARCHIVE_NPZ_FILE).display().to_string()),
    }
}
