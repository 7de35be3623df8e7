//! The native core of neurogen's Gymnasium vector environment: N robots of one task, each its
//! own life (the task's `Agent`), stepped together with the GIL released. Observations are what
//! the robot senses before it acts, actions the paper's four (the Khepera's) or wheel speeds,
//! rewards the task's (an episode's return is its fitness), the task's own end (a kill, a target
//! reached) terminations and the maximum life truncation. An episode that ends is reset on the
//! next step (Gymnasium's next-step autoreset).

use std::path::PathBuf;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::errors;
use crate::settings::{Sources, resolve};
use neurogen::ga::thread_pool;
use neurogen::rng::{Stream, stream};
use neurogen::spec::Action;
use neurogen::task::{Agent, AgentStep, Drive, Task};

/// One robot of the vector: its life, its episode's number.
struct Slot<'a> {
    agent: Box<dyn Agent + 'a>,
    episode: u64,
    /// The episode ended on the last step: the next step starts the next one.
    ended: bool,
}

type Slots<'a> = Vec<Slot<'a>>;

self_cell::self_cell!(
    /// The task and the lives that borrow it.
    struct Robots {
        owner: Box<dyn Task>,
        #[covariant]
        dependent: Slots,
    }
);

/// The vector environment's native core (the Python class `neurogen.gym.NeurogenVectorEnv`
/// wraps it in Gymnasium's interface).
#[pyclass(module = "neurogen._neurogen")]
pub struct VectorCore {
    /// None once closed.
    robots: Option<Robots>,
    num_envs: usize,
    life_steps: usize,
    seed: u64,
    wheels: bool,
    observation_size: usize,
    observation_bounds: [f32; 2],
    pool: rayon::ThreadPool,
}

/// The most robots one vector environment steps.
const MAX_ROBOTS: u64 = 1 << 20;

/// Below this many robots a step runs on the calling thread: handing out work costs more.
const PARALLEL_FROM: usize = 128;

fn new_episode<'a>(task: &'a dyn Task, seed: u64, robot: usize, episode: u64) -> PyResult<Slot<'a>> {
    let mut rng = stream(seed, &[Stream::Episodes as u64, robot as u64, episode]);
    let start = task
        .start(0, &mut rng)
        .ok_or_else(|| errors::argument("seed", "a seed that finds a free start pose"))?;
    Ok(Slot { agent: task.agent(start, rng), episode, ended: false })
}

/// One step of one robot: the next episode started if the last one ended, else the drive taken.
fn step_one<'a>(
    task: &'a dyn Task,
    seed: u64,
    robot: usize,
    slot: &mut Slot<'a>,
    drive: Drive,
    obs: &mut [f32],
) -> AgentStep {
    if slot.ended {
        if let Ok(next) = new_episode(task, seed, robot, slot.episode + 1) {
            // The task found a free pose when it was built: a miss keeps the old life ended.
            *slot = next;
        }
        slot.agent.observe(obs);
        return AgentStep::default();
    }
    let step = slot.agent.act(drive);
    slot.ended = step.terminated || step.truncated;
    slot.agent.observe(obs);
    step
}

/// The robots, or the refusal of a closed environment's call.
fn open(robots: &mut Option<Robots>) -> PyResult<&mut Robots> {
    robots.as_mut().ok_or_else(|| {
        errors::InputError::new_err("the environment is closed (close() was called): make a new one to go on")
    })
}

impl VectorCore {
    fn drives(&self, actions: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<Drive>> {
        crate::arrays::refuse_masked(actions, "actions")?;
        if self.wheels {
            let a: PyReadonlyArray2<'_, f32> = actions.extract().map_err(|_| {
                errors::argument(
                    "actions",
                    format!("a float32 array of shape ({n}, 2): left and right wheel speeds in -1..1"),
                )
            })?;
            let a = a.as_array();
            if a.shape() != [n, 2] {
                return Err(errors::argument("actions", format!("shape ({n}, 2), not {:?}", a.shape())));
            }
            if let Some(v) = a.iter().find(|v| v.is_nan() || v.abs() > 1.0) {
                return Err(errors::argument(
                    "actions",
                    format!(
                        "wheel speeds in -1..1, not {v} (a policy's raw outputs can be clipped with \
                         gymnasium.wrappers.vector.ClipAction)"
                    ),
                ));
            }
            return Ok(a.rows().into_iter().map(|r| Drive::Wheels([r[0], r[1]])).collect());
        }
        let a: PyReadonlyArray1<'_, i64> = actions.extract().map_err(|_| {
            errors::argument(
                "actions",
                format!("an int64 array of shape ({n},): 0 forward, 1 backward, 2 turn left, 3 turn right"),
            )
        })?;
        let a = a.as_array();
        if a.len() != n {
            return Err(errors::argument("actions", format!("shape ({n},), not {:?}", a.shape())));
        }
        a.iter()
            .map(|&k| match usize::try_from(k).ok().and_then(|k| Action::ALL.get(k)) {
                Some(a) => Ok(Drive::Action(*a)),
                None => Err(errors::argument("actions", format!("actions 0 to 3, not {k}"))),
            })
            .collect()
    }
}

