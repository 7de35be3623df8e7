//! `neurogen.Task`: an experiment's simulator, to evaluate many genomes at once in parallel with
//! the GIL released, exactly as `neurogen test` lives them; and to record one life as `replay`
//! records it.

use std::path::PathBuf;

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::settings::{Sources, resolve};
use crate::{arrays, errors};
use neurogen::brain::Genome;
use neurogen::ga::{DrawnLife, combined, thread_pool, trial_rng};
use neurogen::rng::{Stream, stream};
use neurogen::sim::{KillCause, Pose};
use neurogen::spec::MAX_POPULATION_GENES;

/// The most lives one call lives (each keeps its details for the arrays: about 200 bytes a life).
const MAX_LIVES_PER_CALL: usize = 2_000_000;
/// The most lives per environment a task gives each genome (as `neurogen test --lives`).
const MAX_TASK_LIVES: u64 = 100_000;
/// The most genomes `initial_genomes` draws in one call.
const MAX_GENOMES_PER_CALL: usize = 1_000_000;
/// Lives handed to the threads at a time: between two batches Ctrl-C is heard (about a second).
const LIVES_PER_BATCH: usize = 1 << 15;

/// The kill causes, in the order of their codes in `Evaluation.kill`.
pub fn kill_cause_names() -> Vec<&'static str> {
    KillCause::ALL.iter().map(|k| k.name()).collect()
}

/// A kill cause as Python sees it: its index in `neurogen.KILL_CAUSES`, -1 for none.
pub fn kill_code(kill: Option<KillCause>) -> i8 {
    kill.and_then(|k| KillCause::ALL.iter().position(|c| *c == k)).map_or(-1, |c| c as i8)
}

/// An experiment's simulator: `Task(env=None, *, settings=None, run=None, overrides=None,
/// lives=None, threads=None)`.
///
/// The settings are layered as the CLI layers them: the built-in defaults, then a run folder's
/// settings.toml (`run`) or a settings file (`settings`), then `overrides` (a dict of the
/// settings file's sections, e.g. `{"ga": {"population": 50}, "mode": "modular"}`), then `env`
/// (env1 to env4, or an environment file), checked as the CLI checks them; a refusal is an
/// `InputError` naming the layer and the fix. `lives`: lives per genome in each environment
/// (default the settings' `evaluation.lives`, 1); `threads`: 0 or None for one per core.
///
/// Genomes are rows of `genome_size` genes (float32 inside; 18 for the paper's perceptron:
/// `w[j][i]` at `j * 8 + i` for output j and sensor i, then the biases `b_0`, `b_1`). The paper's initial genes
/// (`initial_genomes`) lie in 0..0.0099 and every one of them turns on the spot and scores 0:
/// start an optimiser from wider genes (mutation's range is -1..1).
#[pyclass(module = "neurogen", frozen)]
pub struct Task {
    pub(crate) sim: Box<dyn neurogen::task::Task>,
    pool: rayon::ThreadPool,
    lives: usize,
}

/// Genomes evaluated by `Task.evaluate`: numpy arrays, one row per genome. `kill` is -1 for a
/// life not killed, else an index into `neurogen.KILL_CAUSES`.
#[pyclass(module = "neurogen", frozen, get_all)]
pub struct Evaluation {
    /// (N,) each genome's fitness: its lives' fitnesses combined as the settings'
    /// `evaluation.combine` says (their mean by default).
    fitness: Py<PyArray1<f64>>,
    /// (N, 2) the behaviour descriptors, `Task.descriptor_names`: the final position in mm,
    /// averaged over the lives.
    descriptors: Py<PyArray2<f64>>,
    /// (N, L) each life's fitness; L = `Task.lives` x the task's environments, environment by
    /// environment.
    life_fitness: Py<PyArray2<f64>>,
    /// (N, L) steps lived.
    steps: Py<PyArray2<i64>>,
    /// (N, L) why each life was killed: -1 not killed, else an index into `neurogen.KILL_CAUSES`.
    kill: Py<PyArray2<i8>>,
    /// (N, L) blocked moves.
    blocked_moves: Py<PyArray2<i64>>,
    /// (N, L) recharges (the modular mode).
    recharges: Py<PyArray2<i64>>,
    /// (N, L, 3) each life's start pose: x_mm, y_mm, heading_rad.
    start: Py<PyArray3<f64>>,
    /// (N, L, 3) each life's final pose.
    end: Py<PyArray3<f64>>,
    /// (L,) the environment of each life column, an index into `Task.environments`.
    environment: Py<PyArray1<i64>>,
    /// Robot-steps simulated in all.
    robot_steps: u64,
}

