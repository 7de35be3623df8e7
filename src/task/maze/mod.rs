//! Kheperax's maze tasks: a disk robot with lasers and bumpers in a maze of walls, driven by an
//! MLP, its descriptor where it ends. They share the stepper (`stepper.rs`) and differ in their
//! [`Reward`]: the standard task's (`task = "maze"`, minus the squared wheel moves), the target
//! task's (`target.rs`) and the final-distance task's (`final_distance.rs`). This is their face
//! to the rest of the program.

mod angle;
mod export;
mod final_distance;
mod stepper;
mod target;
mod walls;

pub(crate) use export::MazeExport;
pub use final_distance::FinalDistance;
pub use stepper::{Advanced, MazeLife, MazeRun, MazeStep, MazeTask, Reward, VectorPath, WheelCost, moved};
pub use target::{Target, ToTarget};
pub use walls::LANES;

use super::{Agent, AgentStep, Blocked, Drive, Episode, GenomeInit, LifeToLive, OutcomeTerms, Panels, Task};
use crate::brain::{Genome, Wiring};
use crate::error::InputError;
use crate::rng::SimRng;
use crate::sim::{LifeOutcome, LifeTally, Pose};
use crate::spec::{EnvironmentSpec, MazeFile, Settings};

/// Lives a thread is best given at once: enough that 16 lanes stay full for most of them.
const LIVES_TOGETHER: usize = 128;

/// A maze task of an experiment: its settings, its arena as an environment, its stepper, its
/// reward and the lowest fitness an episode can have.
pub struct Maze<R = WheelCost> {
    settings: Settings,
    arena: EnvironmentSpec,
    stepper: MazeTask,
    reward: R,
    lowest: f64,
}

/// A maze episode relived: every step, and what its pictures need of the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct MazeEpisode {
    /// The episode, every step kept.
    pub life: MazeLife,
    /// How it went, as every task's lives are summed up.
    pub outcome: LifeOutcome,
    /// Where it started.
    pub start: Pose,
    /// The body's radius.
    pub radius_mm: f32,
    /// The lasers' directions from the heading.
    pub laser_angles_rad: Vec<f32>,
    /// How far they see.
    pub laser_range_mm: f32,
    /// The maze's unit: a laser reading times it is the distance it saw.
    pub unit_mm: f32,
    /// What a laser that sees no wall reads.
    pub no_hit: f32,
    /// A wheel's displacement in a step at action 1.
    pub wheel_step_mm: f32,
}

impl Maze {
    /// Kheperax's standard task of `settings` (resolved: they hold the maze itself), the maze's
    /// arena written into them as their environment, for the recordings and the tally's share of
    /// the arena.
    pub fn from_settings(settings: Settings) -> Result<Maze, InputError> {
        let (settings, file, stepper) = maze_of(settings)?;
        let lowest = stepper.lowest_fitness();
        Ok(Maze::new(settings, &file, stepper, WheelCost, lowest))
    }
}

impl Maze<ToTarget> {
    /// Kheperax's target task of `settings`: their maze must have a target.
    pub fn target(settings: Settings) -> Result<Maze<ToTarget>, InputError> {
        let (settings, file, stepper) = maze_of(settings)?;
        let target = target_of(&file, "maze_target")?;
        // No point of the arena is farther from the target than its diagonal.
        let lowest = -f64::from(diagonal(&file)) * stepper.steps as f64;
        Ok(Maze::new(settings, &file, stepper, ToTarget(target), lowest))
    }
}

impl Maze<FinalDistance> {
    /// Kheperax's final-distance task of `settings`: their maze must have a target.
    pub fn final_distance(settings: Settings) -> Result<Maze<FinalDistance>, InputError> {
        let (settings, file, stepper) = maze_of(settings)?;
        let target = target_of(&file, "maze_final_distance")?;
        let lowest = -(stepper.steps as f64) - 100.0 * f64::from(diagonal(&file));
        Ok(Maze::new(settings, &file, stepper, FinalDistance(target), lowest))
    }
}

