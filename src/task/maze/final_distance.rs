//! Kheperax's final-distance task (`task = "maze_final_distance"`,
//! `kheperax/tasks/final_distance.py`, scored by its own play step): -1 each step; the episode ends
//! at the first step inside the target, and if it never gets there the last step adds minus 100
//! times the distance left. Fitness: -(k + 1) for the target reached at step k, else
//! -L - 100 d (L steps, d the final distance in the maze's unit).

use super::stepper::Reward;
use super::target::Target;
use crate::sim::Pose;

/// The final-distance task's reward.
pub struct FinalDistance(pub Target);

impl Reward for FinalDistance {
    fn reward(&self, _: [f32; 2], after: &Pose, unit_mm: f32, last: bool) -> (f32, bool) {
        let d = self.0.distance(after, unit_mm);
        if d < self.0.radius_mm / unit_mm {
            (-1.0, true)
        } else if last {
            (-1.0 + -100.0 * d, false)
        } else {
            (-1.0, false)
        }
    }

    fn target(&self) -> Option<Target> {
        Some(self.0)
    }

    fn task_name(&self) -> &'static str {
        "the final-distance task"
    }

    fn fitness_words(&self) -> &'static str {
        "-1 a step, less 100 x the distance left"
    }
}