impl Task {
    /// The task `sources` describe, evaluated with `lives` lives per environment (default: the
    /// settings' `evaluation.lives`) on `threads` threads (0: one per core).
    pub fn build(sources: &Sources<'_>, lives: Option<usize>, threads: usize) -> PyResult<Task> {
        let settings = resolve(sources)?;
        let lives = lives.unwrap_or(settings.evaluation.lives);
        if lives == 0 {
            return Err(errors::argument(
                "lives",
                format!("1 to {MAX_TASK_LIVES} lives per environment, not 0"),
            ));
        }
        let sim = neurogen::task::build(settings).map_err(errors::input)?;
        let pool = thread_pool(threads).map_err(errors::any)?;
        Ok(Task { sim, pool, lives })
    }

    fn environment_count(&self) -> usize {
        self.sim.environments()
    }

    /// `genome` as one genome of this task's genes, or an error naming it.
    fn one_genome(&self, genome: &Bound<'_, PyAny>) -> PyResult<Genome> {
        let size = self.genome_size();
        let one = |n: usize| match n {
            1 => Ok(()),
            n => Err(errors::argument(
                "genome",
                format!("one genome of {size} genes (shape ({size},) or (1, {size})), not {n}"),
            )),
        };
        let genome = arrays::genomes(genome, "genome", size, one)?.into_iter().next();
        genome.ok_or_else(|| errors::argument("genome", format!("one genome of {size} genes")))
    }

    /// The most genomes one `evaluate` takes, and the refusal of `n` more: the population's bound
    /// on genes in all, then the bound on lives a call.
    fn batch_ok(&self, n: usize) -> PyResult<()> {
        let size = self.genome_size().max(1);
        let by_genes = MAX_POPULATION_GENES / size;
        if n > by_genes {
            return Err(errors::argument(
                "genomes",
                format!(
                    "at most {by_genes} genomes of {size} genes a call ({MAX_POPULATION_GENES} genes in all, \
                     the bound on a population), not {n}: evaluate them in batches"
                ),
            ));
        }
        let (lives, envs) = (self.lives, self.environment_count());
        let all = n.saturating_mul(lives * envs);
        if all > MAX_LIVES_PER_CALL {
            return Err(errors::argument(
                "genomes",
                format!(
                    "at most {MAX_LIVES_PER_CALL} lives a call (every life's details are kept): {n} genomes x \
                     {lives} lives x {envs} environments is {all}; evaluate them in batches"
                ),
            ));
        }
        Ok(())
    }

    /// Every life of every genome, genome by genome, each environment's lives in turn.
    fn live_all(&self, genomes: &[Genome], seed: u64) -> PyResult<Vec<DrawnLife>> {
        let (sim, lives, envs) = (&*self.sim, self.lives, self.environment_count());
        let keys: Vec<u64> = (0..envs).map(|e| sim.environment(e).map_or(0, |spec| spec.key())).collect();
        let jobs: Vec<(usize, usize, usize)> = (0..genomes.len())
            .flat_map(|g| (0..envs).flat_map(move |e| (0..lives).map(move |l| (g, e, l))))
            .collect();
        let mut lived = Vec::with_capacity(jobs.len());
        for batch in jobs.chunks(LIVES_PER_BATCH) {
            Python::attach(|py| py.check_signals())?;
            lived.extend(self.pool.install(|| self.live_batch(genomes, seed, &keys, batch)));
        }
        Ok(lived)
    }

    /// One batch of lives `(genome, environment, life)`, in parallel, as many together as the
    /// task lives best at once (the maze's vector lanes; one at a time for the Khepera).
    fn live_batch(
        &self,
        genomes: &[Genome],
        seed: u64,
        keys: &[u64],
        batch: &[(usize, usize, usize)],
    ) -> Vec<DrawnLife> {
        let sim = &*self.sim;
        batch
            .par_chunks(sim.lives_together().max(1))
            .with_max_len(1)
            .flat_map_iter(|part| {
                // As `neurogen test` lives them (`ga::evaluate`): the start pose is the first draw.
                let lives =
                    part.iter().map(|&(g, e, l)| (e, &genomes[g], trial_rng(seed, keys[e], l))).collect();
                neurogen::ga::live_drawn_many(sim, lives)
            })
            .collect()
    }

