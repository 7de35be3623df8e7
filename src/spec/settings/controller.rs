//! The controller (`[controller]`): the paper's perceptron, or a net beyond it.

use serde::{Deserialize, Serialize};

use super::sensors::NUM_SENSORS;
use super::{Check, Settings};
use crate::error::InputError;

/// The controller (`[controller]`): the paper's perceptron, or a net beyond it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSettings {
    /// `theta`: a step unit or binary output is 1 when its sum reaches it (`controller.threshold`).
    pub threshold: f32,
    /// Units in a hidden layer between the inputs and the outputs; 0 is the paper's perceptron.
    pub hidden_units: usize,
    /// The hidden units' activation.
    pub activation: Activation,
    /// An Elman-style context: last step's hidden activations, or last step's outputs, read again
    /// by the first layer as extra inputs.
    pub recurrent: Recurrence,
    /// What the two outputs drive: the paper's four actions, or the two wheels directly.
    pub motors: Motors,
}

/// The hidden units' activation (`controller.activation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// 1 when the unit's sum reaches `controller.threshold`, else 0 (the paper's outputs).
    Step,
    /// `tanh` of the unit's sum.
    Tanh,
}

/// The context the first layer reads besides the IR inputs (`controller.recurrent`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Recurrence {
    /// No context: the paper's feed-forward net.
    None,
    /// The hidden layer's last activations feed the hidden layer (Elman).
    Hidden,
    /// The outputs' last values feed the first layer (Jordan).
    Output,
}

/// What the two outputs drive (`controller.motors`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Motors {
    /// Two binary outputs, `y_j = net_j >= threshold`, choose one of the four actions.
    Actions,
    /// Two outputs `tanh(net_j)` are the left and right wheel speeds as fractions of `v_max`.
    Wheels,
}

impl ControllerSettings {
    /// The paper's perceptron (threshold 0).
    pub fn perceptron() -> ControllerSettings {
        ControllerSettings {
            threshold: 0.0,
            hidden_units: 0,
            activation: Activation::Step,
            recurrent: Recurrence::None,
            motors: Motors::Actions,
        }
    }

    /// The same net, up to its threshold: genomes of one fit the other.
    pub fn same_structure(&self, other: &ControllerSettings) -> bool {
        // Without a hidden layer the activation has no unit to act on.
        let activation = |c: &ControllerSettings| (c.hidden_units > 0).then_some(c.activation);
        (self.hidden_units, activation(self), self.recurrent, self.motors)
            == (other.hidden_units, activation(other), other.recurrent, other.motors)
    }

    /// The paper's perceptron: no hidden layer, no context, four actions.
    pub fn is_perceptron(&self) -> bool {
        self.hidden_units == 0 && self.recurrent == Recurrence::None && self.motors == Motors::Actions
    }

    /// How many context units the first layer reads.
    pub fn context_units(&self) -> usize {
        match self.recurrent {
            Recurrence::None => 0,
            Recurrence::Hidden => self.hidden_units,
            Recurrence::Output => 2,
        }
    }

    /// The genome's length: layer by layer, each unit's weights then the layer's biases.
    pub fn genome_len(&self) -> usize {
        let first_inputs = NUM_SENSORS + self.context_units();
        match self.hidden_units {
            0 => 2 * first_inputs + 2,
            h => h * first_inputs + h + 2 * h + 2,
        }
    }
}

impl Settings {
    /// The net's structure, and what may go with it.
    pub(super) fn check_controller(&self, ck: &Check<'_>) -> Result<(), InputError> {
        let Some(k) = self.khepera() else { return Ok(()) };
        let c = &k.controller;
        if !c.threshold.is_finite() {
            return Err(ck.field("controller.threshold", &format!("a finite number, not {}", c.threshold)));
        }
        if c.hidden_units > 64 {
            return Err(ck.field(
                "controller.hidden_units",
                &format!("a number of hidden units 0..64, not {}", c.hidden_units),
            ));
        }
        if c.recurrent == Recurrence::Hidden && c.hidden_units == 0 {
            return Err(ck.field(
                "controller.recurrent",
                "\"none\" or \"output\" without a hidden layer: \"hidden\" needs controller.hidden_units above 0",
            ));
        }
        if self.ga.lifetime_learning && !c.is_perceptron() {
            return Err(ck.field(
                "ga.lifetime_learning",
                "false with this controller: lifetime learning changes the paper's perceptron only \
                 (controller.hidden_units = 0, recurrent = \"none\", motors = \"actions\")",
            ));
        }
        Ok(())
    }
}
