//! Tasks: what is evolved, behind one interface ([`Task`]), as the algorithms are behind
//! `ga::Strategy`. A task says what a genome is for it (its length, generation 0), how one life of
//! a genome goes (where it starts, its outcome), how a life is relived step by step for a
//! recording ([`Episode`]), what its world looks like, and how its fitness is scaled. The engine,
//! the strategies, the files, the reports, `test`, `replay` and Python call it and never ask which
//! task it is; [`build`] is the one place that chooses.
//!
//! The Khepera task (`khepera`: the paper's robot, its tables and arenas, Sets 1 and 2) and
//! Kheperax's maze tasks (`maze`) each live in their own module with their world and scratch.

mod khepera;
pub mod maze;

use crate::brain::{Genome, Wiring};
use crate::error::InputError;
use crate::rng::SimRng;
use crate::sim::{LifeOutcome, Pose, RobotLog, Trajectory};
use crate::spec::{EnvironmentSource, EnvironmentSpec, Settings, Task as TaskKind, TaskSettings};

pub use khepera::{every_initial_genome_spins, spinning_threshold};

pub use maze::{Advanced, LANES, Maze, MazeEpisode, MazeLife, MazeRun, MazeStep, MazeTask, VectorPath};

/// What is evolved: every task implements it, and everything above `task` goes through it.
pub trait Task: Send + Sync {
    /// The experiment's settings, complete (its environments and maze written inline).
    fn settings(&self) -> &Settings;

    /// The genes a genome of this task has.
    fn genome_len(&self) -> usize;

    /// How a fresh run's generation 0 is drawn (a seed genome, when given, goes before it).
    fn genome_init(&self) -> GenomeInit;

    /// The range a life's fitness lies in, as the pictures scale it.
    fn fitness_range(&self) -> [f32; 2];

    /// How many training environments an individual lives its evaluation's lives in (1 at least).
    fn environments(&self) -> usize {
        1
    }

    /// The run's own environment (training environment 0), as the recordings draw it.
    fn home(&self) -> &EnvironmentSpec;

    /// Training environment `env` as the recordings draw it (0: the run's own); None past the last.
    fn environment(&self, env: usize) -> Option<&EnvironmentSpec>;

    /// The body's radius, as the pictures draw it.
    fn body_radius_mm(&self) -> f32;

    /// The walls a recording draws over the environment's arena (the maze's; none for the Khepera).
    fn walls_mm(&self) -> Vec<[[f32; 2]; 2]> {
        Vec::new()
    }

    /// The target the task steers to, its centre and radius in mm, for the pictures.
    fn target_mm(&self) -> Option<([f32; 2], f32)> {
        None
    }

    /// Where a life in environment `env` starts: drawn from `rng` (the Khepera's random free
    /// pose), or the task's own start, drawing nothing (Kheperax's); None when no free pose was
    /// found.
    fn start(&self, env: usize, rng: &mut SimRng) -> Option<Pose>;

    /// Whether a body at `pose` in environment `env` touches nothing: where a chosen start may be.
    fn is_free(&self, env: usize, pose: &Pose) -> bool;

    /// One whole life of `genome` from `start` in environment `env`, its draws from `rng`.
    fn live(&self, env: usize, genome: &Genome, start: Pose, rng: &mut SimRng) -> LifeOutcome {
        self.live_described(env, genome, start, rng).0
    }

    /// [`Task::live`], and the pose its descriptor reads: where a Khepera's life ended; where the
    /// maze robot was before its last step (Kheperax's).
    fn live_described(
        &self,
        env: usize,
        genome: &Genome,
        start: Pose,
        rng: &mut SimRng,
    ) -> (LifeOutcome, Pose);