    fn evaluation(&self, py: Python<'_>, n: usize, lived: &[DrawnLife]) -> PyResult<Evaluation> {
        let l = self.lives * self.environment_count();
        let table =
            |f: &dyn Fn(&DrawnLife) -> f64| Array2::from_shape_fn((n, l), |(i, j)| f(&lived[i * l + j]));
        let ints =
            |f: &dyn Fn(&DrawnLife) -> i64| Array2::from_shape_fn((n, l), |(i, j)| f(&lived[i * l + j]));
        let poses = |f: &dyn Fn(&DrawnLife) -> Pose| {
            Array3::from_shape_fn((n, l, 3), |(i, j, k)| {
                let p = f(&lived[i * l + j]);
                f64::from([p.x_mm, p.y_mm, p.heading_rad][k])
            })
        };
        let life_fitness = table(&|x| x.outcome.fitness);
        let fitness: Vec<f64> = life_fitness
            .rows()
            .into_iter()
            .map(|r| combined(&self.sim.settings().evaluation, &r.to_vec()))
            .collect();
        let descriptors = Array2::from_shape_fn((n, 2), |(i, k)| {
            let row = &lived[i * l..(i + 1) * l];
            row.iter().map(|x| f64::from(if k == 0 { x.end.x_mm } else { x.end.y_mm })).sum::<f64>()
                / l as f64
        });
        let kill = Array2::from_shape_fn((n, l), |(i, j)| kill_code(lived[i * l + j].outcome.kill));
        let environment: Vec<i64> = (0..l).map(|j| (j / self.lives) as i64).collect();
        Ok(Evaluation {
            fitness: PyArray1::from_vec(py, fitness).unbind(),
            descriptors: descriptors.into_pyarray(py).unbind(),
            steps: ints(&|x| x.outcome.steps_lived as i64).into_pyarray(py).unbind(),
            kill: kill.into_pyarray(py).unbind(),
            blocked_moves: ints(&|x| x.outcome.collisions as i64).into_pyarray(py).unbind(),
            recharges: ints(&|x| x.outcome.charges as i64).into_pyarray(py).unbind(),
            start: poses(&|x| x.start).into_pyarray(py).unbind(),
            end: poses(&|x| x.end).into_pyarray(py).unbind(),
            life_fitness: life_fitness.into_pyarray(py).unbind(),
            environment: PyArray1::from_vec(py, environment).unbind(),
            robot_steps: lived.iter().map(|x| x.outcome.steps_lived as u64).sum(),
        })
    }
}

#[pymethods]
impl Task {
    #[new]
    #[pyo3(signature = (env=None, *, settings=None, run=None, overrides=None, lives=None, threads=None))]
    fn new(
        env: Option<String>,
        settings: Option<PathBuf>,
        run: Option<PathBuf>,
        overrides: Option<Bound<'_, PyDict>>,
        lives: Option<Bound<'_, PyAny>>,
        threads: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Task> {
        let lives = match lives.filter(|l| !l.is_none()) {
            Some(l) => Some(errors::count(&l, "lives", MAX_TASK_LIVES)? as usize),
            None => None,
        };
        let threads = errors::threads(threads.as_ref())?;
        Task::build(&Sources { env, settings, run, overrides }, lives, threads)
    }

    /// Genes per genome of the task's controller.
    #[getter]
    fn genome_size(&self) -> usize {
        self.sim.genome_len()
    }

    /// Lives per genome in each environment.
    #[getter]
    fn lives(&self) -> usize {
        self.lives
    }

    /// The environments a genome lives in: the settings' `environment`, then
    /// `evaluation.environments`.
    #[getter]
    fn environments(&self) -> Vec<String> {
        (0..self.environment_count())
            .filter_map(|e| self.sim.environment(e))
            .map(|s| s.name.clone())
            .collect()
    }

    /// The experiment's name.
    #[getter]
    fn name(&self) -> String {
        self.sim.settings().name.clone()
    }

    /// The maximum life, in steps (`ga.life_steps`; the maze's `maze.episode_steps`).
    #[getter]
    fn life_steps(&self) -> usize {
        self.sim.life_steps()
    }

    /// The complete settings, as a run folder's settings.toml holds them.
    #[getter]
    fn settings_toml(&self) -> String {
        self.sim.settings().to_toml()
    }

    /// The behaviour descriptors' names, in `Evaluation.descriptors` column order.
    #[getter]
    fn descriptor_names(&self) -> Vec<&'static str> {
        vec!["final_x_mm", "final_y_mm"]
    }

