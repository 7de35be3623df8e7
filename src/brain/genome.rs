//! The genome: a controller's weights and biases, layer by layer (each unit's weights, then the
//! layer's biases); and the genome file (`best.json`), which says which controller it is for.
//!
//! The paper's perceptron (18 genes): `w[j][i]` at `j * 8 + i` for output `j` (0, 1) and input
//! `i` (0..8), then the biases `b_0` at 16 and `b_1` at 17.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::InputError;
use crate::spec::{ControllerSettings, GenomeShape, NUM_SENSORS, Settings};

/// The hand-made avoider (`assets/genomes/avoider.json`): a perceptron that lives its 500 steps in
/// every built-in environment, the benchmark's workload and the tests' reference.
pub const AVOIDER_GENOME: &str = include_str!("../../assets/genomes/avoider.json");

/// The length of the paper's perceptron's genome.
pub const GENOME_LEN: usize = 2 * NUM_SENSORS + 2;

/// A controller's genes: its weights and biases, layer by layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Genome(pub Vec<f32>);

impl Genome {
    /// The perceptron's weight from input `input` to output `output`.
    pub fn weight_index(output: usize, input: usize) -> usize {
        output * NUM_SENSORS + input
    }

    /// The perceptron's bias of output `output`.
    pub fn bias_index(output: usize) -> usize {
        2 * NUM_SENSORS + output
    }
}

/// A seed genome's file (`ga.seed_genome`) read now and its genes written into the settings (as
/// their environment is), checked against the controller they are to drive; genes already in
/// them are left as they are.
pub fn resolve_seed_genome(settings: &mut Settings) -> Result<(), InputError> {
    if let Some(crate::spec::SeedGenome::File(path)) = &settings.ga.seed_genome {
        let file = GenomeFile::load(Path::new(path))?;
        let genome = file.genome_for(path, settings)?;
        settings.ga.seed_genome = Some(crate::spec::SeedGenome::Genes(genome.0));
    }
    Ok(())
}

/// A genome file: what `best.json` holds and `replay --genome` and `test` read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenomeFile {
    /// Layer by layer: each unit's weights, then the layer's biases (the paper's perceptron:
    /// `w[j][i]` at `j * 8 + i`, then `b_0`, `b_1`).
    pub genes: Vec<f32>,
    /// The controller the genes are for; a file without one is for the paper's perceptron.
    #[serde(default)]
    pub controller: Option<ControllerSettings>,
    /// The generation the genome was taken from (a run's last).
    #[serde(default)]
    pub generation: Option<usize>,
    /// Its fitness in that generation's life.
    #[serde(default)]
    pub fitness: Option<f64>,
    /// The name of the run that evolved it.
    #[serde(default)]
    pub experiment: Option<String>,
    /// Mean fitness over the final test lives, when this is a run's final best.
    #[serde(default)]
    pub test_mean_fitness: Option<f64>,
    /// How many of the final test lives were killed.
    #[serde(default)]
    pub test_kills: Option<usize>,
    /// The maze task's policy the genes are for, when they are for one (`task = "maze"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub maze_policy: Option<MazePolicy>,
}

/// A maze task's policy, as a genome file names it: its inputs and hidden units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MazePolicy {
    /// Lasers and bumpers.
    pub inputs: usize,
    /// ReLU units.
    pub hidden_units: usize,
}

impl MazePolicy {
    /// The policy the settings' genome drives, if it is an MLP (Kheperax's).
    pub fn of(settings: &Settings) -> Option<MazePolicy> {
        match settings.task.genome_shape() {
            GenomeShape::Mlp { inputs, hidden_units } => Some(MazePolicy { inputs, hidden_units }),
            GenomeShape::Net(_) => None,
        }
    }
}

/// A controller's structure in words, for the errors that compare two.
fn structure(c: &ControllerSettings) -> String {
    format!(
        "{} hidden units ({:?}), recurrent {:?}, motors {:?}",
        c.hidden_units, c.activation, c.recurrent, c.motors
    )
    .to_lowercase()
}

impl GenomeFile {
    /// Reads a genome file (JSON).
    pub fn load(path: &Path) -> Result<GenomeFile, InputError> {
        let text = crate::error::read_text(path)?;
        serde_json::from_str(&text).map_err(|e| InputError::Syntax {
            file: path.into(),
            message: format!(
                "{e}: expected a JSON object with `genes` (18 numbers for the paper's perceptron)"
            ),
        })
    }

