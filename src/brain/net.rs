//! Controllers beyond the paper's perceptron: an optional hidden layer (step or tanh units), an
//! optional Elman-style context (last step's hidden activations, or last step's outputs, read
//! again by the first layer), and two outputs that choose one of the four actions or drive the
//! wheels directly (`tanh(net)` as a fraction of `v_max`).

use super::genome::Genome;
use super::perceptron::{Decision, NUM_OUTPUTS};
use crate::spec::{Action, Activation, ControllerSettings, Motors, NUM_SENSORS, Recurrence};

/// A layer of units, each `b_u + sum_i w_ui x_i` over the layer below, in input order.
#[derive(Debug, Clone)]
struct Layer {
    /// `[unit][input]`, row by row.
    weights: Vec<f32>,
    bias: Vec<f32>,
    inputs: usize,
}

impl Layer {
    /// The layer of `units` over `inputs` at the front of `genes`, which it consumes.
    fn read(genes: &mut impl Iterator<Item = f32>, units: usize, inputs: usize) -> Layer {
        let mut next = || genes.next().unwrap_or(0.0);
        let weights = (0..units * inputs).map(|_| next()).collect();
        let bias = (0..units).map(|_| next()).collect();
        Layer { weights, bias, inputs }
    }

    fn sums(&self, x: &[f32]) -> Vec<f32> {
        self.bias
            .iter()
            .zip(self.weights.chunks(self.inputs.max(1)))
            .map(|(b, w)| w.iter().zip(x).fold(*b, |net, (w, x)| net + w * x))
            .collect()
    }
}

/// A general controller, stepped with its context.
#[derive(Debug, Clone)]
pub struct Net {
    hidden: Option<Layer>,
    output: Layer,
    activation: Activation,
    recurrent: Recurrence,
    motors: Motors,
    threshold: f32,
    /// What the first layer reads besides the IR inputs: last step's hidden activations or
    /// outputs (zeros before the first step).
    context: Vec<f32>,
}

/// What a net did in a step besides its decision: what it read as context, and its hidden
/// activations.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Thought {
    /// The context the first layer read this step (last step's hidden activations or outputs).
    pub context: Vec<f32>,
    /// The hidden units' activations this step (empty without a hidden layer).
    pub hidden: Vec<f32>,
}

impl Net {
    /// The net `controller` describes, with `genome`'s weights (missing genes read 0).
    pub fn new(genome: &Genome, controller: &ControllerSettings) -> Net {
        let mut genes = genome.0.iter().copied();
        let first_inputs = NUM_SENSORS + controller.context_units();
        let (hidden, output) = match controller.hidden_units {
            0 => (None, Layer::read(&mut genes, NUM_OUTPUTS, first_inputs)),
            h => {
                let hidden = Layer::read(&mut genes, h, first_inputs);
                (Some(hidden), Layer::read(&mut genes, NUM_OUTPUTS, h))
            }
        };
        Net {
            hidden,
            output,
            activation: controller.activation,
            recurrent: controller.recurrent,
            motors: controller.motors,
            threshold: controller.threshold,
            context: vec![0.0; controller.context_units()],
        }
    }

    fn activate(&self, net: f32) -> f32 {
        match self.activation {
            Activation::Step => f32::from(u8::from(net >= self.threshold)),
            Activation::Tanh => net.tanh(),
        }
    }

