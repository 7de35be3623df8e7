//! Experiment settings: the embedded defaults (`assets/experiments/default.toml`) with a user's file
//! and flags merged over them, checked once, then read-only.

use serde::{Deserialize, Serialize};

use super::environment::EnvironmentSpec;
use super::maze::MazeFile;
use crate::error::InputError;

/// The default settings (`assets/experiments/default.toml`), embedded: Table 1 of the paper, env2.
pub const DEFAULT_SETTINGS: &str = include_str!("../../assets/experiments/default.toml");

/// The robot has 8 IR (and 8 ambient light) sensors; every table must give 8 columns.
pub const NUM_SENSORS: usize = 8;

/// How a file's angle index maps to the simulator's counter-clockwise angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AngleIndex {
    /// Evorobot* files: index runs clockwise, so ccw bin `a` is file row `nangles - 1 - a`.
    Clockwise,
    /// The file's angle index runs counter-clockwise: ccw bin `a` is file row `a`.
    CounterClockwise,
}

/// How a gap is looked up in a table's sampled distances (`sensors.distance_lookup`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DistanceLookup {
    /// The nearest sampled distance; past the last sample by half an interval, zero.
    Nearest,
    /// Linear between samples, fading to zero one interval past the last sample.
    Linear,
}

/// Where the environment comes from: a built-in name or path, or the whole file inline (what a
/// resolved settings file holds, so that it reruns the same experiment).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum EnvironmentSource {
    /// A built-in environment's name (`env2`) or an environment file's path.
    Named(String),
    /// The environment itself, as a run's resolved `settings.toml` holds it.
    Inline(EnvironmentSpec),
}

/// A string is a name or a path, a table the environment itself: read by hand, so that a table's
/// mistake (a misspelt key) is reported as itself, not as "no variant matched".
impl<'de> Deserialize<'de> for EnvironmentSource {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        match toml::Value::deserialize(d)? {
            toml::Value::String(name) => Ok(EnvironmentSource::Named(name)),
            table @ toml::Value::Table(_) => EnvironmentSpec::deserialize(table)
                .map(EnvironmentSource::Inline)
                .map_err(|e| D::Error::custom(format!("an environment table: {}", e.message()))),
            other => Err(D::Error::custom(format!(
                "an environment: a built-in name (env1, env2, env3, env4), a file's path, or an environment \
                 table, not {} {}",
                if other.type_str().starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" },
                other.type_str()
            ))),
        }
    }
}

/// Where the sensor tables come from. In a settings file: `"builtin"` or a folder's path.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(from = "String", into = "String")]
pub enum TablesSource {
    /// The tables built into the program (`assets/tables`), fitted to the real ones.
    Builtin,
    /// A folder of real Evorobot* tables: wall.sam, round.sam, small.sam and light.sam.
    Folder(std::path::PathBuf),
}

impl TablesSource {
    const BUILTIN: &str = "builtin";
}

impl From<String> for TablesSource {
    fn from(text: String) -> Self {
        if text == Self::BUILTIN { Self::Builtin } else { Self::Folder(text.into()) }
    }
}

impl From<TablesSource> for String {
    fn from(source: TablesSource) -> Self {
        match source {
            TablesSource::Builtin => TablesSource::BUILTIN.to_string(),
            TablesSource::Folder(dir) => dir.display().to_string(),
        }
    }
}

/// An experiment's settings: the defaults with a user's file and flags merged over them, checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// The run's name: its folder (`runs/NAME`) and its recording (`name`).
    pub name: String,
    /// The seed every random stream of the run is derived from (`seed`).
    pub seed: u64,
    /// The environment (`environment`).
    pub environment: EnvironmentSource,
    /// The sensor tables (`tables`).
    pub tables: TablesSource,
    /// The body (`[robot]`).
    pub robot: RobotSettings,
    /// The sensors (`[sensors]`).
    pub sensors: SensorSettings,
    /// The controller (`[controller]`).
    pub controller: ControllerSettings,
    /// The fitness, where the paper can be read two ways (`[fitness]`).
    pub fitness: FitnessSettings,
    /// The kill rule (`[kill]`).
    pub kill: KillSettings,
    /// The evolutionary algorithm (`[ga]`).
    pub ga: GaSettings,
    /// Set 1 or Set 2 (`mode`).
    pub mode: Mode,
    /// The modular mode's battery and homing (`[modular]`).
    pub modular: ModularSettings,
    /// What a run keeps on disk (`[output]`).
    pub output: OutputSettings,
    /// How an individual is scored: the paper's one life, or several lives in several
    /// environments, combined (`[evaluation]`).
    pub evaluation: EvaluationSettings,
    /// What is evolved: the paper's Khepera in its arenas, or a maze task's robot (`task`). Not
    /// written for the Khepera, so that its runs' `settings.toml` are as they were before the maze.
    #[serde(default, skip_serializing_if = "Task::is_khepera")]
    pub task: Task,
    /// The maze task (`[maze]`), under `task = "maze"`; only its defaults otherwise (not written).
    #[serde(default, skip_serializing_if = "MazeSettings::is_default")]
    pub maze: MazeSettings,
}

/// What is evolved (`task`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Task {
    /// The paper's Khepera, its IR tables and its net, in `environment`.
    #[default]
    Khepera,
    /// Kheperax's maze task: a disk robot with lasers and bumpers, driven by an MLP (`[maze]`).
    Maze,
    /// Kheperax's target task: the maze robot rewarded minus its distance to the maze's target
    /// each step, its episode ending inside the target (`[maze]`, a map with a `[maze.target]`).
    MazeTarget,
    /// Kheperax's final-distance task: -1 a step until the target is reached, and minus 100
    /// times the distance left at the end if it is not (`[maze]`, a map with a `[maze.target]`).
    MazeFinalDistance,
}

impl Task {
    /// The paper's task.
    pub fn is_khepera(&self) -> bool {
        *self == Task::Khepera
    }
}

/// The maze task (`[maze]`): which maze, how long an episode, how large the policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MazeSettings {
    /// A built-in maze's name or a maze file's path; the maze itself in resolved settings
    /// (`maze.map`).
    pub map: MazeSource,
    /// Steps in an episode (`maze.episode_steps`).
    pub episode_steps: usize,
    /// The policy's hidden ReLU units (`maze.hidden_units`).
    pub hidden_units: usize,
}

impl Default for MazeSettings {
    /// Kheperax's task as its config gives it: the standard maze, 1000 steps, 8 hidden units.
    fn default() -> MazeSettings {
        MazeSettings {
            map: MazeSource::Named("kheperax-standard".into()),
            episode_steps: 1000,
            hidden_units: 8,
        }
    }
}

/// Where a maze comes from (`maze.map`): a name or a path, or the maze itself, as resolved settings
/// (a run's `settings.toml`) hold it, so that they are a complete record of the experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum MazeSource {
    /// A built-in maze's name (`kheperax-standard`) or a maze file's path.
    Named(String),
    /// The maze itself.
    Inline(Box<MazeFile>),
}

impl<'de> Deserialize<'de> for MazeSource {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        match toml::Value::deserialize(d)? {
            toml::Value::String(name) => Ok(MazeSource::Named(name)),
            table @ toml::Value::Table(_) => MazeFile::deserialize(table)
                .map(|f| MazeSource::Inline(Box::new(f)))
                .map_err(|e| D::Error::custom(format!("a maze table: {}", e.message()))),
            other => Err(D::Error::custom(format!(
                "a maze: a built-in name (kheperax-standard), a maze file's path, or a maze table, not {}",
                other.type_str()
            ))),
        }
    }
}

impl MazeSettings {
    /// Whether these are the defaults, unread: what the Khepera's settings hold.
    pub fn is_default(&self) -> bool {
        *self == MazeSettings::default()
    }