    /// Every one of `lives`, each as [`Task::live_described`] lives it: a task may live them
    /// together (the maze in vector lanes) where that is faster; each result is its life's alone,
    /// bit for bit, whatever else is in the batch.
    fn live_many(&self, lives: &mut [LifeToLive<'_>]) -> Vec<(LifeOutcome, Pose)> {
        lives.iter_mut().map(|l| self.live_described(l.env, l.genome, l.start, &mut l.rng)).collect()
    }

    /// How many lives [`Task::live_many`] is best given at once: 1, one at a time (a thread each).
    fn lives_together(&self) -> usize {
        1
    }

    /// The maximum life, in steps.
    fn life_steps(&self) -> usize;

    /// The same life with every step kept, for a recording: the same outcome as [`Task::live`].
    fn relive(&self, env: usize, genome: &Genome, start: Pose, rng: &mut SimRng) -> Episode;

    /// The controller of `genome` as the recording's graph draws it.
    fn wiring(&self, genome: &Genome) -> Wiring;

    /// The experiment in one line, the recording's first event.
    fn describe(&self) -> String;

    /// Values an agent observes before each step ([`Agent::observe`]).
    fn observation_size(&self) -> usize;

    /// The lowest and highest value an observation holds.
    fn observation_bounds(&self) -> [f32; 2];

    /// Whether an agent may drive with the paper's four actions, besides wheel speeds.
    fn takes_actions(&self) -> bool {
        false
    }

    /// A robot of environment 0 driven from outside from `start`, its draws from `rng`: a vector
    /// environment's robot.
    fn agent(&self, start: Pose, rng: SimRng) -> Box<dyn Agent + '_>;

    /// Whether a run's recording draws the fitness figure of the paper (0 to 1) at its end.
    fn draws_fitness_figure(&self) -> bool {
        false
    }

    /// The panels a recording's layout gives this task's lives.
    fn panels(&self) -> Panels;

    /// What its lives count besides fitness and steps, as its tables name it.
    fn outcome_terms(&self) -> OutcomeTerms;

    /// The controller of `genome` (from `source`, in words) for a robot: C99 and ONNX computing
    /// as this task does (`neurogen export`). What cannot be exported exactly is refused, naming
    /// the setting.
    fn export(&self, genome: &Genome, source: &str) -> Result<Exported, InputError>;

    /// A real robot's run (`log`, read from `origin`) relived through `genome`'s net, step by
    /// step from its logged readings (`neurogen replay --log`).
    fn relive_log(&self, genome: &Genome, log: &RobotLog, origin: &str) -> Result<Episode, InputError> {
        let _ = (genome, log);
        Err(InputError::Refused {
            file: origin.into(),
            message: format!("{} reads no robot's log yet: a log replays a Khepera genome", self.describe()),
        })
    }
}

/// A controller exported for a robot: `neurogen_controller.h`, `.c` and `.onnx`.
#[derive(Debug, Clone)]
pub struct Exported {
    /// `neurogen_controller.h`: the calls and their types.
    pub header: String,
    /// `neurogen_controller.c`: the weights and the step.
    pub source: String,
    /// `neurogen_controller.onnx`: the net as an ONNX model.
    pub onnx: Vec<u8>,
}

/// A life to be lived ([`Task::live_many`]): in environment `env`, of `genome`, from `start`,
/// its draws from `rng`.
pub struct LifeToLive<'a> {
    /// The training environment.
    pub env: usize,
    /// The genome living it.
    pub genome: &'a Genome,
    /// Where it starts.
    pub start: Pose,
    /// Its stream, the start already drawn from it.
    pub rng: SimRng,
}

/// How a task names a life's moves that did not go through, in each of its files and tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Blocked {
    /// The column of a run's files (`stats.csv`, `population.csv`, `archive.csv`).
    pub run_column: &'static str,
    /// The column of `test`'s files (`lives.csv`; `test.csv` adds `_per_life`).
    pub column: &'static str,
    /// In words (`blocked moves`).
    pub words: &'static str,
    /// As a printed table's short header (`blocked/life`).
    pub short: &'static str,
}

impl Blocked {
    /// The Khepera's: moves that would overlap an object and are not made.
    pub const MOVES: Blocked = Blocked {
        run_column: "collisions",
        column: "blocked_moves",
        words: "blocked moves",
        short: "blocked/life",
    };
    /// A maze robot's: steps it spends against a wall, unable to move.
    pub const STUCK_STEPS: Blocked = Blocked {
        run_column: "stuck_steps",
        column: "stuck_steps",
        words: "steps against a wall",
        short: "stuck/life",
    };
    /// Every run-file column a task names them by, as the readers of run files accept them.
    pub const RUN_COLUMNS: [&str; 2] = [Blocked::MOVES.run_column, Blocked::STUCK_STEPS.run_column];
}

/// What a task's lives count besides their fitness and steps, in its own words: the columns its
/// files and `test` tables have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutcomeTerms {
    /// A life's moves that did not go through ([`LifeOutcome::collisions`]), as it names them.
    pub blocked: Blocked,
    /// Whether its lives can be killed (the Khepera's kill rule and battery).
    pub kills: bool,
    /// Whether its lives recharge a battery (the Khepera's modular mode).
    pub recharges: bool,
}