    /// The genome, checked against what the settings drive with it: the Khepera's controller
    /// ([`GenomeFile::genome_for_controller`]) or the maze task's policy, of the same structure as
    /// the file says, the length it takes, finite genes.
    pub fn genome_for(&self, origin: &str, settings: &Settings) -> Result<Genome, InputError> {
        let field = |name: &str, expected: String| InputError::Field {
            file: origin.into(),
            field: name.into(),
            expected,
        };
        let wanted = match settings.task.genome_shape() {
            GenomeShape::Mlp { inputs, hidden_units } => Ok(MazePolicy { inputs, hidden_units }),
            GenomeShape::Net(controller) => Err(controller),
        };
        match (wanted, self.maze_policy) {
            (Err(controller), None) => return self.genome_for_controller(origin, controller),
            (Err(_), Some(_)) => {
                return Err(field(
                    "maze_policy",
                    "a genome for the Khepera's controller, not a maze policy: give the settings it was evolved \
                     with (its run's settings.toml as --config)"
                        .into(),
                ));
            }
            (Ok(w), own) if own.is_some_and(|o| o != w) || self.controller.is_some() => {
                return Err(field(
                    "maze_policy",
                    format!(
                        "a maze policy of {} inputs and {} hidden units, as the settings drive: give the settings \
                         it was evolved with (its run's settings.toml as --config)",
                        w.inputs, w.hidden_units
                    ),
                ));
            }
            (Ok(_), _) => {}
        }
        let len = settings.genome_len();
        if self.genes.len() != len {
            return Err(field(
                "genes",
                format!("{len} numbers for the maze policy, not {}", self.genes.len()),
            ));
        }
        if let Some(i) = self.genes.iter().position(|v| !v.is_finite()) {
            return Err(field("genes", format!("finite numbers: gene {i} is not")));
        }
        Ok(Genome(self.genes.clone()))
    }

    /// The genome, checked against the controller it is to drive: the same structure as the file
    /// says it was evolved for, the length that structure takes, finite genes.
    pub fn genome_for_controller(
        &self,
        origin: &str,
        controller: &ControllerSettings,
    ) -> Result<Genome, InputError> {
        let field = |name: &str, expected: String| InputError::Field {
            file: origin.into(),
            field: name.into(),
            expected,
        };
        if let Some(own) = &self.controller
            && !own.same_structure(controller)
        {
            return Err(field(
                "controller",
                format!(
                    "a genome for the settings' controller ({}), not for {}: give the settings it was \
                     evolved with (its run's settings.toml as --config)",
                    structure(controller),
                    structure(own)
                ),
            ));
        }
        let len = controller.genome_len();
        if self.genes.len() != len {
            return Err(field(
                "genes",
                format!(
                    "{len} numbers for a controller of {}, not {}",
                    structure(controller),
                    self.genes.len()
                ),
            ));
        }
        if let Some(i) = self.genes.iter().position(|v| !v.is_finite()) {
            return Err(field("genes", format!("finite numbers: gene {i} is not")));
        }
        Ok(Genome(self.genes.clone()))
    }

    /// The genome of the paper's perceptron (18 genes).
    pub fn genome(&self, origin: &str) -> Result<Genome, InputError> {
        self.genome_for_controller(origin, &ControllerSettings::perceptron())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn maze_settings() -> Settings {
        let text = "task = \"maze\"\n[ga]\nalgorithm = \"map_elites\"\n";
        Settings::from_layers(&[("m.toml".into(), Settings::parse_layer(text, "m.toml").unwrap())]).unwrap()
    }

    fn file(
        genes: usize,
        maze_policy: Option<MazePolicy>,
        controller: Option<ControllerSettings>,
    ) -> GenomeFile {
        GenomeFile {
            genes: vec![0.5; genes],
            controller,
            generation: None,
            fitness: None,
            experiment: None,
            test_mean_fitness: None,
            test_kills: None,
            maze_policy,
        }
    }

    #[test]
    fn a_maze_policy_drives_only_the_maze_and_a_khepera_net_only_the_khepera() {
        let (maze, khepera) = (maze_settings(), Settings::defaults().unwrap());
        let policy = MazePolicy::of(&maze).expect("the maze's policy");
        assert_eq!(policy, MazePolicy { inputs: 5, hidden_units: 8 });
        assert_eq!(file(66, Some(policy), None).genome_for("g", &maze).unwrap().0.len(), 66);
        assert!(file(66, None, None).genome_for("g", &maze).is_ok(), "bare genes of the right length");
        let refused = |f: GenomeFile, s: &Settings| match f.genome_for("g", s) {
            Err(InputError::Field { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        assert_eq!(refused(file(65, Some(policy), None), &maze), "genes");
        let other = MazePolicy { hidden_units: 4, ..policy };
        assert_eq!(refused(file(66, Some(other), None), &maze), "maze_policy");
        assert_eq!(refused(file(18, None, Some(ControllerSettings::perceptron())), &maze), "maze_policy");
        assert_eq!(refused(file(66, Some(policy), None), &khepera), "maze_policy");
        assert_eq!(file(18, None, None).genome_for("g", &khepera).unwrap().0.len(), 18);
    }
}