    /// The maze, once the settings are resolved (`Settings::from_layers` reads a named one in).
    pub fn file(&self) -> Option<&MazeFile> {
        match &self.map {
            MazeSource::Inline(f) => Some(f),
            MazeSource::Named(_) => None,
        }
    }

    /// The maze named, read in and checked; `origin` names the settings in errors.
    fn resolved(&self, origin: &str) -> Result<MazeFile, InputError> {
        match &self.map {
            MazeSource::Named(name) => {
                MazeFile::load(name).map_err(|e| e.within(format!("{origin}: maze.map")))
            }
            MazeSource::Inline(f) => {
                f.validate(&format!("{origin} [maze.map]"))?;
                Ok((**f).clone())
            }
        }
    }
}

/// The inputs of a maze policy: one per laser, and the two bumpers.
pub fn maze_inputs(lasers: usize) -> usize {
    lasers + 2
}

/// The genes of a maze policy of `inputs` and `hidden` units: each layer's weights then its biases.
pub fn maze_genome_len(inputs: usize, hidden: usize) -> usize {
    (inputs + 1) * hidden + (hidden + 1) * 2
}

/// How an individual is scored (`[evaluation]`): it lives `lives` lives in `environment` and in
/// each of `environments`, each from its own seeded random pose, and its fitness is the lives'
/// fitnesses combined. One life in one environment is the paper's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationSettings {
    /// Lives per environment (`evaluation.lives`).
    pub lives: usize,
    /// Training environments besides `environment` (`evaluation.environments`).
    pub environments: Vec<EnvironmentSource>,
    /// How the lives' fitnesses combine into the individual's (`evaluation.combine`).
    pub combine: Combine,
    /// With `combine = "quantile"`: which, from 0 (the worst life) to 1 (the best)
    /// (`evaluation.quantile`).
    pub quantile: f32,
}

impl EvaluationSettings {
    /// How many lives an individual lives: `lives` in each training environment.
    pub fn lives_per_individual(&self) -> usize {
        self.lives * (1 + self.environments.len())
    }
}

/// How an individual's lives combine into its fitness (`evaluation.combine`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Combine {
    /// The mean over the lives.
    Mean,
    /// The worst life's: a champion must do well everywhere.
    Min,
    /// The `evaluation.quantile` of the lives' fitnesses, interpolated linearly between them.
    Quantile,
}

/// What a run keeps on disk beyond its results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSettings {
    /// Every individual of every generation (`population.csv`), the largest file of a run.
    pub population: PopulationFile,
}

/// Whether and how a run keeps `population.csv` (`output.population`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PopulationFile {
    /// `population.csv`.
    Csv,
    /// `population.csv.gz`.
    Gzip,
    /// None: `replay --run` then has only `best.json` and `stats.csv` to go on.
    None,
}

/// Which of the paper's two sets of experiments a run belongs to (`mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Set 1: the net drives the whole life.
    ObstacleAvoidance,
    /// Set 2: a battery, and homing to the charger under the lamp when it is low.
    Modular,
}

/// The modular mode (`[modular]`): the battery, and when homing takes over from the net.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModularSettings {
    /// A full battery, in steps: one unit a step; empty ends the life (`modular.battery_steps`).
    pub battery_steps: usize,
    /// Homing starts when the battery is down to this share of a full one (`modular.low_fraction`).
    pub low_fraction: f32,
    /// While homing, the net drives when the highest IR activation is above this
    /// (`modular.obstacle_threshold`).
    pub obstacle_threshold: f32,
    /// The light follower steers only when the brightest ambient sensor reads more than this above
    /// the dimmest; else the net explores (`modular.light_threshold`).
    pub light_threshold: f32,
    /// The follower goes forward when the light is within this angle of the heading, else turns
    /// toward it (`modular.follow_dead_zone_deg`).
    pub follow_dead_zone_deg: f32,
    /// After the net avoided an obstacle while homing, it drives this many more steps
    /// (`modular.avoid_persistence_steps`).
    pub avoid_persistence_steps: usize,
    /// Entering the charging area refills the battery while avoiding too; false: only while homing
    /// (`modular.charge_while_avoiding`).
    pub charge_while_avoiding: bool,
}

/// The Khepera body (`[robot]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSettings {
    /// The body's radius.
    pub radius_mm: f32,
    /// The distance between the wheels.
    pub wheel_base_mm: f32,
    /// The wheels' top speed, `v_max`.
    pub v_max_mm_per_s: f32,
    /// One control step's duration.
    pub step_secs: f32,
    /// The IR sensors' directions, counter-clockwise from the heading: where the cones are drawn
    /// and the light follower steers by (the readings come from the tables).
    pub sensor_angles_deg: [f32; NUM_SENSORS],
    /// How far the sensor cones are drawn, from the body's surface.
    pub sensor_range_mm: f32,
    /// What a move that would overlap an object or a wall does (`robot.blocked_move`).
    pub blocked_move: BlockedMove,
}

/// What a move that would overlap an object or a wall does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BlockedMove {
    /// The robot stays where it was, heading unchanged.
    Block,
}

/// Noise on the sensor readings after clipping, clipped again to [0, 1] (`sensors.noise`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Noise {
    /// No noise.
    None,
    /// Uniform in `±noise_amplitude`.
    Uniform,
    /// Gaussian, with `noise_amplitude` as its standard deviation.
    Gaussian,
}

/// The sensors (`[sensors]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSettings {
    /// Which of the 8 IR sensors feed the net; the others read 0 and their weights are ignored
    /// (`sensors.used`).
    pub used: Vec<usize>,
    /// How a gap is looked up in the tables (`sensors.distance_lookup`).
    pub distance_lookup: DistanceLookup,
    /// Which way the tables' angle index runs (`sensors.angle_index`).
    pub angle_index: AngleIndex,
    /// The readings' noise (`sensors.noise`).
    pub noise: Noise,
    /// The noise's half-width (uniform) or standard deviation (gaussian)
    /// (`sensors.noise_amplitude`).
    pub noise_amplitude: f32,
}

/// The controller (`[controller]`): the paper's perceptron, or a net beyond it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSettings {
    /// `theta`: a step unit or binary output is 1 when its sum reaches it (`controller.threshold`).
    pub threshold: f32,
    /// Units in a hidden layer between the inputs and the outputs; 0 is the paper's perceptron.
    pub hidden_units: usize,
    /// The hidden units' activation.
    pub activation: Activation,
    /// An Elman-style context: last step's hidden activations, or last step's outputs, read again
    /// by the first layer as extra inputs.
    pub recurrent: Recurrence,
    /// What the two outputs drive: the paper's four actions, or the two wheels directly.
    pub motors: Motors,
}

/// The hidden units' activation (`controller.activation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// 1 when the unit's sum reaches `controller.threshold`, else 0 (the paper's outputs).
    Step,
    /// `tanh` of the unit's sum.
    Tanh,
}

/// The context the first layer reads besides the IR inputs (`controller.recurrent`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Recurrence {
    /// No context: the paper's feed-forward net.
    None,
    /// The hidden layer's last activations feed the hidden layer (Elman).
    Hidden,
    /// The outputs' last values feed the first layer (Jordan).
    Output,
}

/// What the two outputs drive (`controller.motors`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Motors {
    /// Two binary outputs, `y_j = net_j >= threshold`, choose one of the four actions.
    Actions,
    /// Two outputs `tanh(net_j)` are the left and right wheel speeds as fractions of `v_max`.
    Wheels,
}

impl ControllerSettings {
    /// The paper's perceptron (threshold 0).
    pub fn perceptron() -> ControllerSettings {
        ControllerSettings {
            threshold: 0.0,
            hidden_units: 0,
            activation: Activation::Step,
            recurrent: Recurrence::None,
            motors: Motors::Actions,
        }
    }