impl OutcomeTerms {
    /// Of a row's counts (kills, blocked moves, recharges, in that order), those the task's lives
    /// have: the columns a table adds after the fitness.
    pub fn counted<T>(&self, [kills, blocked, recharges]: [T; 3]) -> impl Iterator<Item = T> {
        [(self.kills, kills), (true, blocked), (self.recharges, recharges)]
            .into_iter()
            .filter_map(|(has, v)| has.then_some(v))
    }

    /// Tested lives' counts in words, as the summaries say them: `3 killed, 12 blocked moves`
    /// (the kills only where lives can be killed; the blocked moves when `blocked` is given).
    pub fn said(&self, kills: usize, blocked: Option<usize>) -> String {
        let kills = self.kills.then(|| format!("{kills} killed"));
        let blocked = blocked.map(|n| format!("{n} {}", self.blocked.words));
        kills.into_iter().chain(blocked).collect::<Vec<_>>().join(", ")
    }

    /// The terms of a table of several tasks' lives: every column any of them has, and the
    /// blocked moves named by all of them or else in general words.
    pub fn of_all(terms: impl IntoIterator<Item = OutcomeTerms>) -> OutcomeTerms {
        let general = Blocked::MOVES;
        terms
            .into_iter()
            .reduce(|a, b| OutcomeTerms {
                blocked: if a.blocked == b.blocked { a.blocked } else { general },
                kills: a.kills || b.kills,
                recharges: a.recharges || b.recharges,
            })
            .unwrap_or(OutcomeTerms { blocked: general, kills: true, recharges: true })
    }
}

/// What a task's lives show in a recording's layout besides their world, fitness and events.
#[derive(Debug, Clone, PartialEq)]
pub struct Panels {
    /// A life's drive is two wheel speeds, plotted, and its world view draws its lasers (the
    /// maze's); else the paper's actions and IR readings, in lanes and bars.
    pub wheel_plot: bool,
    /// The battery's capacity in steps, when a life has one (the modular mode).
    pub battery_steps: Option<usize>,
    /// Generation 0's best spins on the spot, as every random genome does (the paper's GA).
    pub first_best_spins: bool,
    /// A life's summed fitness as its plots name it ("cumulative fitness", "fitness so far").
    pub fitness_so_far: &'static str,
    /// What the fitness is, in words, as the plots' titles explain it.
    pub fitness_words: &'static str,
    /// The life is a robot's log: the action it took has a lane beside the net's.
    pub taken_lane: bool,
}

/// What drives an agent's robot for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// One of the paper's four actions (a task that [`Task::takes_actions`]).
    Action(crate::spec::Action),
    /// The wheels' speeds, each in -1..1 (of `v_max`, or of the maze's wheel step).
    Wheels([f32; 2]),
}

/// What one step of an agent gave.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AgentStep {
    /// The step's reward: an episode's rewards add up to its fitness.
    pub reward: f64,
    /// The episode ended by the task's own rule (a kill, a target reached).
    pub terminated: bool,
    /// The episode ended at its last step.
    pub truncated: bool,
    /// The episode's fitness, on its last step.
    pub fitness: Option<f64>,
    /// Why it was killed, if it was.
    pub kill: Option<crate::sim::KillCause>,
}

/// A life stepped from outside, one drive before each step: the same life as [`Task::live`]'s
/// when driven as the genome would.
pub trait Agent: Send + Sync {
    /// What the robot senses before its next step, into `out` ([`Task::observation_size`]).
    fn observe(&mut self, out: &mut [f32]);

    /// One step driven by `drive`.
    fn act(&mut self, drive: Drive) -> AgentStep;
}

/// How a task's random genomes are drawn, as `ga::init` draws them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GenomeInit {
    /// The paper's Table 1: each of `genes` genes one of `ga.init_levels` levels.
    Levels {
        /// The genome's length.
        genes: usize,
    },
    /// Kheperax's MLP policy as QDax draws it: LeCun-uniform weights, zero biases.
    LecunUniform {
        /// The policy's inputs.
        inputs: usize,
        /// Its ReLU units.
        hidden: usize,
    },
}