/// The settings, the maze they hold and its stepper.
fn maze_of(settings: Settings) -> Result<(Settings, MazeFile, MazeTask), InputError> {
    let Some((own, file)) = settings.task.maze().and_then(|m| Some((m, m.file()?.clone()))) else {
        return Err(InputError::Field {
            file: format!("the settings of `{}`", settings.name).into(),
            field: "maze.map".into(),
            expected: "a maze task's settings with their maze read in (as Settings::from_layers gives them)"
                .into(),
        });
    };
    let stepper = MazeTask::new(&file, own);
    Ok((settings, file, stepper))
}

/// The target of `file`, which `task` needs.
fn target_of(file: &MazeFile, task: &str) -> Result<Target, InputError> {
    Target::of(file).ok_or_else(|| InputError::Field {
        file: format!("maze `{}`", file.name).into(),
        field: "maze.target".into(),
        expected: format!(
            "a [maze.target] (position_mm, radius_mm) for task = \"{task}\": give a maze that has one (every \
             built-in kheperax-* maze does)"
        ),
    })
}

/// The arena's diagonal in the maze's unit: the farthest any two points of it are apart.
fn diagonal(file: &MazeFile) -> f32 {
    file.arena.width_mm.hypot(file.arena.height_mm) / file.maze.unit_mm
}

impl<R: Reward> Maze<R> {
    /// The task of `settings` in `file`'s maze, its arena written into them as their environment.
    fn new(settings: Settings, file: &MazeFile, stepper: MazeTask, reward: R, lowest: f64) -> Maze<R> {
        let arena = arena_of(file);
        Maze { settings, arena, stepper, reward, lowest }
    }

    /// The stepper: its walls, lasers and policy.
    pub fn stepper(&self) -> &MazeTask {
        &self.stepper
    }

    /// What an episode leaves, as any life's outcome: its fitness, its position as the tally's
    /// final position (as a share of the arena), the steps it spent against a wall as its
    /// collisions.
    fn outcome(&self, life: &MazeLife) -> LifeOutcome {
        let arena = &self.arena.arena;
        let [x, y] = life.described_mm();
        LifeOutcome {
            fitness: life.fitness,
            steps_lived: life.lived,
            kill: None,
            collisions: life.stuck_steps,
            charges: 0,
            tally: Some(LifeTally {
                speed: life.drive.speed,
                effort_saved: life.drive.effort_saved,
                final_x: (x / arena.width_mm).clamp(0.0, 1.0),
                final_y: (y / arena.height_mm).clamp(0.0, 1.0),
                ..LifeTally::default()
            }),
        }
    }
}

impl<R: Reward + Send> Task for Maze<R> {
    fn settings(&self) -> &Settings {
        &self.settings
    }

    fn genome_len(&self) -> usize {
        self.stepper.genome_len()
    }

    fn genome_init(&self) -> GenomeInit {
        GenomeInit::LecunUniform { inputs: self.stepper.inputs(), hidden: self.stepper.hidden_units() }
    }

    fn fitness_range(&self) -> [f32; 2] {
        [self.lowest as f32, 0.0]
    }

    fn home(&self) -> &EnvironmentSpec {
        &self.arena
    }

    fn environment(&self, env: usize) -> Option<&EnvironmentSpec> {
        (env == 0).then_some(&self.arena)
    }

    fn walls_mm(&self) -> Vec<[[f32; 2]; 2]> {
        self.stepper.file.all_walls_mm()
    }

    fn target_mm(&self) -> Option<([f32; 2], f32)> {
        self.reward.target().map(|t| (t.position_mm, t.radius_mm))
    }

    fn body_radius_mm(&self) -> f32 {
        self.stepper.radius_mm()
    }

    fn start(&self, _env: usize, _rng: &mut SimRng) -> Option<Pose> {
        Some(self.stepper.start)
    }

