//! The sensors (`[sensors]`): which of the robot's 8 IR sensors feed the net, how their tables are
//! read, and their noise.

use serde::{Deserialize, Serialize};

use super::{Check, Settings};
use crate::error::InputError;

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

impl Settings {
    /// The sensors that feed the net, and their noise.
    pub(super) fn check_sensors(&self, ck: &Check<'_>) -> Result<(), InputError> {
        let Some(k) = self.khepera() else { return Ok(()) };
        let s = &k.sensors;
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
}
