//! The maze tasks' settings (`[maze]`): which maze, how long an episode, how large the policy,
//! and what of the rest it runs with.

use serde::{Deserialize, Serialize};

use super::ga::{Algorithm, Descriptor};
use super::{Check, Settings};
use crate::error::{InputError, Origin};
use crate::spec::maze::MazeFile;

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
    /// The maze, once the settings are resolved (`Settings::from_layers` reads a named one in).
    pub fn file(&self) -> Option<&MazeFile> {
        match &self.map {
            MazeSource::Inline(f) => Some(f),
            MazeSource::Named(_) => None,
        }
    }

    /// The maze named, read in and checked; `origin` names the settings in errors.
    pub(super) fn resolved(&self, origin: &Origin) -> Result<MazeFile, InputError> {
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

impl Settings {
    /// The maze task's own settings, and what of the rest it can run with: MAP-Elites over the
    /// final position, speed or energy (NSGA-II's objectives are checked as every task's are),
    /// one life (an episode is deterministic), its own policy.
    pub(super) fn check_maze(&self, ck: &Check<'_>) -> Result<(), InputError> {
        let Some(m) = self.task.maze() else { return Ok(()) };
        if !(1..=100_000).contains(&m.episode_steps) {
            return Err(ck.field(
                "maze.episode_steps",
                &format!("a number of steps 1..100000, not {}", m.episode_steps),
            ));
        }
        if !(1..=1024).contains(&m.hidden_units) {
            return Err(
                ck.field("maze.hidden_units", &format!("1 to 1024 hidden units, not {}", m.hidden_units))
            );
        }
        let refuse = |field: &str, what: &str| {
            Err(ck.field(field, &format!("{what} under task = \"maze\" (or task = \"khepera\" for this)")))
        };
        let g = &self.ga;
        let maze_descriptor = |d: &Descriptor| {
            matches!(d, Descriptor::FinalX | Descriptor::FinalY | Descriptor::Speed | Descriptor::Energy)
        };
        if g.algorithm == Algorithm::MapElites
            && let Some(d) = g.map_elites.descriptors.iter().find(|d| !maze_descriptor(d))
        {
            return refuse(
                "ga.map_elites.descriptors",
                &format!(
                    "final_x, final_y, speed or energy, not `{}` (a maze robot has no IR readings and no kill grid)",
                    d.name()
                ),
            );
        }
        if self.evaluation.lives != 1 || !self.evaluation.environments.is_empty() {
            return refuse("evaluation", "one life in one maze (an episode is the same every time)");
        }
        if self.ga.seed_genome.is_some() || self.ga.lifetime_learning {
            return refuse("ga.seed_genome, ga.lifetime_learning", "neither");
        }
        Ok(())
    }
}