    fn is_free(&self, _env: usize, pose: &Pose) -> bool {
        !self.stepper.touches(pose)
    }

    fn export(&self, genome: &Genome, source: &str) -> Result<super::Exported, InputError> {
        let e = MazeExport { task: &self.stepper, genome, source };
        Ok(super::Exported { header: e.header(), source: e.source(), onnx: e.onnx() })
    }

    fn live_described(
        &self,
        _env: usize,
        genome: &Genome,
        start: Pose,
        _rng: &mut SimRng,
    ) -> (LifeOutcome, Pose) {
        let life = self.stepper.live_from(genome, start, &self.reward, false);
        (self.outcome(&life), life.described)
    }

    fn live_many(&self, lives: &mut [LifeToLive<'_>]) -> Vec<(LifeOutcome, Pose)> {
        let jobs: Vec<(&Genome, Pose)> = lives.iter().map(|l| (l.genome, l.start)).collect();
        let lived = self.stepper.live_many(&jobs, &self.reward);
        lived.iter().map(|life| (self.outcome(life), life.described)).collect()
    }

    fn lives_together(&self) -> usize {
        LIVES_TOGETHER
    }

    fn life_steps(&self) -> usize {
        self.stepper.steps
    }

    fn relive(&self, _env: usize, genome: &Genome, start: Pose, _rng: &mut SimRng) -> Episode {
        let life = self.stepper.live_from(genome, start, &self.reward, true);
        let (laser_angles_rad, laser_range_mm) = self.stepper.lasers_drawn();
        let robot = &self.stepper.file.maze.robot;
        Episode::Maze(Box::new(MazeEpisode {
            outcome: self.outcome(&life),
            life,
            start,
            radius_mm: self.stepper.radius_mm(),
            laser_angles_rad: laser_angles_rad.to_vec(),
            laser_range_mm,
            unit_mm: self.stepper.file.maze.unit_mm,
            no_hit: robot.laser_no_hit,
            wheel_step_mm: robot.wheel_step_mm,
        }))
    }

    fn observation_size(&self) -> usize {
        self.stepper.inputs()
    }

    fn observation_bounds(&self) -> [f32; 2] {
        // Lasers read 0 to their range (in the maze's unit) or the no-hit value; bumpers ±1.
        let robot = &self.stepper.file.maze.robot;
        let range = robot.laser_range_mm / self.stepper.file.maze.unit_mm;
        [robot.laser_no_hit.min(-1.0), robot.laser_no_hit.max(range).max(1.0)]
    }

    fn agent(&self, start: Pose, _rng: SimRng) -> Box<dyn Agent + '_> {
        Box::new(MazeAgent { task: self, run: self.stepper.begin(start) })
    }

    fn wiring(&self, genome: &Genome) -> Wiring {
        let robot = &self.stepper.file.maze.robot;
        Wiring::maze(genome, &robot.laser_angles_deg, self.stepper.hidden_units())
    }

    fn panels(&self) -> Panels {
        Panels {
            wheel_plot: true,
            battery_steps: None,
            first_best_spins: false,
            fitness_so_far: "fitness so far",
            fitness_words: self.reward.fitness_words(),
            taken_lane: false,
        }
    }

    fn outcome_terms(&self) -> OutcomeTerms {
        OutcomeTerms { blocked: Blocked::STUCK_STEPS, kills: false, recharges: false }
    }

    fn describe(&self) -> String {
        let s = &self.settings;
        format!(
            "{}: {} in {}, seed {}, batch {}, {} generations, {}-step episodes, an MLP of {} inputs, {} ReLU and 2 tanh units",
            s.name,
            self.reward.task_name(),
            self.stepper.file.name,
            s.seed,
            s.ga.population,
            s.ga.generations,
            self.stepper.steps,
            self.stepper.inputs(),
            self.stepper.hidden_units()
        )
    }
}

