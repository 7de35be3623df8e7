//! How an individual is scored (`[evaluation]`): its lives, its environments, how they combine.

use serde::{Deserialize, Serialize};

use super::{Check, EnvironmentSource, Settings};
use crate::error::InputError;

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

impl Settings {
    /// The lives per environment, the training environments, the quantile.
    pub(super) fn check_evaluation(&self, ck: &Check<'_>) -> Result<(), InputError> {
        let e = &self.evaluation;
        if !(1..=1000).contains(&e.lives) {
            return Err(
                ck.field("evaluation.lives", &format!("1 to 1000 lives per environment, not {}", e.lives))
            );
        }
        if e.environments.len() > 16 {
            return Err(ck.field(
                "evaluation.environments",
                &format!(
                    "at most 16 training environments besides `environment`, not {}",
                    e.environments.len()
                ),
            ));
        }
        if !(e.quantile.is_finite() && (0.0..=1.0).contains(&e.quantile)) {
            return Err(ck.field("evaluation.quantile", &format!("a quantile in 0..1, not {}", e.quantile)));
        }
        Ok(())
    }
}
