//! The Khepera body (`[robot]`): its size, its speed, its sensors' directions.

use serde::{Deserialize, Serialize};

use super::sensors::NUM_SENSORS;
use super::{Check, Settings};
use crate::error::InputError;

/// The Khepera body (`[robot]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSettings {
    /// The body's radius.
    pub radius_mm: f32,
    /// The distance between the wheels.
    pub wheel_base_mm: f32,
    /// The wheels' top speed, `v_max`.
    pub v_max_mm_per_s: f32,
    /// One control step's duration.
    pub step_secs: f32,
    /// The IR sensors' directions, counter-clockwise from the heading: where the cones are drawn
    /// and the light follower steers by (the readings come from the tables).
    pub sensor_angles_deg: [f32; NUM_SENSORS],
    /// How far the sensor cones are drawn, from the body's surface.
    pub sensor_range_mm: f32,
    /// What a move that would overlap an object or a wall does (`robot.blocked_move`).
    pub blocked_move: BlockedMove,
}

/// What a move that would overlap an object or a wall does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BlockedMove {
    /// The robot stays where it was, heading unchanged.
    Block,
}

impl Settings {
    /// The body, its speed and its sensors' directions.
    pub(super) fn check_robot(&self, ck: &Check<'_>) -> Result<(), InputError> {
        let Some(k) = self.khepera() else { return Ok(()) };
        let r = &k.robot;
        ck.positive("robot.radius_mm", r.radius_mm, 1.0e4)?;
        ck.positive("robot.wheel_base_mm", r.wheel_base_mm, 1.0e4)?;
        ck.positive("robot.v_max_mm_per_s", r.v_max_mm_per_s, 1.0e5)?;
        ck.positive("robot.step_secs", r.step_secs, 100.0)?;
        ck.positive("robot.sensor_range_mm", r.sensor_range_mm, 1.0e4)?;
        if r.v_max_mm_per_s * r.step_secs >= r.radius_mm {
            return Err(ck.field(
                "robot.v_max_mm_per_s",
                "a speed that moves the robot less than its radius per step (so it cannot pass through walls)",
            ));
        }
        if r.sensor_angles_deg.iter().any(|a| !a.is_finite()) {
            return Err(ck.field(
                "robot.sensor_angles_deg",
                &format!("8 finite angles in degrees, not {:?}", r.sensor_angles_deg),
            ));
        }
        Ok(())
    }
}