    /// (2, 2): each descriptor's lowest and highest value, the arena's extent.
    #[getter]
    fn descriptor_bounds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let arena = &self.sim.home().arena;
        let (w, h) = (f64::from(arena.width_mm), f64::from(arena.height_mm));
        Array2::from_shape_vec((2, 2), vec![0.0, w, 0.0, h]).unwrap_or_default().into_pyarray(py)
    }

    /// `n` genomes drawn as the settings draw generation 0 (`ga.init_levels`, `ga.init_divisor`,
    /// or the seed genome and its mutants), from `seed`.
    #[pyo3(signature = (n, seed=None))]
    fn initial_genomes<'py>(
        &self,
        py: Python<'py>,
        n: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let size = self.genome_size();
        let n = errors::count(n, "n", MAX_GENOMES_PER_CALL as u64)? as usize;
        let by_genes = MAX_POPULATION_GENES / size.max(1);
        if n > by_genes {
            return Err(errors::argument(
                "n",
                format!(
                    "at most {by_genes} genomes of {size} genes ({MAX_POPULATION_GENES} genes in all, the bound \
                     on a population), not {n}"
                ),
            ));
        }
        let seed = errors::seed_or(seed, 1)?;
        let genes: Vec<f64> = (0..n)
            .flat_map(|i| {
                neurogen::ga::generation_zero_from(&*self.sim, seed, i).0.into_iter().map(f64::from)
            })
            .collect();
        let array = Array2::from_shape_vec((n, size), genes).map_err(|e| errors::any(e.into()))?;
        Ok(array.into_pyarray(py))
    }

    /// The genes of a genome file (a run's `best.json`, or `{"genes": [...]}`), checked against
    /// the task's controller as `neurogen test --genome` checks them; (genome_size,) float64.
    fn load_genome<'py>(&self, py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let file = neurogen::brain::GenomeFile::load(&path).map_err(errors::input)?;
        let origin = path.display().to_string();
        let genome = file.genome_for(&origin, self.sim.settings()).map_err(errors::input)?;
        Ok(PyArray1::from_vec(py, genome.0.iter().map(|g| f64::from(*g)).collect()))
    }

    /// Evaluates each row of `genomes` (N, genome_size) over `Task.lives` lives in each of the
    /// task's environments, in parallel with the GIL released. Life k in an environment starts
    /// from the pose `neurogen test --seed SEED` gives life k there, the same for every genome:
    /// the same genome, settings and seed (0 to 2^63 - 1, as the CLI's) give the same bits as
    /// `neurogen test`. Genes are real numbers (a float or int array, not masked); the batch is
    /// bounded (the population's bound on genes, and lives a call) from its shape, before it is read.
    #[pyo3(signature = (genomes, seed=None))]
    fn evaluate(
        &self,
        py: Python<'_>,
        genomes: &Bound<'_, PyAny>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Evaluation> {
        let seed = errors::seed_or(seed, 1)?;
        let genomes = arrays::genomes(genomes, "genomes", self.genome_size(), |n| self.batch_ok(n))?;
        let lived = py.detach(|| self.live_all(&genomes, seed))?;
        self.evaluation(py, genomes.len(), &lived)
    }

    /// Records one life of `genome` to `path` (a `.rrd` file), as `neurogen replay --genome FILE
    /// --seed SEED --save PATH` records it, and returns its summary.
    #[pyo3(signature = (genome, path, seed=None))]
    fn record(
        &self,
        py: Python<'_>,
        genome: &Bound<'_, PyAny>,
        path: PathBuf,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<String> {
        let seed = errors::seed_or(seed, 1)?;
        let path = errors::recording_path("path", path)?;
        let genome = self.one_genome(genome)?;
        let sinks = neurogen::log::Sinks { save: Some(path), spawn: false, connect: None, web: None };
        let sim = &*self.sim;
        let mut rng = stream(seed, &[Stream::Replay as u64]);
        let start = sim
            .start(0, &mut rng)
            .ok_or_else(|| errors::argument("seed", "a seed that finds a free pose"))?;
        let title = format!("genome from Python in {}", sim.home().name);
        let name = format!("{}-python", sim.settings().name);
        let (summary, _) = py
            .detach(|| neurogen::run::record_life(sim, &genome, start, &mut rng, &title, &name, &sinks, None))
            .map_err(errors::any)?;
        Ok(summary)
    }

    /// One life of `genome` relived step by step, as `record` (and `neurogen replay --seed
    /// SEED`) lives it, or from `pose` (x_mm, y_mm, heading_deg), as the controller read and
    /// decided each step: a dict of arrays, a row a step: `inputs` (steps, inputs), `outputs`
    /// (steps, 2), `wheels` (steps, 2: mm/s, or the maze's mm a step), and for the Khepera `sums`
    /// (steps, 2) and `action` (steps,). What an exported controller must compute from the same
    /// inputs.
    #[pyo3(signature = (genome, seed=None, pose=None))]
    fn relive<'py>(
        &self,
        py: Python<'py>,
        genome: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
        pose: Option<(f32, f32, f32)>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let seed = errors::seed_or(seed, 1)?;
        let genome = self.one_genome(genome)?;
        let sim = &*self.sim;
        let mut rng = stream(seed, &[Stream::Replay as u64]);
        let start = match pose {
            Some((x_mm, y_mm, heading_deg)) => {
                let p = Pose { x_mm, y_mm, heading_rad: heading_deg.to_radians() };
                let finite = x_mm.is_finite() && y_mm.is_finite() && heading_deg.is_finite();
                if !(finite && sim.is_free(0, &p)) {
                    return Err(errors::argument(
                        "pose",
                        "a free pose (x_mm, y_mm, heading_deg): the body clear of every wall and object",
                    ));
                }
                p
            }
            None => sim
                .start(0, &mut rng)
                .ok_or_else(|| errors::argument("seed", "a seed that finds a free pose"))?,
        };
        let steps = py.detach(|| sim.relive(0, &genome, start, &mut rng).controller_steps());
        let dict = PyDict::new(py);
        let width = steps.inputs.first().map_or(0, Vec::len);
        let inputs: Vec<f32> = steps.inputs.concat();
        let rows = |v: &[[f32; 2]]| Array2::from_shape_vec((v.len(), 2), v.concat());
        let table = |v: Vec<f32>, w: usize| Array2::from_shape_vec((v.len() / w.max(1), w), v);
        dict.set_item("inputs", table(inputs, width).map_err(|e| errors::any(e.into()))?.into_pyarray(py))?;
        dict.set_item("outputs", rows(&steps.outputs).map_err(|e| errors::any(e.into()))?.into_pyarray(py))?;
        dict.set_item("wheels", rows(&steps.wheels).map_err(|e| errors::any(e.into()))?.into_pyarray(py))?;
        if let Some(sums) = &steps.sums {
            dict.set_item("sums", rows(sums).map_err(|e| errors::any(e.into()))?.into_pyarray(py))?;
        }
        if let Some(actions) = steps.actions {
            let actions: Vec<i64> = actions.into_iter().map(|a| a as i64).collect();
            dict.set_item("action", PyArray1::from_vec(py, actions))?;
        }
        Ok(dict)
    }

    fn __repr__(&self) -> String {
        format!(
            "Task(name={:?}, environments={:?}, genome_size={}, lives={})",
            self.name(),
            self.environments(),
            self.genome_size(),
            self.lives
        )
    }
}

#[pymethods]
impl Evaluation {
    fn __repr__(&self, py: Python<'_>) -> String {
        let fitness = self.fitness.bind(py).to_vec().unwrap_or_default();
        let lives = self.life_fitness.bind(py).shape().get(1).copied().unwrap_or(0);
        let best = fitness.iter().copied().fold(f64::NAN, f64::max);
        let mean = fitness.iter().sum::<f64>() / fitness.len().max(1) as f64;
        format!(
            "Evaluation({} genomes x {lives} lives: best fitness {best:.4}, mean {mean:.4}; {} robot-steps)",
            fitness.len(),
            self.robot_steps
        )
    }
}
