//! What is evolved (`task`) and the settings that belong to it. `task` is the tag of the settings'
//! shape: the Khepera task owns `environment`, `tables`, `mode` and the sections `[robot]`,
//! `[sensors]`, `[controller]`, `[fitness]`, `[kill]` and `[modular]`; the maze tasks own
//! `[maze]`. A key another task owns is an unknown field of the chosen one, refused here once.

use serde::{Deserialize, Serialize};

use super::{
    ControllerSettings, EnvironmentSource, FitnessSettings, KillSettings, MazeSettings, Mode,
    ModularSettings, Objective, RobotSettings, SensorSettings, TablesSource,
};
use crate::error::{InputError, Origin};

/// What is evolved (`task`): the tag the settings' shape follows.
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
    /// Every task, as the settings name them.
    pub const ALL: [Task; 4] = [Task::Khepera, Task::Maze, Task::MazeTarget, Task::MazeFinalDistance];

    /// The task's name in settings files (`task = "maze_target"`).
    pub fn name(self) -> &'static str {
        match self {
            Task::Khepera => "khepera",
            Task::Maze => "maze",
            Task::MazeTarget => "maze_target",
            Task::MazeFinalDistance => "maze_final_distance",
        }
    }

    /// The paper's task.
    pub fn is_khepera(&self) -> bool {
        *self == Task::Khepera
    }

    /// The top-level keys of the settings this task owns.
    pub fn keys(self) -> &'static [&'static str] {
        match self {
            Task::Khepera => &KHEPERA_KEYS,
            Task::Maze | Task::MazeTarget | Task::MazeFinalDistance => &["maze"],
        }
    }

    /// A task whose settings hold the top-level `key`, if one does.
    fn owner_of(key: &str) -> Option<Task> {
        Task::ALL.into_iter().find(|t| t.keys().contains(&key))
    }
}

const KHEPERA_KEYS: [&str; 9] =
    ["environment", "tables", "mode", "robot", "sensors", "controller", "fitness", "kill", "modular"];

/// The Khepera task's own settings (`task = "khepera"`, the default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KheperaSettings {
    /// The environment (`environment`).
    pub environment: EnvironmentSource,
    /// The sensor tables (`tables`).
    pub tables: TablesSource,
    /// Set 1 or Set 2 (`mode`).
    pub mode: Mode,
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
    /// The modular mode's battery and homing (`[modular]`).
    pub modular: ModularSettings,
}

/// A maze task's own settings: its `[maze]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MazeOwn {
    maze: MazeSettings,
}

/// The chosen task and the settings it owns: the one type that says which task it is.
#[derive(Debug, Clone, PartialEq)]
pub enum TaskSettings {
    /// The paper's Khepera in its arenas.
    Khepera(Box<KheperaSettings>),
    /// Kheperax's maze task in `[maze]`.
    Maze(MazeSettings),
    /// Kheperax's target task in `[maze]`.
    MazeTarget(MazeSettings),
    /// Kheperax's final-distance task in `[maze]`.
    MazeFinalDistance(MazeSettings),
}

impl TaskSettings {
    /// Which task it is, as `task` names it.
    pub fn kind(&self) -> Task {
        match self {
            TaskSettings::Khepera(_) => Task::Khepera,
            TaskSettings::Maze(_) => Task::Maze,
            TaskSettings::MazeTarget(_) => Task::MazeTarget,
            TaskSettings::MazeFinalDistance(_) => Task::MazeFinalDistance,
        }
    }

    /// The Khepera's settings, under the Khepera task.
    pub fn khepera(&self) -> Option<&KheperaSettings> {
        match self {
            TaskSettings::Khepera(k) => Some(k),
            _ => None,
        }
    }

    /// The Khepera's settings to change, under the Khepera task.
    pub fn khepera_mut(&mut self) -> Option<&mut KheperaSettings> {
        match self {
            TaskSettings::Khepera(k) => Some(k),
            _ => None,
        }
    }