    /// The same net, up to its threshold: genomes of one fit the other.
    pub fn same_structure(&self, other: &ControllerSettings) -> bool {
        // Without a hidden layer the activation has no unit to act on.
        let activation = |c: &ControllerSettings| (c.hidden_units > 0).then_some(c.activation);
        (self.hidden_units, activation(self), self.recurrent, self.motors)
            == (other.hidden_units, activation(other), other.recurrent, other.motors)
    }

    /// The paper's perceptron: no hidden layer, no context, four actions.
    pub fn is_perceptron(&self) -> bool {
        self.hidden_units == 0 && self.recurrent == Recurrence::None && self.motors == Motors::Actions
    }

    /// How many context units the first layer reads.
    pub fn context_units(&self) -> usize {
        match self.recurrent {
            Recurrence::None => 0,
            Recurrence::Hidden => self.hidden_units,
            Recurrence::Output => 2,
        }
    }

    /// The genome's length: layer by layer, each unit's weights then the layer's biases.
    pub fn genome_len(&self) -> usize {
        let first_inputs = NUM_SENSORS + self.context_units();
        match self.hidden_units {
            0 => 2 * first_inputs + 2,
            h => h * first_inputs + h + 2 * h + 2,
        }
    }
}

/// The `Δv` of the fitness (`fitness.speed_difference`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedDifference {
    /// `|vL - vR| / 2vmax`, the text's "algebraic difference between the signed speeds".
    SignedDifference,
    /// `|vL + vR| / 2vmax`, as equation 4 is printed.
    PrintedSum,
}

/// Which IR readings the fitness's activation term `i` is the highest of
/// (`fitness.activation_term`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActivationTerm {
    /// The readings the net acted on this step (frozen sensors read 0).
    Sensed,
    /// The readings sensed again at the pose after the move.
    AfterMove,
}

/// What a blocked move scores (`fitness.blocked_speeds`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BlockedSpeeds {
    /// Its commanded wheel speeds: the motors turned.
    Commanded,
    /// Zero speed.
    Zero,
}

/// The fitness, where the paper can be read two ways (`[fitness]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitnessSettings {
    /// The `Δv` term (`fitness.speed_difference`).
    pub speed_difference: SpeedDifference,
    /// Which readings the activation term uses (`fitness.activation_term`).
    pub activation_term: ActivationTerm,
    /// What a blocked move scores (`fitness.blocked_speeds`).
    pub blocked_speeds: BlockedSpeeds,
}

/// When a window spent in one cell kills (`kill.one_cell`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OneCellRule {
    /// Any window spent in one cell kills (SPEC's literal reading).
    Always,
    /// A window in one cell kills when every step turned (spinning) or none did (stuck); a robot
    /// that both turned and moved is manoeuvring, not spinning or standing still.
    Pure,
}

/// The kill rule (`[kill]`): a life whose last `window_steps` positions lie in one or two cells may
/// be ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KillSettings {
    /// Whether the rule ends lives at all (`kill.enabled`).
    pub enabled: bool,
    /// When a window in one cell kills (`kill.one_cell`).
    pub one_cell: OneCellRule,
    /// How many of the latest positions (one after each step) the rule looks at
    /// (`kill.window_steps`).
    pub window_steps: usize,
    /// The side of the square cells the arena is cut into (`kill.cell_size_mm`).
    pub cell_size_mm: f32,
    /// A window in two cells kills (oscillating) when the robot switched between them at least this
    /// often (`kill.oscillation_min_switches`).
    pub oscillation_min_switches: usize,
}

/// The recombination (`ga.crossover`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CrossoverKind {
    /// One-point crossover (Table 1).
    OnePoint,
    /// Extended intermediate recombination (Figure 2), extending by `ga.eir_extension`.
    Eir,
    /// Iso-line variation (Vassiliades and Mouret 2018), MAP-Elites' own: the first parent
    /// moved by Gaussian noise of `ga.iso_sigma` and along the line to the second by a Gaussian
    /// step of `ga.line_sigma` times their difference (`line_sigma = 0` is Gaussian variation).
    IsoLine,
}

/// The mutation (`ga.mutation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MutationKind {
    /// Random gene resetting in `[ga.reset_min, ga.reset_max)` (Table 1).
    Reset,
    /// Creep: a uniform step in `±ga.creep_step`.
    Creep,
}

/// The evolutionary algorithm and its operators (`[ga]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaSettings {
    /// Individuals per generation (`ga.population`).
    pub population: usize,
    /// Bred generations after generation 0, the random population: `0..=generations` are evaluated
    /// (`ga.generations`).
    pub generations: usize,
    /// The maximum life, in steps (`ga.life_steps`).
    pub life_steps: usize,
    /// Initial genes are `random(init_levels) / init_divisor`: integers `0..init_levels`
    /// (`ga.init_levels`).
    pub init_levels: u32,
    /// What the initial integers are divided by (`ga.init_divisor`).
    pub init_divisor: f32,
    /// How many of the best are carried over unchanged (`ga.elitism`).
    pub elitism: usize,
    /// The share of the ranked population both parents are drawn from (`ga.truncation`).
    pub truncation: f32,
    /// The recombination (`ga.crossover`).
    pub crossover: CrossoverKind,
    /// The chance that a child is recombined rather than a copy of its first parent
    /// (`ga.crossover_probability`).
    pub crossover_probability: f32,
    /// How far past either parent EIR may go, as a fraction of their difference
    /// (`ga.eir_extension`).
    pub eir_extension: f32,
    /// The mutation (`ga.mutation`).
    pub mutation: MutationKind,
    /// The chance, per gene, that it mutates (`ga.mutation_probability`).
    pub mutation_probability: f32,
    /// The lower end of a reset gene's range (`ga.reset_min`).
    pub reset_min: f32,
    /// The upper end of a reset gene's range, excluded (`ga.reset_max`).
    pub reset_max: f32,
    /// Creep's largest step (`ga.creep_step`).
    pub creep_step: f32,
    /// Whether a reward-modulated Hebbian rule changes the life's copy of the weights, the paper's
    /// perceptron only (`ga.lifetime_learning`).
    pub lifetime_learning: bool,
    /// That rule's rate (`ga.learning_rate`).
    pub learning_rate: f32,
    /// How many of the last generation's best are tested for the final best
    /// (`ga.final_candidates`).
    pub final_candidates: usize,
    /// Test lives per candidate for the final best; 0: the best of the last generation
    /// (`ga.final_test_lives`).
    pub final_test_lives: usize,
    /// Random poses tried for a collision-free start before giving up (`ga.start_pose_attempts`).
    pub start_pose_attempts: usize,
    /// A start pose's least gap to every object (`ga.start_clearance_mm`).
    pub start_clearance_mm: f32,
    /// Start from a genome instead of random genes: its file, or (in a run's resolved settings)
    /// its genes. Absent: random (the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed_genome: Option<SeedGenome>,
    /// Each gene of a seeded population's copies is mutated with this probability.
    pub seed_mutation_probability: f32,
    /// The paper's GA, NSGA-II over `objectives`, or MAP-Elites over `descriptors`.
    pub algorithm: Algorithm,
    /// What NSGA-II maximises (docs/model.md).
    pub objectives: Vec<Objective>,
    /// Iso-line variation's Gaussian noise per gene (`ga.iso_sigma`).
    pub iso_sigma: f32,
    /// Iso-line variation's step along the line between the parents (`ga.line_sigma`).
    pub line_sigma: f32,
    /// MAP-Elites' behaviour descriptors, each in 0..1 (docs/model.md; `ga.descriptors`).
    pub descriptors: Vec<Descriptor>,
    /// MAP-Elites' grid: cells along each descriptor, in their order (`ga.archive_cells`).
    pub archive_cells: Vec<usize>,
    /// What the QD-score subtracts from each elite's fitness (`ga.qd_score_offset`): the fitness
    /// an empty cell is worth, so that every elite adds to the score.
    pub qd_score_offset: f32,
}

