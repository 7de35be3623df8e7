//! Set 1 or Set 2 (`mode`), and the modular mode's battery and homing (`[modular]`).

use serde::{Deserialize, Serialize};

use super::{Check, Settings};
use crate::error::InputError;

/// Which of the paper's two sets of experiments a run belongs to (`mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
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

impl Settings {
    /// The modular mode's battery and light follower.
    pub(super) fn check_modular(&self, ck: &Check<'_>) -> Result<(), InputError> {
        let Some(k) = self.khepera() else { return Ok(()) };
        let m = &k.modular;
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
        for (name, v) in [
            ("modular.obstacle_threshold", m.obstacle_threshold),
            ("modular.light_threshold", m.light_threshold),
        ] {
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
}
