//! The controller a life drives with: the paper's perceptron, compiled for the fast loop, or a
//! general net (a hidden layer, a context, wheel outputs). One type, so that a life holds one
//! controller whichever it is.

use super::genome::Genome;
use super::net::{Net, Thought};
use super::perceptron::{Decision, Perceptron};
use crate::spec::{ControllerSettings, NUM_SENSORS};

#[derive(Debug, Clone)]
pub enum Controller {
    Perceptron(Perceptron),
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

    /// A step's decision from the IR inputs (frozen ones 0; `any` false when every one is +0,
    /// which the perceptron answers without its sums, to the same bits). A general net also says
    /// what it read as context and its hidden activations, into `thought`.
    #[inline(always)]
    pub fn decide(&mut self, inputs: &[f32; NUM_SENSORS], any: bool, thought: &mut Thought) -> Decision {
        match self {
            Controller::Perceptron(p) if any => p.decide(inputs),
            Controller::Perceptron(p) => p.idle(),
            Controller::Net(net) => {
                let (decision, t) = net.decide(inputs);
                *thought = t;
                decision
            }
        }
    }

    /// Lifetime learning on the life's copy of the weights: the paper's perceptron only (the
    /// settings allow no other).
    pub fn learn(&mut self, inputs: &[f32; NUM_SENSORS], decision: &Decision, reward: f32, rate: f32) {
        if let Controller::Perceptron(p) = self {
            p.learn(inputs, decision, reward, rate);
        }
    }

    /// The perceptron's weights as they are now (lifetime learning changes them).
    pub fn weights(&self) -> Option<Genome> {
        match self {
            Controller::Perceptron(p) => Some(p.weights()),
            Controller::Net(_) => None,
        }
    }
}
