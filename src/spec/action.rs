//! The controller's four actions: what the brain chooses and the body carries out.

use serde::{Deserialize, Serialize};

/// The action chosen by the two binary outputs `(y1, y2)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// `(y1, y2) = (0, 0)`: both wheels forward at `v_max`.
    Forward,
    /// `(1, 0)`: both wheels backward at `v_max`.
    Backward,
    /// `(0, 1)`: on the spot, counter-clockwise.
    TurnLeft,
    /// `(1, 1)`: on the spot, clockwise.
    TurnRight,
}

impl Action {
    /// The four actions, in [`Action::index`] order.
    pub const ALL: [Action; 4] = [Action::Forward, Action::Backward, Action::TurnLeft, Action::TurnRight];

    /// The paper's table: (0,0) forward, (1,0) backward, (0,1) turn left, (1,1) turn right.
    #[inline]
    pub fn from_outputs(y1: bool, y2: bool) -> Action {
        match (y1, y2) {
            (false, false) => Action::Forward,
            (true, false) => Action::Backward,
            (false, true) => Action::TurnLeft,
            (true, true) => Action::TurnRight,
        }
    }

    /// The outputs `(y1, y2)` that choose the action: [`Action::from_outputs`] the other way.
    #[inline]
    pub fn outputs(self) -> [bool; 2] {
        match self {
            Action::Forward => [false, false],
            Action::Backward => [true, false],
            Action::TurnLeft => [false, true],
            Action::TurnRight => [true, true],
        }
    }

    /// The action whose wheels turn the ways given (true: forward): how wheel speeds show as an
    /// action.
    #[inline]
    pub fn of_wheels(left_forward: bool, right_forward: bool) -> Action {
        match (left_forward, right_forward) {
            (true, true) => Action::Forward,
            (false, false) => Action::Backward,
            (false, true) => Action::TurnLeft,
            (true, false) => Action::TurnRight,
        }
    }

    /// The action's number: 0 forward, 1 backward, 2 turn left, 3 turn right.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The action in words: `forward`, `backward`, `turn left`, `turn right`.
    pub fn name(self) -> &'static str {
        match self {
            Action::Forward => "forward",
            Action::Backward => "backward",
            Action::TurnLeft => "turn left",
            Action::TurnRight => "turn right",
        }
    }

    /// Wheel speeds `(left, right)` as multiples of `v_max`: turns are on the spot.
    pub fn wheel_factors(self) -> (f32, f32) {
        match self {
            Action::Forward => (1.0, 1.0),
            Action::Backward => (-1.0, -1.0),
            Action::TurnLeft => (-1.0, 1.0),
            Action::TurnRight => (1.0, -1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn action_table_matches_the_paper() {
        assert_eq!(Action::from_outputs(false, false), Action::Forward);
        assert_eq!(Action::from_outputs(true, false), Action::Backward);
        assert_eq!(Action::from_outputs(false, true), Action::TurnLeft);
        assert_eq!(Action::from_outputs(true, true), Action::TurnRight);
        for a in Action::ALL {
            assert_eq!(Action::from_outputs(a.outputs()[0], a.outputs()[1]), a, "outputs() inverts it");
            let (l, r) = a.wheel_factors();
            assert_eq!(Action::of_wheels(l > 0.0, r > 0.0), a, "of_wheels() reads its wheels");
        }
    }
}