    /// One step: the inputs (frozen ones already 0) and the context through the layers; the
    /// outputs as an action or as wheel speeds; the context for the next step.
    pub fn decide(&mut self, inputs: &[f32; NUM_SENSORS]) -> (Decision, Thought) {
        let mut x: Vec<f32> = inputs.to_vec();
        x.extend_from_slice(&self.context);
        let read = std::mem::take(&mut self.context);
        let hidden: Vec<f32> = match &self.hidden {
            Some(layer) => layer.sums(&x).into_iter().map(|net| self.activate(net)).collect(),
            None => Vec::new(),
        };
        let sums = self.output.sums(if self.hidden.is_some() { &hidden } else { &x });
        let net = [sums[0], sums[1]];
        let decision = match self.motors {
            Motors::Actions => {
                let outputs = net.map(|n| n >= self.threshold);
                Decision { net, outputs, action: Action::from_outputs(outputs[0], outputs[1]), wheels: None }
            }
            Motors::Wheels => {
                let wheels = net.map(f32::tanh);
                // As an action for display: the one whose wheels turn the same ways.
                let action = Action::of_wheels(wheels[0] >= 0.0, wheels[1] >= 0.0);
                Decision { net, outputs: wheels.map(|w| w >= 0.0), action, wheels: Some(wheels) }
            }
        };
        self.context = match self.recurrent {
            Recurrence::None => Vec::new(),
            Recurrence::Hidden => hidden.clone(),
            Recurrence::Output => match decision.wheels {
                Some(w) => w.to_vec(),
                None => decision.outputs.map(|y| f32::from(u8::from(y))).to_vec(),
            },
        };
        (decision, Thought { context: read, hidden })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controller(
        hidden_units: usize,
        activation: Activation,
        recurrent: Recurrence,
        motors: Motors,
    ) -> ControllerSettings {
        ControllerSettings { threshold: 0.0, hidden_units, activation, recurrent, motors }
    }

    /// Each structure's genome length: layer by layer, weights then biases.
    #[test]
    fn genome_lengths_follow_the_structure() {
        use Activation::*;
        use Motors::*;
        use Recurrence::*;
        assert_eq!(controller(0, Step, None, Actions).genome_len(), 18, "the paper's perceptron");
        assert_eq!(controller(0, Step, Output, Actions).genome_len(), 2 * (8 + 2) + 2);
        assert_eq!(controller(0, Tanh, None, Wheels).genome_len(), 18);
        assert_eq!(controller(4, Tanh, None, Actions).genome_len(), 4 * 8 + 4 + 2 * 4 + 2);
        assert_eq!(controller(4, Tanh, Hidden, Actions).genome_len(), 4 * (8 + 4) + 4 + 2 * 4 + 2);
        assert_eq!(controller(3, Step, Output, Wheels).genome_len(), 3 * (8 + 2) + 3 + 2 * 3 + 2);
    }

    /// A forward pass worked by hand: two tanh hidden units with an Elman context, step outputs.
    #[test]
    fn a_hidden_recurrent_net_computes_what_the_hand_does() {
        let c = controller(2, Activation::Tanh, Recurrence::Hidden, Motors::Actions);
        // Hidden unit 0 reads IR 0 and its context; unit 1 reads IR 1. Output 0 = h0 - h1,
        // output 1 = h1 - 0.5.
        let mut genes = vec![0.0; c.genome_len()];
        let hidden_inputs = 8 + 2;
        genes[0] = 1.0; // w(h0, IR 0)
        genes[8] = 0.5; // w(h0, context h0)
        genes[hidden_inputs + 1] = 2.0; // w(h1, IR 1)
        let out = 2 * hidden_inputs + 2; // after the hidden weights and biases
        genes[out] = 1.0;
        genes[out + 1] = -1.0;
        genes[out + 3] = 1.0;
        genes[out + 2 * 2 + 1] = -0.5; // b(y1)
        let mut net = Net::new(&Genome(genes), &c);
        let x = [0.5, 0.25, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let (d, t) = net.decide(&x);
        let (h0, h1) = (0.5f32.tanh(), 0.5f32.tanh());
        assert_eq!(t.hidden, vec![h0, h1]);
        assert_eq!(t.context, vec![0.0, 0.0], "no context before the first step");
        assert_eq!(d.net, [h0 - h1, h1 - 0.5]);
        assert_eq!(d.outputs, [true, false], "0 >= 0 and tanh(0.5) - 0.5 < 0");
        assert_eq!(d.action, Action::Backward);
        // The second step reads the first step's hidden activations as its context.
        let (_, t2) = net.decide(&x);
        assert_eq!(t2.context, vec![h0, h1]);
        assert_eq!(t2.hidden[0], (0.5 + 0.5 * h0).tanh());
    }

    /// Continuous motors: the outputs are tanh(net), the wheel speeds as fractions of v_max.
    #[test]
    fn wheels_are_the_tanh_of_the_outputs() {
        let c = controller(0, Activation::Step, Recurrence::Output, Motors::Wheels);
        let mut genes = vec![0.0; c.genome_len()];
        genes[0] = 1.0; // left from IR 0
        genes[10 + 8] = -2.0; // right from the left wheel's last value (context 0)
        genes[2 * 10] = 0.25; // left bias
        let mut net = Net::new(&Genome(genes), &c);
        let x = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let (d, _) = net.decide(&x);
        assert_eq!(d.wheels, Some([1.25f32.tanh(), 0.0]));
        assert_eq!(d.action, Action::Forward);
        let (d2, t2) = net.decide(&x);
        assert_eq!(t2.context, vec![1.25f32.tanh(), 0.0]);
        assert_eq!(d2.wheels, Some([1.25f32.tanh(), (-2.0 * 1.25f32.tanh()).tanh()]));
        assert_eq!(d2.action, Action::TurnRight);
    }
}
