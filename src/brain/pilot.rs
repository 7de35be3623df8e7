//! A brain driven from outside: the agent of Python's vector environment sets each step's action
//! (or wheel speeds) before the step, from what the robot sensed ([`crate::sim::Life::observe`]).

use super::controller::Brain;
use super::genome::Genome;
use super::net::Thought;
use super::perceptron::{Decision, NUM_OUTPUTS};
use crate::spec::{Action, NUM_SENSORS};

/// The decision of the next step, set from outside; forward until one is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pilot {
    next: Decision,
}

impl Default for Pilot {
    fn default() -> Pilot {
        Pilot::new()
    }
}

impl Pilot {
    /// A pilot whose first step goes forward.
    pub fn new() -> Pilot {
        Pilot { next: Pilot::taking(Action::Forward) }
    }

    /// The next step takes one of the paper's four actions.
    pub fn take(&mut self, action: Action) {
        self.next = Pilot::taking(action);
    }

    fn taking(action: Action) -> Decision {
        Decision { net: [0.0; NUM_OUTPUTS], outputs: action.outputs(), action, wheels: None }
    }

    /// The next step drives the wheels at `[left, right]`, fractions of `v_max` (clamped to
    /// -1..1); its action, for display, is the one of the speeds' signs.
    pub fn drive(&mut self, [left, right]: [f32; NUM_OUTPUTS]) {
        let wheels = [left.clamp(-1.0, 1.0), right.clamp(-1.0, 1.0)];
        let outputs = [wheels[0] >= 0.0, wheels[1] >= 0.0];
        let action = Action::of_wheels(outputs[0], outputs[1]);
        self.next = Decision { net: wheels, outputs, action, wheels: Some(wheels) };
    }
}

impl Brain for Pilot {
    fn think(&mut self, _: &[f32; NUM_SENSORS], _: bool, _: &mut Thought) -> Decision {
        self.next
    }

    /// The agent outside learns, not the pilot.
    fn learn(&mut self, _: &[f32; NUM_SENSORS], _: &Decision, _: f32, _: f32) {}

    fn weights(&self) -> Option<Genome> {
        None
    }

    fn is_perceptron(&self) -> bool {
        false
    }
}