/// A maze robot driven from outside: wheel speeds in, its lasers and bumpers out.
struct MazeAgent<'a, R> {
    task: &'a Maze<R>,
    run: MazeRun,
}

impl<R: Reward + Send> Agent for MazeAgent<'_, R> {
    fn observe(&mut self, out: &mut [f32]) {
        self.task.stepper.observe(&self.run, out);
    }

    /// The step's reward (Kheperax's); reaching a target terminates, the last step truncates.
    fn act(&mut self, drive: Drive) -> AgentStep {
        // The paper's actions are the Khepera's: an agent of the maze is built only for wheels.
        let Drive::Wheels(wheels) = drive else { return AgentStep::default() };
        let step =
            self.task.stepper.advance(&mut self.run, wheels.map(|w| w.clamp(-1.0, 1.0)), &self.task.reward);
        AgentStep {
            reward: f64::from(step.reward),
            terminated: step.reached,
            truncated: self.run.ended && !step.reached,
            fitness: self.run.ended.then_some(f64::from(self.run.fitness)),
            kill: None,
        }
    }
}

/// The maze's arena as an environment without obstacles: what the recordings and the tally's
/// share of the arena see of it (its walls are the maze task's).
fn arena_of(file: &MazeFile) -> EnvironmentSpec {
    EnvironmentSpec {
        name: file.name.clone(),
        description: format!(
            "the arena of the maze `{}` (task = \"maze\": its walls are [maze.map])",
            file.name
        ),
        arena: file.arena.clone(),
        obstacles: Vec::new(),
        lamp: None,
        charging_area: None,
    }
}

#[cfg(test)]
mod tests {
    //! Kheperax 0.2.0's own numbers (its `TargetKheperaxTask` and `FinalDistKheperaxTask`, scored by
    //! `create_kheperax_scoring_fn`), computed with jax 0.4.30 on this machine's CPU.
    use super::*;
    use crate::spec::{BUILTIN_MAZES, MazeSettings, MazeSource, TaskSettings};

    fn stepper(map: &str, steps: usize) -> (MazeFile, MazeTask) {
        let text = BUILTIN_MAZES.iter().find(|(n, _)| *n == map).expect("a built-in maze").1;
        let file = MazeFile::parse(text, "builtin").unwrap();
        let task = MazeTask::new(&file, &MazeSettings { episode_steps: steps, ..MazeSettings::default() });
        (file, task)
    }

    /// Full speed ahead: tanh(10) is 1 in f32, both wheels at full displacement every step.
    fn full() -> Genome {
        let mut genes = vec![0.0; 66];
        (genes[64], genes[65]) = (10.0, 10.0);
        Genome(genes)
    }

    /// Kheperax's `sin` genome: gene i is sin(i) / 2.
    fn sin() -> Genome {
        Genome((0..66).map(|i| (f64::from(i).sin() * 0.5) as f32).collect())
    }

    #[test]
    fn the_target_task_ends_at_the_first_step_inside_the_target_as_kheperax_scores_it() {
        let (file, maze) = stepper("kheperax-standard", 250);
        let target = Target::of(&file).expect("the standard maze's target");
        assert_eq!((target.position_mm, target.radius_mm), ([150.0, 900.0], 50.0));
        // Started 0.11 left of the target facing it: rewards -0.085, -0.06, -0.035, and in at the third.
        let start = Pose { x_mm: 40.0, y_mm: 900.0, heading_rad: 0.0 };
        let life = maze.live_from(&full(), start, &ToTarget(target), true);
        assert_eq!(life.lived, 3, "the episode ends at step index 2");
        assert!((life.fitness + 0.18).abs() < 1e-6, "Kheperax: -0.18000004, not {}", life.fitness);
        assert!(
            (life.described_mm()[0] - 90.0).abs() < 1e-3 && life.described_mm()[1] == 900.0,
            "{:?}",
            life.described_mm()
        );
        let life = maze.live_from(&full(), start, &FinalDistance(target), false);
        assert_eq!((life.fitness, life.lived), (-3.0, 3), "Kheperax: -3, -1 a step until in");
        // One step of the standard start's policy (0.5, 1.0): the target's reward -0.7317979.
        let p = moved(maze.start, 12.5, 25.0, 30.0);
        assert!((ToTarget(target).reward([0.0; 2], &p, 1000.0, false).0 + 0.731_797_9).abs() < 1e-5);
        assert_eq!(FinalDistance(target).reward([0.0; 2], &p, 1000.0, false), (-1.0, false));
    }