    /// The maze's settings, under a maze task.
    pub fn maze(&self) -> Option<&MazeSettings> {
        match self {
            TaskSettings::Khepera(_) => None,
            TaskSettings::Maze(m) | TaskSettings::MazeTarget(m) | TaskSettings::MazeFinalDistance(m) => {
                Some(m)
            }
        }
    }

    /// The maze's settings to change, under a maze task.
    pub fn maze_mut(&mut self) -> Option<&mut MazeSettings> {
        match self {
            TaskSettings::Khepera(_) => None,
            TaskSettings::Maze(m) | TaskSettings::MazeTarget(m) | TaskSettings::MazeFinalDistance(m) => {
                Some(m)
            }
        }
    }

    /// The task's settings as the top-level keys of a settings file, `task` among them unless it
    /// is the Khepera (whose runs' `settings.toml` are as they were before there were tasks).
    pub(super) fn write_into(&self, table: &mut toml::Table) -> Result<(), toml::ser::Error> {
        let own = match self {
            TaskSettings::Khepera(k) => toml::Table::try_from(k)?,
            TaskSettings::Maze(m) | TaskSettings::MazeTarget(m) | TaskSettings::MazeFinalDistance(m) => {
                toml::Table::try_from(MazeOwn { maze: m.clone() })?
            }
        };
        if !self.kind().is_khepera() {
            table.insert("task".into(), self.kind().name().into());
        }
        table.extend(own);
        Ok(())
    }

    /// The task `table` names (`task`, the Khepera without it) and the settings it owns, taken
    /// out of `table`; a key another task owns is refused, naming it and the task that owns it.
    pub(super) fn take_from(table: &mut toml::Table, origin: &Origin) -> Result<TaskSettings, InputError> {
        let syntax = |message: String| InputError::Syntax { file: origin.clone(), message };
        let kind = match table.remove("task") {
            None => Task::Khepera,
            Some(v) => v.try_into::<Task>().map_err(|_| InputError::Field {
                file: origin.clone(),
                field: "task".into(),
                expected: format!("one of {}", Task::ALL.map(|t| format!("\"{}\"", t.name())).join(", ")),
            })?,
        };
        if let Some((key, owner)) = table.keys().find_map(|k| {
            Task::owner_of(k).filter(|_| !kind.keys().contains(&k.as_str())).map(|o| (k.clone(), o))
        }) {
            return Err(InputError::Field {
                file: origin.clone(),
                field: key.clone(),
                expected: format!(
                    "no `{key}` under task = \"{kind}\", for which it is an unknown field (that task's own settings \
                     are {own}): `{key}` belongs to task = \"{owner}\"; remove it, or set task = \"{owner}\"",
                    kind = kind.name(),
                    own = kind.keys().join(", "),
                    owner = owner.name()
                ),
            });
        }
        let own: toml::Table =
            kind.keys().iter().filter_map(|k| table.remove(*k).map(|v| (k.to_string(), v))).collect();
        let own = toml::Value::Table(own);
        Ok(match kind {
            Task::Khepera => TaskSettings::Khepera(Box::new(
                KheperaSettings::deserialize(own).map_err(|e| syntax(e.to_string().trim_end().into()))?,
            )),
            Task::Maze | Task::MazeTarget | Task::MazeFinalDistance => {
                let maze =
                    MazeOwn::deserialize(own).map_err(|e| syntax(e.to_string().trim_end().into()))?.maze;
                match kind {
                    Task::MazeTarget => TaskSettings::MazeTarget(maze),
                    Task::MazeFinalDistance => TaskSettings::MazeFinalDistance(maze),
                    _ => TaskSettings::Maze(maze),
                }
            }
        })
    }
}