#[pymethods]
impl VectorCore {
    #[new]
    #[pyo3(signature = (num_envs, env=None, *, settings=None, run=None, overrides=None, actions="discrete", threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: &Bound<'_, PyAny>,
        env: Option<String>,
        settings: Option<PathBuf>,
        run: Option<PathBuf>,
        overrides: Option<Bound<'_, PyDict>>,
        actions: &str,
        threads: Option<Bound<'_, PyAny>>,
    ) -> PyResult<VectorCore> {
        let num_envs = errors::count(num_envs, "num_envs", MAX_ROBOTS)? as usize;
        if num_envs == 0 {
            return Err(errors::argument("num_envs", format!("1 to {MAX_ROBOTS} robots, not 0")));
        }
        let threads = errors::threads(threads.as_ref())?;
        let wheels = match actions {
            "discrete" => false,
            "wheels" => true,
            other => {
                return Err(errors::argument(
                    "actions",
                    format!(
                        "\"discrete\" (the paper's four actions) or \"wheels\" (two speeds in -1..1), not {other:?}"
                    ),
                ));
            }
        };
        let settings = resolve(&Sources { env, settings, run, overrides })?;
        let task = neurogen::task::build(settings).map_err(errors::input)?;
        if !wheels && !task.takes_actions() {
            return Err(errors::argument(
                "actions",
                "\"wheels\" for this task: its robot is driven by two wheel speeds in -1..1, not the Khepera's four actions",
            ));
        }
        let (life_steps, observation_size) = (task.life_steps(), task.observation_size());
        let observation_bounds = task.observation_bounds();
        let pool = thread_pool(threads).map_err(errors::any)?;
        let mut failed = None;
        let robots = Robots::new(task, |task| {
            (0..num_envs)
                .filter_map(|i| new_episode(&**task, 0, i, 0).map_err(|e| failed = Some(e)).ok())
                .collect()
        });
        if let Some(e) = failed {
            return Err(e);
        }
        Ok(VectorCore {
            robots: Some(robots),
            num_envs,
            life_steps,
            seed: 0,
            wheels,
            observation_size,
            observation_bounds,
            pool,
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Values per observation: the Khepera's 8 IR readings, and in the modular mode 8 light
    /// readings, the floor sensor and the battery; a maze robot's lasers and its two bumpers.
    #[getter]
    fn observation_size(&self) -> usize {
        self.observation_size
    }

    /// The lowest and highest value an observation holds.
    #[getter]
    fn observation_bounds(&self) -> (f32, f32) {
        (self.observation_bounds[0], self.observation_bounds[1])
    }

    /// True when actions are wheel speeds.
    #[getter]
    fn wheels(&self) -> bool {
        self.wheels
    }

    /// The maximum life, in steps: an episode is truncated there.
    #[getter]
    fn life_steps(&self) -> usize {
        self.life_steps
    }

    /// Every robot starts episode 0 of `seed` (0 to 2^63 - 1; or the next episode of the seed
    /// it has, without one); their observations, (N, observation_size).
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let seed = errors::seed(seed)?;
        if let Some(s) = seed {
            self.seed = s;
        }
        let (seed, fresh, d) = (self.seed, seed.is_some(), self.observation_size);
        let mut obs = vec![0.0f32; self.num_envs * d];
        open(&mut self.robots)?.with_dependent_mut(|task, slots| -> PyResult<()> {
            for (i, (slot, out)) in slots.iter_mut().zip(obs.chunks_mut(d)).enumerate() {
                let episode = if fresh { 0 } else { slot.episode + 1 };
                *slot = new_episode(&**task, seed, i, episode)?;
                slot.agent.observe(out);
            }
            Ok(())
        })?;
        let n = self.num_envs;
        Ok(Array2::from_shape_vec((n, d), obs).map_err(|e| errors::any(e.into()))?.into_pyarray(py))
    }

    /// One step of every robot: observations (N, D), rewards (N,), terminated (N,), truncated
    /// (N,), each episode's fitness on its last step (NaN elsewhere), and why a killed episode
    /// was killed (an index into `neurogen.KILL_CAUSES`; -1 elsewhere).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<i8>>,
    )> {
        let n = self.num_envs;
        // A closed environment refuses before the actions are read.
        open(&mut self.robots)?;
        let drives = self.drives(actions, n)?;
        let (seed, d) = (self.seed, self.observation_size);
        let mut obs = vec![0.0f32; n * d];
        let mut stepped = vec![AgentStep::default(); n];
        let (robots, pool) = (open(&mut self.robots)?, &self.pool);
        py.detach(|| {
            robots.with_dependent_mut(|task, slots| {
                let task = &**task;
                if n < PARALLEL_FROM {
                    let work = slots.iter_mut().zip(obs.chunks_mut(d)).zip(stepped.iter_mut()).zip(&drives);
                    for (i, (((slot, out), s), drive)) in work.enumerate() {
                        *s = step_one(task, seed, i, slot, *drive, out);
                    }
                } else {
                    pool.install(|| {
                        slots
                            .par_iter_mut()
                            .zip(obs.par_chunks_mut(d))
                            .zip(stepped.par_iter_mut())
                            .zip(drives.par_iter())
                            .enumerate()
                            .with_min_len(PARALLEL_FROM / 2)
                            .for_each(|(i, (((slot, out), s), drive))| {
                                *s = step_one(task, seed, i, slot, *drive, out)
                            });
                    });
                }
            })
        });
        let obs = Array2::from_shape_vec((n, d), obs).map_err(|e| errors::any(e.into()))?.into_pyarray(py);
        Ok((
            obs,
            PyArray1::from_iter(py, stepped.iter().map(|s| s.reward)),
            PyArray1::from_iter(py, stepped.iter().map(|s| s.terminated)),
            PyArray1::from_iter(py, stepped.iter().map(|s| s.truncated)),
            PyArray1::from_iter(py, stepped.iter().map(|s| s.fitness.unwrap_or(f64::NAN))),
            PyArray1::from_iter(py, stepped.iter().map(|s| crate::task::kill_code(s.kill))),
        ))
    }

    /// Frees the robots: a closed environment refuses to step or reset.
    fn close(&mut self) {
        self.robots = None;
    }
}
