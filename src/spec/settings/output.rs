//! What a run keeps on disk beyond its results (`[output]`).

use serde::{Deserialize, Serialize};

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