/// What a task's genome drives: its layout, as `best.json` names it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GenomeShape<'a> {
    /// The Khepera's net of these settings (the paper's perceptron, or the general net).
    Net(&'a ControllerSettings),
    /// Kheperax's policy: an MLP of `inputs` (lasers and bumpers) to `hidden_units` ReLU units
    /// to two tanh wheel actions.
    Mlp {
        /// Its inputs.
        inputs: usize,
        /// Its ReLU units.
        hidden_units: usize,
    },
}

impl GenomeShape<'_> {
    /// Whether a genome of one drives the other: the same layout (a net's threshold and the
    /// like aside).
    pub fn same_structure(&self, other: &GenomeShape<'_>) -> bool {
        match (self, other) {
            (GenomeShape::Net(a), GenomeShape::Net(b)) => a.same_structure(b),
            (a @ GenomeShape::Mlp { .. }, b @ GenomeShape::Mlp { .. }) => a == b,
            _ => false,
        }
    }
}

impl TaskSettings {
    /// Where the task's lives happen, in one word for a run's name: the Khepera's environment
    /// (`env3`, `env1-modular`), a maze's name.
    pub fn world_word(&self) -> String {
        let stem = |e: &str| {
            std::path::Path::new(e)
                .file_stem()
                .map_or_else(|| e.to_string(), |s| s.to_string_lossy().into_owned())
        };
        match self {
            TaskSettings::Khepera(k) => {
                let env = match &k.environment {
                    EnvironmentSource::Named(e) => stem(e),
                    EnvironmentSource::Inline(spec) => spec.name.clone(),
                };
                if k.mode == Mode::Modular { format!("{env}-modular") } else { env }
            }
            TaskSettings::Maze(m) | TaskSettings::MazeTarget(m) | TaskSettings::MazeFinalDistance(m) => {
                match &m.map {
                    super::MazeSource::Named(name) => stem(name),
                    super::MazeSource::Inline(file) => file.name.clone(),
                }
            }
        }
    }

    /// The objectives NSGA-II can maximise under this task: what its lives tally. A maze robot
    /// has no IR readings and no kill grid, so neither clearance nor coverage.
    pub fn objectives(&self) -> &'static [Objective] {
        match self {
            TaskSettings::Khepera(_) => &[
                Objective::Navigation,
                Objective::Clearance,
                Objective::Energy,
                Objective::Coverage,
                Objective::Fitness,
            ],
            TaskSettings::Maze(_) | TaskSettings::MazeTarget(_) | TaskSettings::MazeFinalDistance(_) => {
                &[Objective::Fitness, Objective::Navigation, Objective::Energy]
            }
        }
    }

    /// The genome's layout under this task (a maze's inputs are 0 before its map is read in).
    pub fn genome_shape(&self) -> GenomeShape<'_> {
        match self {
            TaskSettings::Khepera(k) => GenomeShape::Net(&k.controller),
            TaskSettings::Maze(m) | TaskSettings::MazeTarget(m) | TaskSettings::MazeFinalDistance(m) => {
                let lasers = m.file().map(|f| f.maze.robot.laser_angles_deg.len());
                GenomeShape::Mlp {
                    inputs: lasers.map_or(0, super::maze_inputs),
                    hidden_units: m.hidden_units,
                }
            }
        }
    }
}

impl Task {
    /// The task the layers, merged in order, name (`task`; the Khepera when none does).
    pub(super) fn chosen_by<'a>(layers: impl IntoIterator<Item = &'a toml::Table>) -> Task {
        layers
            .into_iter()
            .filter_map(|l| l.get("task").cloned())
            .last()
            .and_then(|v| v.try_into::<Task>().ok())
            .unwrap_or_default()
    }

    /// `defaults` as a base for this task's settings: without the keys only other tasks own.
    pub(super) fn defaults_from(self, defaults: &toml::Table) -> toml::Table {
        defaults
            .iter()
            .filter(|(k, _)| self.keys().contains(&k.as_str()) || Task::owner_of(k).is_none())
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect()
    }
}