    #[test]
    fn a_whole_episode_scores_as_kheperax_in_each_of_its_maps() {
        // Genome `sin` for 250 steps: (map, target fitness, final-distance fitness, descriptor in
        // Kheperax's unit). Kheperax sums in f32 by XLA's reduction, neurogen step by step: the
        // sums agree to 1e-5 of their size. The quad maps' coordinates are Kheperax's plus 1.
        let cases = [
            ("kheperax-standard", -167.254_94, -316.797_5, [0.255_719_4, 0.240_443_9], 0.0),
            ("kheperax-pointmaze", -178.312_06, -318.739_75, [0.723_504_4, 0.235_647_1], 0.0),
            ("kheperax-snake", -178.462_19, -321.280_15, [0.191_058_6, 0.174_084_1], 0.0),
            ("kheperax-standard-quad", -272.268, -365.155_33, [0.261_464, -0.246_146_1], 1.0),
            ("kheperax-pointmaze-quad", -327.042_8, -410.915_86, [0.286_241_2, -0.587_511_9], 1.0),
        ];
        for (map, target_fitness, final_fitness, [dx, dy], offset) in cases {
            let (file, maze) = stepper(map, 250);
            let target = Target::of(&file).expect("a target");
            let life = maze.live_from(&sin(), maze.start, &ToTarget(target), false);
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-5 * b.abs().max(1.0);
            assert!(
                close(life.fitness, target_fitness),
                "{map}: target {} vs {target_fitness}",
                life.fitness
            );
            let [x, y] = life.described_mm().map(|v| f64::from(v) / 1000.0 - offset);
            assert!((x - dx).abs() < 1e-4 && (y - dy).abs() < 1e-4, "{map}: ({x}, {y}) vs ({dx}, {dy})");
            let life = maze.live_from(&sin(), maze.start, &FinalDistance(target), false);
            assert!(close(life.fitness, final_fitness), "{map}: final {} vs {final_fitness}", life.fitness);
            assert_eq!(life.lived, 250, "{map}: the target is not reached");
        }
    }

    #[test]
    fn the_target_tasks_need_a_target_and_their_fitness_range_covers_every_episode() {
        let mut settings = Settings::defaults().unwrap();
        let (file, _) = stepper("kheperax-snake", 250);
        let mut no_target = file.clone();
        no_target.maze.target = None;
        let maze = |file| MazeSettings { map: MazeSource::Inline(Box::new(file)), ..MazeSettings::default() };
        settings.task = TaskSettings::MazeTarget(maze(no_target));
        let Err(e) = Maze::target(settings.clone()) else { panic!("a maze without a target") };
        assert!(e.to_string().contains("maze.target"), "{e}");
        settings.task = TaskSettings::MazeTarget(maze(file));
        let task = Maze::target(settings.clone()).unwrap();
        let [low, high] = task.fitness_range();
        let life = task.live(0, &sin(), task.stepper.start, &mut crate::rng::stream(0, &[0]));
        assert!(
            (f64::from(low)..=f64::from(high)).contains(&life.fitness),
            "{} in {low}..{high}",
            life.fitness
        );
        let task = Maze::final_distance(settings).unwrap();
        let [low, _] = task.fitness_range();
        assert!(f64::from(low) < -250.0 - 100.0, "-L - 100 x the diagonal: {low}");
    }
}