/// A life's steps as its controller read and decided them, a row a step.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSteps {
    /// The inputs the net read (the Khepera's scaled IR readings, frozen sensors 0; the maze's
    /// laser readings then its bumpers).
    pub inputs: Vec<Vec<f32>>,
    /// The output units' sums, where the task keeps them (the Khepera's).
    pub sums: Option<Vec<[f32; 2]>>,
    /// The outputs: y1, y2 (0 or 1), or the wheel outputs (-1..1).
    pub outputs: Vec<[f32; 2]>,
    /// The action chosen, for a task of the paper's four (0 forward, 1 backward, 2 left, 3 right).
    pub actions: Option<Vec<usize>>,
    /// The wheels: the Khepera's speeds in mm/s, the maze robot's displacements in mm a step.
    pub wheels: Vec<[f32; 2]>,
}

/// A life relived step by step, as its task records it: what a recording draws.
#[derive(Debug, Clone)]
pub enum Episode {
    /// A Khepera life, every step kept.
    Khepera(Trajectory),
    /// A maze episode, every step kept.
    Maze(Box<MazeEpisode>),
}

impl Episode {
    /// How the life went.
    pub fn outcome(&self) -> &LifeOutcome {
        match self {
            Episode::Khepera(t) => &t.outcome,
            Episode::Maze(m) => &m.outcome,
        }
    }

    /// Where it started.
    pub fn start(&self) -> Pose {
        match self {
            Episode::Khepera(t) => t.start,
            Episode::Maze(m) => m.start,
        }
    }

    /// The life in one line, as `replay` prints it.
    pub fn summary(&self, title: &str) -> String {
        let (start, o) = (self.start(), self.outcome());
        match self {
            Episode::Khepera(t) => format!(
                "{title}: from ({:.1}, {:.1}) mm, heading {:.1} deg: lived {} of {} steps, fitness {:.4}, {} blocked moves{}",
                start.x_mm,
                start.y_mm,
                start.heading_rad.to_degrees(),
                o.steps_lived,
                t.life_steps,
                o.fitness,
                o.collisions,
                o.kill.map_or(String::new(), |k| format!(", killed ({})", k.name()))
            ),
            Episode::Maze(m) => format!(
                "{title}: {} steps from ({:.0}, {:.0}) mm, fitness {:.4}, final position ({:.0}, {:.0}) mm, {} steps \
                 against a wall",
                m.life.steps.len(),
                start.x_mm,
                start.y_mm,
                o.fitness,
                m.life.described_mm()[0],
                m.life.described_mm()[1],
                m.life.stuck_steps
            ),
        }
    }

    /// Where the modular mode's battery was recharged.
    pub fn recharges(&self) -> Vec<[f32; 2]> {
        match self {
            Episode::Khepera(t) => t
                .steps
                .iter()
                .filter(|s| s.battery.is_some_and(|b| b.charged))
                .map(|s| [s.pose.x_mm, s.pose.y_mm])
                .collect(),
            Episode::Maze(_) => Vec::new(),
        }
    }

    /// Each step as the controller read and decided it: what a robot's exported controller
    /// must compute from the same inputs.
    pub fn controller_steps(&self) -> ControllerSteps {
        match self {
            Episode::Khepera(t) => {
                let v_max = t.robot.v_max_mm_per_s;
                ControllerSteps {
                    inputs: t.steps.iter().map(|s| s.inputs.to_vec()).collect(),
                    sums: Some(t.steps.iter().map(|s| s.decision.net).collect()),
                    outputs: t
                        .steps
                        .iter()
                        .map(|s| {
                            s.decision.wheels.unwrap_or(s.decision.outputs.map(|y| f32::from(u8::from(y))))
                        })
                        .collect(),
                    actions: Some(t.steps.iter().map(|s| s.decision.action.index()).collect()),
                    wheels: t
                        .steps
                        .iter()
                        .map(|s| {
                            let (l, r) = s.decision.action.wheel_factors();
                            s.decision.wheels.unwrap_or([l, r]).map(|w| w * v_max)
                        })
                        .collect(),
                }
            }
            Episode::Maze(m) => ControllerSteps {
                inputs: m.life.steps.iter().map(|s| [&s.lasers[..], &s.bumpers[..]].concat()).collect(),
                sums: None,
                outputs: m.life.steps.iter().map(|s| s.actions).collect(),
                actions: None,
                wheels: m.life.steps.iter().map(|s| s.actions.map(|a| a * m.wheel_step_mm)).collect(),
            },
        }
    }