impl GaSettings {
    /// How many genomes a generation breeds for the next: the population, or under NSGA-II its
    /// survivors and as many children.
    pub fn bred_len(&self) -> usize {
        match self.algorithm {
            Algorithm::Paper | Algorithm::MapElites => self.population,
            Algorithm::Nsga2 => self.population.saturating_mul(2),
        }
    }

    /// How many cells MAP-Elites' grid has: the product of `archive_cells`.
    pub fn archive_len(&self) -> usize {
        self.archive_cells.iter().fold(1usize, |n, c| n.saturating_mul(*c))
    }

    /// How many individuals generation `generation` evaluates (and `population.csv` ranks): the
    /// random population at 0, then what the one before bred.
    pub fn evaluated_len(&self, generation: usize) -> usize {
        if generation == 0 { self.population } else { self.bred_len() }
    }
}

/// Where a seeded population's genome comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SeedGenome {
    /// A genome file (best.json), read when the run starts.
    File(String),
    /// The genes themselves: what a run's settings.toml holds, so that it reruns alone.
    Genes(Vec<f32>),
}

/// The evolutionary algorithm (`ga.algorithm`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Algorithm {
    /// Table 1: truncation selection, elitism, one scalar fitness.
    Paper,
    /// NSGA-II: non-dominated sorting and crowding distance over several objectives.
    Nsga2,
    /// MAP-Elites (Mouret and Clune 2015): a grid archive over behaviour descriptors, the best
    /// of each cell kept, each batch bred from elites drawn at random from it.
    MapElites,
}

/// What a life did, as one of MAP-Elites' behaviour descriptors: each in 0..1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Descriptor {
    /// Where the life ended, across the arena: 0 at its left wall, 1 at its right.
    FinalX,
    /// Where the life ended, up the arena: 0 at its bottom wall, 1 at its top.
    FinalY,
    /// Speed and straightness, `V * sqrt(1 - dv)` a step (NSGA-II's navigation).
    Speed,
    /// Clear of obstacles, `1 - i` a step (NSGA-II's clearance).
    Clearance,
    /// Energy saved, `1 - V` a step (NSGA-II's energy).
    Energy,
    /// The share of the kill grid's cells visited (NSGA-II's coverage).
    Coverage,
}

impl Descriptor {
    /// The descriptor's name in files: `final_x`, `final_y`, `speed`, ...
    pub fn name(self) -> &'static str {
        match self {
            Descriptor::FinalX => "final_x",
            Descriptor::FinalY => "final_y",
            Descriptor::Speed => "speed",
            Descriptor::Clearance => "clearance",
            Descriptor::Energy => "energy",
            Descriptor::Coverage => "coverage",
        }
    }
}

/// The objectives NSGA-II can maximise, each a mean over the life's maximum steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Speed and straightness: `V * sqrt(1 - dv)` a step.
    Navigation,
    /// Staying clear of obstacles: `1 - i` a step (`i` the highest IR activation).
    Clearance,
    /// Energy saved: `1 - V` a step (`V` the wheels' mean speed over `v_max`).
    Energy,
    /// The area covered: the kill grid's cells visited, over the life's maximum steps.
    Coverage,
}

impl Algorithm {
    /// Whether it selects by what a life adds up besides its fitness (each life then keeps a
    /// tally of it, `sim::LifeTally`).
    pub fn keeps_tally(self) -> bool {
        matches!(self, Algorithm::Nsga2 | Algorithm::MapElites)
    }

    /// Whether it selects over several objectives (its recording and report show them).
    pub fn is_multi_objective(self) -> bool {
        matches!(self, Algorithm::Nsga2)
    }
}

impl Objective {
    /// The objective's name in files: `navigation`, `clearance`, `energy`, `coverage`.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Navigation => "navigation",
            Objective::Clearance => "clearance",
            Objective::Energy => "energy",
            Objective::Coverage => "coverage",
        }
    }
}

