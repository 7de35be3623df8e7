//! What a life added up besides its fitness, as NSGA-II's objectives and MAP-Elites'
//! descriptors read it.

use crate::sim::LifeOutcome;
use crate::spec::Objective;

/// A life's objectives (docs/model.md), each over the life's maximum steps, all maximised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objectives {
    /// Speed and straightness: `V * sqrt(1 - dv)` a step.
    pub navigation: f64,
    /// Obstacle avoidance: `1 - i` a step.
    pub clearance: f64,
    /// Energy saved: `1 - V` a step.
    pub energy: f64,
    /// Path length, as the share of the kill grid's cells visited.
    pub coverage: f64,
    /// The life's fitness, as its task scores it.
    pub fitness: f64,
}

impl Objectives {
    /// From a life's tally (zero without one), over `life_steps` (its maximum), each rounded to
    /// an f32 as recordings and figures keep them.
    pub fn of(outcome: &LifeOutcome, life_steps: usize) -> Objectives {
        let t = outcome.tally.unwrap_or_default();
        let n = life_steps.max(1) as f64;
        let per_step = |sum: f64| f64::from((sum / n) as f32);
        Objectives {
            navigation: per_step(t.speed),
            clearance: per_step(t.clearance),
            energy: per_step(t.effort_saved),
            coverage: f64::from(t.cells_visited as f32 / t.cells.max(1) as f32),
            fitness: f64::from(outcome.fitness as f32),
        }
    }

    /// The value of `objective`.
    pub fn get(&self, objective: Objective) -> f64 {
        match objective {
            Objective::Navigation => self.navigation,
            Objective::Clearance => self.clearance,
            Objective::Energy => self.energy,
            Objective::Coverage => self.coverage,
            Objective::Fitness => self.fitness,
        }
    }
}