    /// Where the body was: the start, then after each step.
    pub fn positions(&self) -> Vec<[f32; 2]> {
        let at = |p: &Pose| [p.x_mm, p.y_mm];
        let start = std::iter::once(at(&self.start()));
        match self {
            Episode::Khepera(t) => start.chain(t.steps.iter().map(|s| at(&s.pose))).collect(),
            Episode::Maze(m) => start.chain(m.life.steps.iter().map(|s| at(&s.pose))).collect(),
        }
    }
}

/// `settings` moved into the environment `source` (a flag's or a study's, named by `what`): the
/// Khepera's arenas; refused for a task that lives in a world of its own (the maze's is
/// `maze.map`), naming what gave it.
pub fn set_environment(
    settings: &mut Settings,
    source: EnvironmentSource,
    what: &str,
) -> Result<(), InputError> {
    match &mut settings.task {
        TaskSettings::Khepera(k) => {
            k.environment = source;
            Ok(())
        }
        TaskSettings::Maze(_) | TaskSettings::MazeTarget(_) | TaskSettings::MazeFinalDistance(_) => {
            Err(InputError::flag(
                what,
                "no environment for the maze task: it lives in its maze (maze.map in the settings; a --config \
                 with another [maze] changes it)",
            ))
        }
    }
}

/// The settings layer a front end's one name makes (Python's `Task(NAME)`): a task's name
/// (`maze`, `maze_target`, `maze_final_distance`: its built-in defaults), a built-in maze's name
/// (Kheperax's standard task in it), or else an environment's name or file for the Khepera.
pub fn layer_named(name: &str) -> toml::Table {
    let mut layer = toml::Table::new();
    if name != "khepera" && toml::Value::from(name).try_into::<TaskKind>().is_ok() {
        layer.insert("task".into(), name.into());
    } else if crate::spec::BUILTIN_MAZES.iter().any(|(n, _)| *n == name) {
        layer.insert("task".into(), "maze".into());
        let mut maze = toml::Table::new();
        maze.insert("map".into(), name.into());
        layer.insert("maze".into(), maze.into());
    } else {
        layer.insert("environment".into(), name.into());
    }
    layer
}

/// What a report says once of the experiments of a task whose fitness and columns are not the
/// paper's: how to read them (None for the Khepera's).
pub fn report_note(settings: &Settings) -> Option<String> {
    let fitness = match settings.task.kind() {
        TaskKind::Khepera => return None,
        TaskKind::Maze => {
            "Kheperax's maze task (docs/model.md): its fitness is Kheperax's, 0 or less (minus the squared \
                           wheel moves)"
        }
        TaskKind::MazeTarget => {
            "Kheperax's target task (docs/model.md): its fitness is minus the distance to the \
                                 target summed over the steps until it is reached"
        }
        TaskKind::MazeFinalDistance => {
            "Kheperax's final-distance task (docs/model.md): its fitness is -1 a step \
                                        until the target is reached, less 100 times the distance left if it is not"
        }
    };
    Some(format!(
        "{fitness}, and every test life of it is the same episode from the maze's start, never killed; the \
         table counts the steps it spent against a wall."
    ))
}

/// `settings` with a life of `steps` steps: the Khepera's `ga.life_steps`, a maze's
/// `maze.episode_steps`.
pub fn set_life_steps(settings: &mut Settings, steps: usize) {
    match &mut settings.task {
        TaskSettings::Khepera(_) => settings.ga.life_steps = steps,
        TaskSettings::Maze(m) | TaskSettings::MazeTarget(m) | TaskSettings::MazeFinalDistance(m) => {
            m.episode_steps = steps
        }
    }
}

/// The task the settings name, built once: its world read and compiled, its settings made a
/// complete record of the experiment (a seed genome's genes, environments and maze inline).
pub fn build(mut settings: Settings) -> Result<Box<dyn Task>, InputError> {
    crate::brain::resolve_seed_genome(&mut settings)?;
    match settings.task.kind() {
        TaskKind::Khepera => Ok(Box::new(crate::sim::Sim::from_settings(settings)?)),
        TaskKind::Maze => Ok(Box::new(Maze::from_settings(settings)?)),
        TaskKind::MazeTarget => Ok(Box::new(Maze::target(settings)?)),
        TaskKind::MazeFinalDistance => Ok(Box::new(Maze::final_distance(settings)?)),
    }
}
