//! Kheperax's target task (`task = "maze_target"`, `kheperax/tasks/target.py`): the maze robot
//! rewarded minus its distance to the target after each step, the episode ending at the first step
//! that leaves it strictly inside the target's radius (that step counted, every later one masked).

use super::stepper::Reward;
use crate::sim::Pose;
use crate::spec::MazeFile;

/// The target and its radius, in mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// The target's centre.
    pub position_mm: [f32; 2],
    /// Inside this distance of it the episode ends.
    pub radius_mm: f32,
}

impl Target {
    /// The target of `file`, if it has one.
    pub fn of(file: &MazeFile) -> Option<Target> {
        file.maze.target.as_ref().map(|t| Target { position_mm: t.position_mm, radius_mm: t.radius_mm })
    }

    /// The distance from `p` to the target, in the maze's unit, as Kheperax computes it (f32).
    pub fn distance(&self, p: &Pose, unit_mm: f32) -> f32 {
        let dx = self.position_mm[0] / unit_mm - p.x_mm / unit_mm;
        let dy = self.position_mm[1] / unit_mm - p.y_mm / unit_mm;
        (dx * dx + dy * dy).sqrt()
    }

    /// Whether `p` is inside the target (Kheperax's strict `<`).
    pub fn reached(&self, p: &Pose, unit_mm: f32) -> bool {
        self.distance(p, unit_mm) < self.radius_mm / unit_mm
    }
}

/// The target task's reward.
pub struct ToTarget(pub Target);

impl Reward for ToTarget {
    fn reward(&self, _: [f32; 2], after: &Pose, unit_mm: f32, _: bool) -> (f32, bool) {
        let d = self.0.distance(after, unit_mm);
        (-d, d < self.0.radius_mm / unit_mm)
    }

    fn target(&self) -> Option<Target> {
        Some(self.0)
    }

    fn task_name(&self) -> &'static str {
        "the target task"
    }

    fn fitness_words(&self) -> &'static str {
        "minus the distance to the target"
    }
}
