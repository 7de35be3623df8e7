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

/// A generation as the callback sees it.
fn generation_dict<'py>(py: Python<'py>, r: &GenerationReport<'_>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let s = r.stats;
    d.set_item("generation", s.generation)?;
    d.set_item("best", s.best)?;
    d.set_item("mean", s.mean)?;
    d.set_item("worst", s.worst)?;
    d.set_item("killed", r.ranked.iter().filter(|e| e.outcome.kill.is_some()).count())?;
    let genes: Vec<f64> = s.best_individual.genome.0.iter().map(|g| f64::from(*g)).collect();
    d.set_item("best_genome", PyArray1::from_vec(py, genes))?;
    if let Some(m) = &s.qd {
        d.set_item("qd_score", m.qd_score)?;
        d.set_item("coverage", m.coverage)?;
        d.set_item("max_fitness", m.max_fitness)?;
        d.set_item("mean_fitness", m.mean_fitness)?;
        d.set_item("elites", m.elites)?;
    }
    Ok(d)
}

/// Evolves one run of the settings `env`, `settings`, `overrides` describe into `out` (default
/// `runs/NAME`), as `neurogen evolve` does: settings.toml, stats.csv, population.csv, best.json,
/// run.json; a recording at `record` (a `.rrd` path) if given. `resume=DIR` goes on with the
/// stopped run in DIR from its checkpoint, as `neurogen evolve --resume DIR` does. `callback(generation)` is called
/// after each generation with a dict (generation, best, mean, worst, killed, best_genome; under
/// MAP-Elites also qd_score, coverage, max_fitness, mean_fitness, elites); it
/// stops the run by returning False, and an exception it raises stops the run and is raised
/// again. Ctrl-C stops it after the generation under way. Returns the run's summary.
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
) -> PyResult<Py<PyDict>> {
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
    let (sim, folder, checkpoint) = match resume {
        Some(dir) => {
            if env.is_some() || settings.is_some() || overrides.is_some() || out.is_some() {
                return Err(errors::argument(
                    "resume",
                    "a stopped run's folder alone: it goes on under its own settings, into itself (no env, settings, overrides or out)",
                ));
            }
            let (sim, folder, cp) = run::resume_folder(&dir).map_err(errors::any)?;
            (sim, folder, Some(cp))
        }
        None => {
            let settings = resolve(&Sources { env, settings, run: None, overrides })?;
            let out = out.unwrap_or_else(|| PathBuf::from("runs").join(&settings.name));
            neurogen::error::check_output_dir("out", &out).map_err(errors::input)?;
            let sim = neurogen::task::build(settings).map_err(errors::input)?;
            let folder = run::fresh_folder(&out, &*sim, replace, &PYTHON_OPTIONS).map_err(errors::any)?;
            (sim, folder, None)
        }
    };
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
    summary(py, &folder.dir, &outcome, saved)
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
            Some(f) => f.call1(py, (generation_dict(py, r)?,)).and_then(|v| {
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

/// What `evolve` returns: the folder, whether the run completed, its curves, its summary and
/// recording, and its final best.
fn summary(
    py: Python<'_>,
    dir: &std::path::Path,
    outcome: &run::RunOutcome,
    saved: Option<String>,
) -> PyResult<Py<PyDict>> {
    let d = PyDict::new(py);
    d.set_item("folder", dir.display().to_string())?;
    d.set_item("completed", outcome.completed)?;
    d.set_item("generations", outcome.history.len())?;
    d.set_item("best", outcome.history.iter().map(|g| g.best).collect::<Vec<_>>())?;
    d.set_item("mean", outcome.history.iter().map(|g| g.mean).collect::<Vec<_>>())?;
    d.set_item("summary", outcome.summary.clone())?;
    // MAP-Elites: the archive's measures per generation, and its grid in archive.npz.
    let qd: Vec<_> = outcome.history.iter().filter_map(|g| g.qd).collect();
    if qd.len() == outcome.history.len() && !qd.is_empty() {
        d.set_item("qd_score", qd.iter().map(|m| m.qd_score).collect::<Vec<_>>())?;
        d.set_item("coverage", qd.iter().map(|m| m.coverage).collect::<Vec<_>>())?;
        d.set_item("archive", dir.join(run::ARCHIVE_NPZ_FILE).display().to_string())?;
    }
    d.set_item("recording", saved)?;
    if let Some(c) = &outcome.champion {
        d.set_item("test_fitness", c.test_mean_fitness)?;
        let genes: Vec<f64> = c.individual.genome.0.iter().map(|g| f64::from(*g)).collect();
        d.set_item("best_genome", PyArray1::from_vec(py, genes))?;
    }
    Ok(d.unbind())
}