/// Deep merge: tables merge key by key, anything else in `over` replaces `base`.
pub fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) if k != "environment" && k != "map" => {
                merge(b, o)
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// The most kill-grid cells along a side of the arena: positions stay exact cell numbers.
pub const MAX_CELLS_PER_SIDE: f32 = 1.0e6;
/// The most cells NSGA-II's coverage keeps a bit for, in every life.
pub const MAX_COVERAGE_CELLS: f32 = 4_194_304.0;

/// The largest seed: settings files are TOML, whose integers are signed 64-bit.
pub const MAX_SEED: u64 = i64::MAX as u64;

/// The largest population's genes in all (`ga.population`, twice that under NSGA-II, times the
/// genome's length): about 80 MB a copy, which breeding keeps two of.
pub const MAX_POPULATION_GENES: usize = 20_000_000;
/// NSGA-II sorts its 2 x population individuals by comparing every pair.
pub const MAX_NSGA2_POPULATION: usize = 2_000;
/// The largest gene a child is bred with (`±`): a bred gene beyond it is set to it, so that genes
/// stay finite whatever the variation.
pub const MAX_GENE: f32 = 1.0e6;
/// The most cells a MAP-Elites grid may have (`ga.archive_cells` multiplied).
pub const MAX_ARCHIVE_CELLS: usize = 1_000_000;
/// The most behaviour descriptors a MAP-Elites grid may have.
pub const MAX_DESCRIPTORS: usize = 4;
/// The most test lives a candidate for the final best (`ga.final_test_lives`) or a study's report
/// may have.
pub const MAX_TEST_LIVES: usize = 10_000;

/// A name that can name a folder and a file on every system: 1 to 64 of `A-Z a-z 0-9 . - _`, not
/// starting with `.` or `-` (no hidden file, no flag, no `..`).
pub fn is_valid_name(name: &str) -> bool {
    (1..=64).contains(&name.len())
        && !name.starts_with(['.', '-'])
        && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_'))
}

/// `text` as a name that can name a folder and a file ([`is_valid_name`]): other characters become
/// `-`, runs of them one, at most 64 characters (`run` for none).
pub fn file_name(text: &str) -> String {
    let mut out = String::new();
    for c in text.chars() {
        let c = if c.is_ascii_alphanumeric() || matches!(c, '.' | '_') { c } else { '-' };
        if !(c == '-' && out.ends_with('-')) {
            out.push(c);
        }
    }
    let out: String = out.trim_matches(|c| c == '-' || c == '.').chars().take(64).collect();
    let out = out.trim_end_matches(['-', '.']).to_string();
    if out.is_empty() { "run".into() } else { out }
}

/// What the command-line flags may set for the Khepera only: under `task = "maze"` they are refused.
const KHEPERA_ONLY: [&str; 6] = ["environment", "ga.life_steps", "sensors", "tables", "robot", "controller"];

/// The origin of the layer that a program's command-line flags make: an error there names the flag.
pub const FLAGS_ORIGIN: &str = "command-line flags";

/// Whether `table` sets the dotted `path` (`ga.population`; an index such as `genomes[3]` ends it).
fn sets(table: &toml::Table, path: &str) -> bool {
    let mut keys = path.split('.').map(|k| k.split('[').next().unwrap_or(k));
    let mut at = table;
    loop {
        let Some(key) = keys.next() else { return true };
        match at.get(key) {
            Some(toml::Value::Table(t)) => at = t,
            Some(_) => return true,
            None => return false,
        }
    }
}

impl Settings {
    /// The defaults with `overlays` merged over them in order, each `(origin, table)`, checked. A
    /// bad value is blamed on the layer it came from: the last that sets the field, or else the
    /// first after which the settings no longer hold.
    pub fn from_layers(overlays: &[(String, toml::Table)]) -> Result<Settings, InputError> {
        let defaults: toml::Table =
            toml::from_str(DEFAULT_SETTINGS).map_err(|e| InputError::toml("<builtin default.toml>", &e))?;
        let merged = |layers: &[(String, toml::Table)]| {
            let mut table = defaults.clone();
            for (_, layer) in layers {
                merge(&mut table, layer.clone());
            }
            table
        };
        let origin_of =
            |k: usize| overlays.get(k).map_or("<builtin default.toml>", |l| l.0.as_str()).to_string();
        let last = overlays.len().checked_sub(1);
        let settings = match Self::resolve(merged(overlays), &last.map_or(origin_of(0), origin_of)) {
            Ok(settings) => settings,
            Err(e) => {
                if let InputError::Field { field, expected, .. } = &e
                    && let Some(k) = overlays.iter().rposition(|(_, t)| sets(t, field))
                {
                    return Err(InputError::Field {
                        file: origin_of(k),
                        field: field.clone(),
                        expected: expected.clone(),
                    });
                }
                // The first layer after which the settings fail takes the blame.
                let first_bad = (1..=overlays.len())
                    .find_map(|k| Self::resolve(merged(&overlays[..k]), &origin_of(k - 1)).err());
                return Err(first_bad.unwrap_or(e));
            }
        };
        // What the settings name outside themselves, checked now so that an error names the
        // layer that named it: the environment (and the cells over its arena), the tables, the
        // seed genome.
        let set_by = |path: &str| {
            overlays.iter().rposition(|(_, t)| sets(t, path)).map_or(origin_of(usize::MAX), origin_of)
        };
        if settings.is_maze()
            && let Some((_, flags)) = overlays.iter().find(|(origin, _)| origin == FLAGS_ORIGIN)
            && let Some(key) = KHEPERA_ONLY.iter().find(|k| sets(flags, k))
        {
            return Err(InputError::Field {
                file: FLAGS_ORIGIN.into(),
                field: (*key).into(),
                expected: "no --env, --life-steps, --sensors or --tables under task = \"maze\": the maze's \
                           world, episode and sensors are [maze]'s"
                    .into(),
            });
        }
        let environment = match &settings.environment {
            EnvironmentSource::Inline(spec) => {
                spec.validate(&format!("{} [environment]", set_by("environment")))?;
                spec.clone()
            }
            EnvironmentSource::Named(name) => EnvironmentSpec::load(name)
                .map_err(|e| e.within(format!("{}: environment", set_by("environment"))))?,
        };
        let cells_origin = ["kill.cell_size_mm", "environment", "ga.algorithm"]
            .iter()
            .find_map(|p| overlays.iter().rposition(|(_, t)| sets(t, p)))
            .map_or(origin_of(usize::MAX), origin_of);
        settings.check_environment(&environment, &cells_origin)?;
        settings.training_environments(&set_by("evaluation.environments"))?;
        settings.check_paths(&set_by("tables"), &set_by("ga.seed_genome"))?;
        // A folder of tables is kept by its absolute path: the resolved settings a run writes
        // then name the same tables wherever the run is repeated or resumed from.
        let mut settings = settings;
        if let TablesSource::Folder(dir) = &settings.tables
            && let Ok(absolute) = std::fs::canonicalize(dir)
        {
            settings.tables = TablesSource::Folder(absolute);
        }
        Ok(settings)
    }

    /// The tables folder and the seed genome file the settings name are there.
    fn check_paths(&self, tables_origin: &str, seed_origin: &str) -> Result<(), InputError> {
        if let TablesSource::Folder(dir) = &self.tables
            && !dir.is_dir()
        {
            return Err(InputError::Field {
                file: tables_origin.into(),
                field: "tables".into(),
                expected: format!(
                    "\"builtin\" or a folder holding wall.sam, round.sam, small.sam and light.sam, not `{}` (no such \
                     folder)",
                    dir.display()
                ),
            });
        }
        if let Some(SeedGenome::File(path)) = &self.ga.seed_genome
            && !std::path::Path::new(path).is_file()
        {
            return Err(InputError::Field {
                file: seed_origin.into(),
                field: "ga.seed_genome".into(),
                expected: format!("a genome file (as best.json), not `{path}` (no such file)"),
            });
        }
        Ok(())
    }

    /// What the settings need of their environment: kill-grid cells few enough along a side to
    /// number exactly, and under an algorithm that keeps a tally (whose coverage marks each cell
    /// visited, every life) few enough in all.
    pub fn check_environment(&self, environment: &EnvironmentSpec, origin: &str) -> Result<(), InputError> {
        let cell = self.kill.cell_size_mm;
        let (w, h) = (environment.arena.width_mm / cell, environment.arena.height_mm / cell);
        let expected = if w.max(h) > MAX_CELLS_PER_SIDE {
            format!("a cell of at least 1/{MAX_CELLS_PER_SIDE} of the arena's side")
        } else if self.ga.algorithm.keeps_tally() && w.ceil() * h.ceil() > MAX_COVERAGE_CELLS {
            format!("cells large enough that the coverage tally has at most {MAX_COVERAGE_CELLS} of them")
        } else {
            return Ok(());
        };
        Err(InputError::Field {
            file: origin.into(),
            field: "kill.cell_size_mm".into(),
            expected: format!(
                "{expected}: {cell} mm cells over `{}`'s {} x {} mm arena are {:.0} x {:.0}",
                environment.name,
                environment.arena.width_mm,
                environment.arena.height_mm,
                w.ceil(),
                h.ceil()
            ),
        })
    }

    fn resolve(table: toml::Table, origin: &str) -> Result<Settings, InputError> {
        let mut settings = Settings::deserialize(table).map_err(|e| InputError::Syntax {
            file: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        // The maze is read in before the checks: its lasers set the genome's length.
        if settings.is_maze() {
            settings.maze.map = MazeSource::Inline(Box::new(settings.maze.resolved(origin)?));
        }
        settings.validate(origin)?;
        Ok(settings)
    }

    /// The default settings alone, checked.
    pub fn defaults() -> Result<Settings, InputError> {
        Self::from_layers(&[])
    }

    /// A settings layer (a `--config` file's TOML) parsed, not yet merged or checked; `origin`
    /// names it in errors.
    pub fn parse_layer(text: &str, origin: &str) -> Result<toml::Table, InputError> {
        toml::from_str(text).map_err(|e| InputError::toml(origin, &e))
    }

    /// Every range serde cannot check, section by section; an error names `origin`.
    pub fn validate(&self, origin: &str) -> Result<(), InputError> {
        let ck = Check { origin };
        check_name(&ck, self)?;
        check_robot(&ck, self)?;
        check_sensors(&ck, self)?;
        check_controller(&ck, self)?;
        check_kill(&ck, self)?;
        check_ga(&ck, self)?;
        check_ga_operators(&ck, self)?;
        check_modular(&ck, self)?;
        check_evaluation(&ck, self)?;
        check_maze(&ck, self)?;
        check_archive_genes(&ck, self)
    }

    /// The genome's length: the Khepera's net's, or the maze policy's.
    pub fn genome_len(&self) -> usize {
        match (self.is_maze(), self.maze.file()) {
            (true, Some(m)) => {
                maze_genome_len(maze_inputs(m.maze.robot.laser_angles_deg.len()), self.maze.hidden_units)
            }
            _ => self.controller.genome_len(),
        }
    }

    /// Whether it evolves the maze task's robot.
    pub fn is_maze(&self) -> bool {
        matches!(self.task, Task::Maze | Task::MazeTarget | Task::MazeFinalDistance)
    }

    /// Set 2: the modular mode.
    pub fn is_modular(&self) -> bool {
        self.mode == Mode::Modular
    }

    /// The training environments besides `environment` (`evaluation.environments`), loaded and
    /// checked against the settings; an error names `origin` and the list's entry.
    pub fn training_environments(&self, origin: &str) -> Result<Vec<EnvironmentSpec>, InputError> {
        self.evaluation
            .environments
            .iter()
            .enumerate()
            .map(|(i, source)| {
                let within = format!("{origin}: evaluation.environments[{i}]");
                let spec = match source {
                    EnvironmentSource::Named(name) => {
                        EnvironmentSpec::load(name).map_err(|e| e.within(within.clone()))?
                    }
                    EnvironmentSource::Inline(spec) => {
                        spec.validate(&within)?;
                        spec.clone()
                    }
                };
                self.check_environment(&spec, &within)?;
                if self.is_modular() && !spec.has_charger() {
                    return Err(InputError::Field {
                        file: origin.into(),
                        field: format!("evaluation.environments[{i}]"),
                        expected: format!(
                            "environments with a [lamp] and a [charging_area] for the modular mode (env1 has both), \
                             not `{}`",
                            spec.name
                        ),
                    });
                }
                Ok(spec)
            })
            .collect()
    }

    /// The environment these settings name, loaded and checked.
    pub fn environment_spec(&self) -> Result<EnvironmentSpec, InputError> {
        match &self.environment {
            EnvironmentSource::Named(n) => EnvironmentSpec::load(n),
            EnvironmentSource::Inline(spec) => {
                spec.validate("settings [environment]")?;
                Ok(spec.clone())
            }
        }
    }

    /// The settings as TOML. Every float in them is an f32: each is written in its shortest form
    /// (0.1, not 0.10000000149011612), which reads back to the same f32.
    pub fn to_toml(&self) -> String {
        fn shorten(v: &mut toml::Value) {
            match v {
                toml::Value::Float(f) => {
                    if let Ok(short) = format!("{}", *f as f32).parse::<f64>() {
                        *f = short;
                    }
                }
                toml::Value::Array(a) => a.iter_mut().for_each(shorten),
                toml::Value::Table(t) => t.iter_mut().for_each(|(_, v)| shorten(v)),
                _ => {}
            }
        }
        match toml::Value::try_from(self) {
            Ok(mut v) => {
                shorten(&mut v);
                toml::to_string(&v).unwrap_or_else(|e| format!("# settings could not be written: {e}\n"))
            }
            Err(e) => format!("# settings could not be written: {e}\n"),
        }
    }
}

/// What the checks of one settings layer share: where the settings came from, for the errors.
struct Check<'a> {
    origin: &'a str,
}

impl Check<'_> {
    fn field(&self, name: &str, expected: &str) -> InputError {
        InputError::Field { file: self.origin.into(), field: name.into(), expected: expected.into() }
    }

    fn positive(&self, name: &str, v: f32, max: f32) -> Result<(), InputError> {
        if v.is_finite() && v > 0.0 && v <= max {
            Ok(())
        } else {
            Err(self.field(name, &format!("a finite number above 0 and at most {max}, not {v}")))
        }
    }

    fn prob(&self, name: &str, v: f32) -> Result<(), InputError> {
        if (0.0..=1.0).contains(&v) {
            Ok(())
        } else {
            Err(self.field(name, &format!("a probability in 0..1, not {v}")))
        }
    }
}

/// The run's name can name its folder and its recording.
fn check_name(ck: &Check<'_>, settings: &Settings) -> Result<(), InputError> {
    if !is_valid_name(&settings.name) {
        return Err(ck.field(
            "name",
            &format!(
                "a name of 1 to 64 letters, digits, '.', '-' or '_' that does not start with '.' or '-' (it \
                 names the output folder and the recording), not `{}`",
                settings.name
            ),
        ));
    }
    Ok(())
}

/// The body, its speed and its sensors' directions.
fn check_robot(ck: &Check<'_>, settings: &Settings) -> Result<(), InputError> {
    let r = &settings.robot;
    ck.positive("robot.radius_mm", r.radius_mm, 1.0e4)?;
    ck.positive("robot.wheel_base_mm", r.wheel_base_mm, 1.0e4)?;
    ck.positive("robot.v_max_mm_per_s", r.v_max_mm_per_s, 1.0e5)?;
    ck.positive("robot.step_secs", r.step_secs, 100.0)?;
    ck.positive("robot.sensor_range_mm", r.sensor_range_mm, 1.0e4)?;
    if r.v_max_mm_per_s * r.step_secs >= r.radius_mm {
        return Err(ck.field(
            "robot.v_max_mm_per_s",
            "a speed that moves the robot less than its radius per step (so it cannot pass through walls)",
        ));
    }
    if r.sensor_angles_deg.iter().any(|a| !a.is_finite()) {
        return Err(ck.field(
            "robot.sensor_angles_deg",
            &format!("8 finite angles in degrees, not {:?}", r.sensor_angles_deg),
        ));
    }
    Ok(())
}

/// The sensors that feed the net, and their noise.
fn check_sensors(ck: &Check<'_>, settings: &Settings) -> Result<(), InputError> {
    let s = &settings.sensors;
    if s.used.is_empty()
        || s.used.iter().any(|&i| i >= NUM_SENSORS)
        || (1..s.used.len()).any(|i| s.used[..i].contains(&s.used[i]))
    {
        return Err(ck.field(
            "sensors.used",
            &format!("a list of distinct sensor numbers 0..7, at least one, not {:?}", s.used),
        ));
    }
    if !(s.noise_amplitude.is_finite() && (0.0..=1.0).contains(&s.noise_amplitude)) {
        return Err(
            ck.field("sensors.noise_amplitude", &format!("a number in 0..1, not {}", s.noise_amplitude))
        );
    }
    Ok(())
}

/// The net's structure, and what may go with it.
fn check_controller(ck: &Check<'_>, settings: &Settings) -> Result<(), InputError> {
    let c = &settings.controller;
    if !c.threshold.is_finite() {
        return Err(ck.field("controller.threshold", &format!("a finite number, not {}", c.threshold)));
    }
    if c.hidden_units > 64 {
        return Err(ck.field(
            "controller.hidden_units",
            &format!("a number of hidden units 0..64, not {}", c.hidden_units),
        ));
    }
    if c.recurrent == Recurrence::Hidden && c.hidden_units == 0 {
        return Err(ck.field(
            "controller.recurrent",
            "\"none\" or \"output\" without a hidden layer: \"hidden\" needs controller.hidden_units above 0",
        ));
    }
    if settings.ga.lifetime_learning && !c.is_perceptron() {
        return Err(ck.field(
            "ga.lifetime_learning",
            "false with this controller: lifetime learning changes the paper's perceptron only \
             (controller.hidden_units = 0, recurrent = \"none\", motors = \"actions\")",
        ));
    }
    Ok(())
}

/// The kill rule's window and cells.
fn check_kill(ck: &Check<'_>, settings: &Settings) -> Result<(), InputError> {
    let k = &settings.kill;
    if !(1..=10_000).contains(&k.window_steps) {
        return Err(
            ck.field("kill.window_steps", &format!("a number of steps 1..10000, not {}", k.window_steps))
        );
    }
    ck.positive("kill.cell_size_mm", k.cell_size_mm, 1.0e5)?;
    if k.oscillation_min_switches >= k.window_steps {
        return Err(ck.field(
            "kill.oscillation_min_switches",
            &format!(
                "fewer switches than kill.window_steps ({}), not {}",
                k.window_steps, k.oscillation_min_switches
            ),
        ));
    }
    Ok(())
}

/// The genetic algorithm's sizes: population, generations, lives, elites, the final test.
fn check_ga(ck: &Check<'_>, settings: &Settings) -> Result<(), InputError> {
    let g = &settings.ga;
    if !(1..=100_000).contains(&g.population) {
        return Err(ck.field("ga.population", &format!("a population size 1..100000, not {}", g.population)));
    }
    if g.generations > 1_000_000 {
        return Err(
            ck.field("ga.generations", &format!("a number of generations 0..1000000, not {}", g.generations))
        );
    }
    if !(1..=1_000_000).contains(&g.life_steps) {
        return Err(ck.field("ga.life_steps", &format!("a number of steps 1..1000000, not {}", g.life_steps)));
    }
    if g.init_levels == 0 {
        return Err(ck.field("ga.init_levels", "an integer above 0"));
    }
    ck.positive("ga.init_divisor", g.init_divisor, 1.0e12)?;
    if g.algorithm == Algorithm::Paper && g.elitism >= g.population {
        return Err(ck.field(
            "ga.elitism",
            &format!("fewer elites than the population size ({}), not {}", g.population, g.elitism),
        ));
    }
    if !(g.truncation.is_finite() && g.truncation > 0.0 && g.truncation <= 1.0) {
        return Err(ck.field("ga.truncation", &format!("a fraction in (0, 1], not {}", g.truncation)));
    }
    if !(1..=100_000).contains(&g.final_candidates) {
        return Err(ck.field(
            "ga.final_candidates",
            "a number of candidates 1..100000 (at most the population are tested)",
        ));
    }
    if g.final_test_lives > MAX_TEST_LIVES {
        return Err(ck.field(
            "ga.final_test_lives",
            &format!("a number of lives 0..{MAX_TEST_LIVES}, not {}", g.final_test_lives),
        ));
    }
    let genes = g.bred_len().saturating_mul(settings.genome_len());
    if genes > MAX_POPULATION_GENES {
        return Err(ck.field(
            "ga.population",
            &format!(
                "a population whose genomes hold at most {MAX_POPULATION_GENES} genes in all: {} genomes of {} \
                 genes is {genes}",
                g.bred_len(),
                settings.genome_len()
            ),
        ));
    }
    if g.algorithm == Algorithm::Nsga2 && g.population > MAX_NSGA2_POPULATION {
        return Err(ck.field(
            "ga.population",
            &format!(
                "at most {MAX_NSGA2_POPULATION} under NSGA-II, whose sorting compares every pair of its \
                 2 x population individuals, not {}",
                g.population
            ),
        ));
    }
    if !(1..=100_000_000).contains(&g.start_pose_attempts) {
        return Err(ck.field(
            "ga.start_pose_attempts",
            &format!("a number 1..100000000, not {}", g.start_pose_attempts),
        ));
    }
    if !(g.start_clearance_mm.is_finite() && g.start_clearance_mm >= 0.0) {
        return Err(ck.field(
            "ga.start_clearance_mm",
            &format!("a finite clearance, 0 or more, not {}", g.start_clearance_mm),
        ));
    }
    Ok(())
}

/// The genetic algorithm's rates and its operators' ranges, the seed genome, the objectives.
fn check_ga_operators(ck: &Check<'_>, settings: &Settings) -> Result<(), InputError> {
    let g = &settings.ga;
    ck.prob("ga.crossover_probability", g.crossover_probability)?;
    ck.prob("ga.mutation_probability", g.mutation_probability)?;
    if !(g.eir_extension.is_finite() && (0.0..=10.0).contains(&g.eir_extension)) {
        return Err(ck.field("ga.eir_extension", &format!("a number in 0..10, not {}", g.eir_extension)));
    }
    if !(g.reset_min.is_finite() && g.reset_max.is_finite() && g.reset_min < g.reset_max) {
        return Err(ck.field(
            "ga.reset_min",
            &format!(
                "finite bounds with ga.reset_min < ga.reset_max, not {} and {}",
                g.reset_min, g.reset_max
            ),
        ));
    }
    ck.positive("ga.creep_step", g.creep_step, 1.0e6)?;
    if !(g.learning_rate.is_finite() && g.learning_rate >= 0.0) {
        return Err(
            ck.field("ga.learning_rate", &format!("a finite rate, 0 or more, not {}", g.learning_rate))
        );
    }
    ck.prob("ga.seed_mutation_probability", g.seed_mutation_probability)?;
    if let Some(SeedGenome::Genes(genes)) = &g.seed_genome {
        let len = settings.genome_len();
        if genes.len() != len || genes.iter().any(|v| !v.is_finite()) {
            return Err(ck.field(
                "ga.seed_genome",
                &format!("{len} finite genes for the controller, or a genome file's path"),
            ));
        }
    }
    if g.algorithm == Algorithm::Nsga2
        && (!(2..=4).contains(&g.objectives.len())
            || (1..g.objectives.len()).any(|i| g.objectives[..i].contains(&g.objectives[i])))
    {
        return Err(ck.field(
            "ga.objectives",
            "2 to 4 distinct objectives for NSGA-II among navigation, clearance, energy, coverage",
        ));
    }
    for (name, sigma) in [("ga.iso_sigma", g.iso_sigma), ("ga.line_sigma", g.line_sigma)] {
        if !(sigma.is_finite() && (0.0..=1.0e6).contains(&sigma)) {
            return Err(ck.field(name, &format!("a standard deviation in 0..1000000, not {sigma}")));
        }
    }
    check_archive(ck, g)
}

/// MAP-Elites' grid: one to four distinct descriptors, each with 1 or more cells, and not too
/// many cells in all.
fn check_archive(ck: &Check<'_>, g: &GaSettings) -> Result<(), InputError> {
    if !g.qd_score_offset.is_finite() {
        return Err(ck.field("ga.qd_score_offset", &format!("a finite number, not {}", g.qd_score_offset)));
    }
    if g.algorithm != Algorithm::MapElites {
        return Ok(());
    }
    let d = &g.descriptors;
    if !(1..=MAX_DESCRIPTORS).contains(&d.len()) || (1..d.len()).any(|i| d[..i].contains(&d[i])) {
        return Err(ck.field(
            "ga.descriptors",
            &format!(
                "1 to {MAX_DESCRIPTORS} distinct descriptors for MAP-Elites among final_x, final_y, speed, \
                 clearance, energy, coverage"
            ),
        ));
    }
    let cells = &g.archive_cells;
    if cells.len() != d.len() || cells.contains(&0) || g.archive_len() > MAX_ARCHIVE_CELLS {
        return Err(ck.field(
            "ga.archive_cells",
            &format!(
                "one number of cells (1 or more) per descriptor, {} of them, at most {MAX_ARCHIVE_CELLS} cells \
                 in all, not {cells:?}",
                d.len()
            ),
        ));
    }
    Ok(())
}

/// The archive's files hold a genome for every cell (`archive.npz`, empty ones NaN): cells times
/// genes bounded as a population's genes are.
fn check_archive_genes(ck: &Check<'_>, settings: &Settings) -> Result<(), InputError> {
    let g = &settings.ga;
    let genes = g.archive_len().saturating_mul(settings.genome_len());
    if g.algorithm == Algorithm::MapElites && genes > MAX_POPULATION_GENES {
        return Err(ck.field(
            "ga.archive_cells",
            &format!(
                "a grid whose cells' genomes hold at most {MAX_POPULATION_GENES} genes in all (archive.npz keeps \
                 one a cell): {} cells of {} genes is {genes}",
                g.archive_len(),
                settings.genome_len()
            ),
        ));
    }
    Ok(())
}

/// The modular mode's battery and light follower.
fn check_evaluation(ck: &Check<'_>, settings: &Settings) -> Result<(), InputError> {
    let e = &settings.evaluation;
    if !(1..=1000).contains(&e.lives) {
        return Err(
            ck.field("evaluation.lives", &format!("1 to 1000 lives per environment, not {}", e.lives))
        );
    }
    if e.environments.len() > 16 {
        return Err(ck.field(
            "evaluation.environments",
            &format!("at most 16 training environments besides `environment`, not {}", e.environments.len()),
        ));
    }
    if !(e.quantile.is_finite() && (0.0..=1.0).contains(&e.quantile)) {
        return Err(ck.field("evaluation.quantile", &format!("a quantile in 0..1, not {}", e.quantile)));
    }
    Ok(())
}

/// The maze task's own settings, and what of the rest it can run with: the paper's GA or
/// MAP-Elites over the final position (NSGA-II's objectives are the Khepera's IR and kill-grid
/// sums), one life (an episode is deterministic), its own policy.
fn check_maze(ck: &Check<'_>, settings: &Settings) -> Result<(), InputError> {
    if !settings.is_maze() {
        if !settings.maze.is_default() {
            return Err(
                ck.field("maze", "no [maze] for the Khepera: it is the maze task's, with task = \"maze\"")
            );
        }
        return Ok(());
    }
    let m = &settings.maze;
    if !(1..=100_000).contains(&m.episode_steps) {
        return Err(
            ck.field("maze.episode_steps", &format!("a number of steps 1..100000, not {}", m.episode_steps))
        );
    }
    if !(1..=1024).contains(&m.hidden_units) {
        return Err(ck.field("maze.hidden_units", &format!("1 to 1024 hidden units, not {}", m.hidden_units)));
    }
    let refuse = |field: &str, what: &str| {
        Err(ck.field(field, &format!("{what} under task = \"maze\" (or task = \"khepera\" for this)")))
    };
    let g = &settings.ga;
    if g.algorithm == Algorithm::Nsga2 {
        return refuse(
            "ga.algorithm",
            "\"paper\" or \"map_elites\": NSGA-II's objectives are the Khepera's (its IR readings and kill grid), \
             none of which a maze robot has",
        );
    }
    if let Some(d) = g.descriptors.iter().find(|d| !matches!(d, Descriptor::FinalX | Descriptor::FinalY)) {
        return refuse(
            "ga.descriptors",
            &format!("final_x and final_y, not `{}` (a maze life keeps only its final position)", d.name()),
        );
    }
    if settings.mode != Mode::ObstacleAvoidance {
        return refuse("mode", "\"obstacle_avoidance\"");
    }
    if settings.evaluation.lives != 1 || !settings.evaluation.environments.is_empty() {
        return refuse("evaluation", "one life in one maze (an episode is the same every time)");
    }
    if settings.ga.seed_genome.is_some() || settings.ga.lifetime_learning {
        return refuse("ga.seed_genome, ga.lifetime_learning", "neither");
    }
    Ok(())
}

fn check_modular(ck: &Check<'_>, settings: &Settings) -> Result<(), InputError> {
    let m = &settings.modular;
    if !(1..=1_000_000).contains(&m.battery_steps) {
        return Err(ck.field(
            "modular.battery_steps",
            &format!("a battery of 1..1000000 steps, not {}", m.battery_steps),
        ));
    }
    if !(m.low_fraction.is_finite() && (0.0..1.0).contains(&m.low_fraction)) {
        return Err(ck.field(
            "modular.low_fraction",
            &format!("a fraction of the battery in [0, 1), not {}", m.low_fraction),
        ));
    }
    for (name, v) in
        [("modular.obstacle_threshold", m.obstacle_threshold), ("modular.light_threshold", m.light_threshold)]
    {
        if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
            return Err(ck.field(name, &format!("an activation in 0..1, not {v}")));
        }
    }
    if !(m.follow_dead_zone_deg.is_finite() && (0.0..=180.0).contains(&m.follow_dead_zone_deg)) {
        return Err(ck.field(
            "modular.follow_dead_zone_deg",
            &format!("an angle in 0..180 degrees, not {}", m.follow_dead_zone_deg),
        ));
    }
    if m.avoid_persistence_steps > 10_000 {
        return Err(ck.field(
            "modular.avoid_persistence_steps",
            &format!("a number of steps 0..10000, not {}", m.avoid_persistence_steps),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_table_1() {
        let s = Settings::defaults().unwrap();
        assert_eq!(s.ga.population, 100);
        assert_eq!(s.ga.generations, 100);
        assert_eq!(s.ga.life_steps, 500);
        assert_eq!(s.ga.elitism, 1);
        assert_eq!(s.ga.truncation, 0.25);
        assert_eq!(s.ga.crossover, CrossoverKind::OnePoint);
        assert_eq!(s.ga.mutation, MutationKind::Reset);
        assert_eq!(s.controller.threshold, 0.0);
        assert_eq!(s.sensors.used.len(), 8);
    }

    #[test]
    fn resolved_settings_read_back_identically() {
        let mut s = Settings::defaults().unwrap();
        s.environment = EnvironmentSource::Inline(s.environment_spec().unwrap());
        let text = s.to_toml();
        let back =
            Settings::from_layers(&[("x.toml".into(), Settings::parse_layer(&text, "x.toml").unwrap())])
                .unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn maze_settings_hold_their_maze_and_read_back_identically() {
        let text = "task = \"maze\"\n[ga]\nalgorithm = \"map_elites\"\n";
        let s = Settings::from_layers(&[("m.toml".into(), Settings::parse_layer(text, "m.toml").unwrap())])
            .unwrap();
        let maze = s.maze.file().expect("the maze is read in");
        assert_eq!((maze.name.as_str(), s.genome_len()), ("kheperax-standard", 66));
        let written = s.to_toml();
        let back =
            Settings::from_layers(&[("x.toml".into(), Settings::parse_layer(&written, "x.toml").unwrap())])
                .unwrap();
        assert_eq!(back, s, "a run's settings.toml, the maze inline, is the same experiment");
        assert_eq!(back.to_toml(), written);
    }

    #[test]
    fn bad_values_name_their_field() {
        for (text, field) in [
            ("[ga]\npopulation = 0", "ga.population"),
            ("[evaluation]\nlives = 0", "evaluation.lives"),
            ("[evaluation]\nquantile = 1.5", "evaluation.quantile"),
            ("[evaluation]\nenvironments = [\"env9\"]", "evaluation.environments[0]"),
            ("[evaluation]\nenvironments = [1]", "not an integer"),
            ("[evaluation]\nenvironments = [{ name = \"e\", heigth_mm = 5 }]", "unknown field `heigth_mm`"),
            (
                "environment = \"env1\"\nmode = \"modular\"\n[evaluation]\nenvironments = [\"env1\", \"env2\"]",
                "evaluation.environments[1]",
            ),
            ("[ga]\ntruncation = 1.5", "ga.truncation"),
            ("[ga]\nmutation_probability = -0.1", "ga.mutation_probability"),
            ("[sensors]\nused = [0, 9]", "sensors.used"),
            ("[ga]\nelitism = 100", "ga.elitism"),
        ] {
            let layer = Settings::parse_layer(text, "bad.toml").unwrap();
            let e = Settings::from_layers(&[("bad.toml".into(), layer)]).unwrap_err().to_string();
            assert!(e.contains("bad.toml") && e.contains(field), "{e}");
        }
        let layer = Settings::parse_layer("[ga]\npopulaton = 5", "typo.toml").unwrap();
        let e = Settings::from_layers(&[("typo.toml".into(), layer)]).unwrap_err().to_string();
        assert!(e.contains("popul"), "{e}");
    }
}
