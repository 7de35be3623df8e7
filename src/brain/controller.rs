//! What a life drives with: a [`Brain`], the one interface of every controller (its decision, its
//! lifetime learning, its weights as they are now), which the paper's perceptron (compiled for
//! the fast loop) and the general net (a hidden layer, a context, wheel outputs) each are; and
//! [`Controller`], either one, as the settings choose at run time.

use super::genome::Genome;
use super::net::{Net, Thought};
use super::perceptron::{Decision, Perceptron};
use crate::spec::{ControllerSettings, NUM_SENSORS};

/// A controller a life drives with: its decision each step, its lifetime learning, its current
/// weights.
pub trait Brain {
    /// A step's decision from the IR inputs (frozen ones 0; `any` false when every one is +0).
    /// A general net also says what it read as context and its hidden activations, into
    /// `thought`.
    fn think(&mut self, inputs: &[f32; NUM_SENSORS], any: bool, thought: &mut Thought) -> Decision;

    /// Lifetime learning on the life's copy of the weights (the genome is untouched).
    fn learn(&mut self, inputs: &[f32; NUM_SENSORS], decision: &Decision, reward: f32, rate: f32);

    /// The weights as they are now, where lifetime learning changes them.
    fn weights(&self) -> Option<Genome>;

    /// The paper's perceptron: a life with it may take the fast loop.
    fn is_perceptron(&self) -> bool;
}

impl Brain for Perceptron {
    /// With nothing in range, the decision for all-zero inputs without the sums, to the same bits.
    #[inline(always)]
    fn think(&mut self, inputs: &[f32; NUM_SENSORS], any: bool, _: &mut Thought) -> Decision {
        if any { self.decide(inputs) } else { self.idle() }
    }

    fn learn(&mut self, inputs: &[f32; NUM_SENSORS], decision: &Decision, reward: f32, rate: f32) {
        Perceptron::learn(self, inputs, decision, reward, rate);
    }

    fn weights(&self) -> Option<Genome> {
        Some(Perceptron::weights(self))
    }

    fn is_perceptron(&self) -> bool {
        true
    }
}

impl Brain for Net {
    fn think(&mut self, inputs: &[f32; NUM_SENSORS], _: bool, thought: &mut Thought) -> Decision {
        let (decision, t) = self.decide(inputs);
        *thought = t;
        decision
    }

    /// The settings allow lifetime learning with the paper's perceptron only.
    fn learn(&mut self, _: &[f32; NUM_SENSORS], _: &Decision, _: f32, _: f32) {}

    fn weights(&self) -> Option<Genome> {
        None
    }

    fn is_perceptron(&self) -> bool {
        false
    }
}

/// The controller the settings describe, chosen at run time.
#[derive(Debug, Clone)]
pub enum Controller {
    /// The paper's perceptron.
    Perceptron(Perceptron),
    /// A general net: a hidden layer, a context or wheel outputs.
    Net(Net),
}

impl Controller {
    /// The controller `settings` describe, with `genome`'s weights; unused sensors' inputs frozen.
    pub fn new(genome: &Genome, settings: &ControllerSettings, used: &[usize]) -> Controller {
        if settings.is_perceptron() {
            Controller::Perceptron(Perceptron::new(genome, used, settings.threshold))
        } else {
            Controller::Net(Net::new(genome, settings))
        }
    }
}

impl Brain for Controller {
    fn think(&mut self, inputs: &[f32; NUM_SENSORS], any: bool, thought: &mut Thought) -> Decision {
        match self {
            Controller::Perceptron(p) => p.think(inputs, any, thought),
            Controller::Net(n) => n.think(inputs, any, thought),
        }
    }

    fn learn(&mut self, inputs: &[f32; NUM_SENSORS], decision: &Decision, reward: f32, rate: f32) {
        match self {
            Controller::Perceptron(p) => Brain::learn(p, inputs, decision, reward, rate),
            Controller::Net(n) => n.learn(inputs, decision, reward, rate),
        }
    }

    fn weights(&self) -> Option<Genome> {
        match self {
            Controller::Perceptron(p) => Brain::weights(p),
            Controller::Net(n) => n.weights(),
        }
    }

    fn is_perceptron(&self) -> bool {
        matches!(self, Controller::Perceptron(_))
    }
}
