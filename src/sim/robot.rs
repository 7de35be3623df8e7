//! The Khepera body: its pose, and the exact differential-drive motion of each action.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use crate::spec::{Action, RobotSettings};

/// Where the robot is and where it faces.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// The centre's x.
    pub x_mm: f32,
    /// The centre's y (up).
    pub y_mm: f32,
    /// Counter-clockwise from +x, in (-pi, pi].
    pub heading_rad: f32,
}

impl Pose {
    /// The centre as a point.
    pub fn position(&self) -> Point2<f32> {
        Point2::new(self.x_mm, self.y_mm)
    }
}

/// One step's motion in the robot's own frame, precomputed per action.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// How far the centre moves along the heading the step starts with.
    pub forward_mm: f32,
    /// How far it moves to the left of that heading.
    pub left_mm: f32,
    /// The heading's change, counter-clockwise.
    pub turn_rad: f32,
    /// The left wheel's speed.
    pub v_left_mm_per_s: f32,
    /// The right wheel's speed.
    pub v_right_mm_per_s: f32,
}

impl Motion {
    /// The exact arc of a differential drive holding wheel speeds `(vl, vr)` for `dt` seconds.
    pub fn arc(vl_mm_per_s: f32, vr_mm_per_s: f32, wheel_base_mm: f32, dt_secs: f32) -> Motion {
        let (sl, sr) = (vl_mm_per_s * dt_secs, vr_mm_per_s * dt_secs);
        let dist = 0.5 * (sl + sr);
        let turn = (sr - sl) / wheel_base_mm;
        let (forward, left) = if turn.abs() < 1e-9 {
            (dist, 0.0)
        } else {
            let r = dist / turn;
            (r * turn.sin(), r * (1.0 - turn.cos()))
        };
        Motion {
            forward_mm: forward,
            left_mm: left,
            turn_rad: turn,
            v_left_mm_per_s: vl_mm_per_s,
            v_right_mm_per_s: vr_mm_per_s,
        }
    }

    /// The motion of action `a` at the robot's full speed over one control step.
    pub fn of_action(a: Action, robot: &RobotSettings) -> Motion {
        let (l, r) = a.wheel_factors();
        Motion::arc(l * robot.v_max_mm_per_s, r * robot.v_max_mm_per_s, robot.wheel_base_mm, robot.step_secs)
    }

    /// The pose after this motion from `p`.
    #[inline]
    pub fn apply(&self, p: &Pose) -> Pose {
        self.apply_with(p, p.heading_rad.sin_cos())
    }

    /// As `apply`, with the heading's `(sin, cos)` already known (a life keeps them until it turns).
    #[inline]
    pub fn apply_with(&self, p: &Pose, (s, c): (f32, f32)) -> Pose {
        Pose {
            x_mm: p.x_mm + self.forward_mm * c - self.left_mm * s,
            y_mm: p.y_mm + self.forward_mm * s + self.left_mm * c,
            heading_rad: wrap_angle(p.heading_rad + self.turn_rad),
        }
    }
}

/// Into (-pi, pi].
#[inline]
pub fn wrap_angle(a: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let mut a = a;
    if a > PI {
        a -= TAU;
    } else if a <= -PI {
        a += TAU;
    } else {
        return a;
    }
    if a > PI || a <= -PI { (a + PI).rem_euclid(TAU) - PI } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arcs_move_as_a_differential_drive() {
        let straight = Motion::arc(80.0, 80.0, 53.0, 0.1);
        assert!(
            (straight.forward_mm - 8.0).abs() < 1e-6 && straight.left_mm == 0.0 && straight.turn_rad == 0.0
        );
        let spin = Motion::arc(-80.0, 80.0, 53.0, 0.1);
        assert!(spin.forward_mm.abs() < 1e-6 && spin.left_mm.abs() < 1e-6);
        assert!((spin.turn_rad - 16.0 / 53.0).abs() < 1e-6);
        // A quarter circle of radius 100 mm: left wheel on radius 73.5, right on 126.5.
        let quarter = std::f32::consts::FRAC_PI_2;
        let arc = Motion::arc(73.5 * quarter, 126.5 * quarter, 53.0, 1.0);
        assert!((arc.forward_mm - 100.0).abs() < 1e-3 && (arc.left_mm - 100.0).abs() < 1e-3, "{arc:?}");
        let p = arc.apply(&Pose { x_mm: 0.0, y_mm: 0.0, heading_rad: quarter });
        assert!((p.x_mm + 100.0).abs() < 1e-3 && (p.y_mm - 100.0).abs() < 1e-3);
        assert!((wrap_angle(p.heading_rad) - std::f32::consts::PI).abs() < 1e-5);
    }
}
