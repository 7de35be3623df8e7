//! The paper's controller: a single-layer perceptron, 8 inputs, 2 binary-step outputs, one bias
//! each, compiled for the step's fast loop.

use super::genome::{GENOME_LEN, Genome};
use crate::spec::{Action, NUM_SENSORS};

/// The number of outputs of every controller: two.
pub const NUM_OUTPUTS: usize = 2;

/// A genome mapped to its net: the weights copied into a matrix, unused inputs frozen.
#[derive(Debug, Clone)]
pub struct Perceptron {
    /// `weights[i][j]`: input `i` to output `j`, so that one input's two products are one pair
    /// (the two sums run side by side, each in the genome's order).
    weights: [[f32; NUM_OUTPUTS]; NUM_SENSORS],
    bias: [f32; NUM_OUTPUTS],
    /// `theta`: an output is 1 when its sum reaches it (`controller.threshold`).
    pub threshold: f32,
    /// 1 for a used input, 0 for a frozen one: its weight is ignored.
    pub mask: [f32; NUM_SENSORS],
    /// The decision for all-zero inputs (a robot sensing nothing, most steps of a life), computed
    /// by the same sums so that it is the same to the bit, signed zeros included.
    idle: Decision,
}

/// A controller's decision in one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// The outputs' sums, `net_j`.
    pub net: [f32; NUM_OUTPUTS],
    /// The binary outputs `y_j` (with wheel outputs, whether each wheel turns forward).
    pub outputs: [bool; NUM_OUTPUTS],
    /// The action the outputs choose.
    pub action: Action,
    /// Continuous motors (`controller.motors = "wheels"`): the left and right wheel speeds as
    /// fractions of `v_max`, which drive the body instead of `action` (then only the speeds'
    /// signs as an action, for display).
    pub wheels: Option<[f32; NUM_OUTPUTS]>,
}

impl Perceptron {
    /// The perceptron of `genome` (18 genes) with the inputs not in `used` frozen.
    pub fn new(genome: &Genome, used: &[usize], threshold: f32) -> Perceptron {
        let mut mask = [0.0; NUM_SENSORS];
        for &i in used {
            mask[i] = 1.0;
        }
        let mut weights = [[0.0; NUM_OUTPUTS]; NUM_SENSORS];
        let mut bias = [0.0; NUM_OUTPUTS];
        // A genome of another length never reaches a perceptron (its file and the settings are
        // checked): missing genes would read 0.
        let gene = |i: usize| genome.0.get(i).copied().unwrap_or(0.0);
        for j in 0..NUM_OUTPUTS {
            for i in 0..NUM_SENSORS {
                weights[i][j] = gene(Genome::weight_index(j, i)) * mask[i];
            }
            bias[j] = gene(Genome::bias_index(j));
        }
        let idle = Self::sums(&weights, &bias, threshold, &[0.0; NUM_SENSORS]);
        Perceptron { weights, bias, threshold, mask, idle }
    }

    /// `net_j = b_j + sum_i w_ij x_i`; `y_j = net_j >= theta`.
    #[inline(always)]
    pub fn decide(&self, inputs: &[f32; NUM_SENSORS]) -> Decision {
        Self::sums(&self.weights, &self.bias, self.threshold, inputs)
    }

    /// The decision for all-zero inputs (+0 each), without the sums: `decide(&[0.0; 8])` to the bit.
    #[inline(always)]
    pub fn idle(&self) -> Decision {
        self.idle
    }

    #[inline(always)]
    fn sums(
        weights: &[[f32; NUM_OUTPUTS]; NUM_SENSORS],
        bias: &[f32; NUM_OUTPUTS],
        threshold: f32,
        inputs: &[f32; NUM_SENSORS],
    ) -> Decision {
        // Each sum adds its products in input order, as `b_j + w_j0 x_0 + w_j1 x_1 + ...` reads.
        let mut net = *bias;
        for (w, x) in weights.iter().zip(inputs) {
            for (n, w) in net.iter_mut().zip(w) {
                *n += w * x;
            }
        }
        let outputs = [net[0] >= threshold, net[1] >= threshold];
        Decision { net, outputs, action: Action::from_outputs(outputs[0], outputs[1]), wheels: None }
    }

    /// The weights as they are now (lifetime learning changes them), in the genome's layout;
    /// frozen inputs' weights read 0.
    pub fn weights(&self) -> Genome {
        let mut g = Genome(vec![0.0; GENOME_LEN]);
        for j in 0..NUM_OUTPUTS {
            for (i, w) in self.weights.iter().enumerate() {
                g.0[Genome::weight_index(j, i)] = w[j];
            }
            g.0[Genome::bias_index(j)] = self.bias[j];
        }
        g
    }

    /// Lifetime learning: a reward-modulated Hebbian step on this copy of the weights (the genome
    /// is untouched). Steps scoring above 0.5 strengthen what the net just did, others weaken it.
    pub fn learn(&mut self, inputs: &[f32; NUM_SENSORS], d: &Decision, reward: f32, rate: f32) {
        let r = reward - 0.5;
        for j in 0..NUM_OUTPUTS {
            let sign = if d.outputs[j] { 1.0 } else { -1.0 };
            for ((w, x), m) in self.weights.iter_mut().zip(inputs).zip(&self.mask) {
                w[j] += rate * r * sign * x * m;
            }
            self.bias[j] += rate * r * sign;
        }
        self.idle = Self::sums(&self.weights, &self.bias, self.threshold, &[0.0; NUM_SENSORS]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nonnegative_weights_and_threshold_zero_turn_right() {
        let g = Genome(vec![0.005; GENOME_LEN]);
        let p = Perceptron::new(&g, &[0, 1, 2, 3, 4, 5, 6, 7], 0.0);
        assert_eq!(p.decide(&[0.0; 8]).action, Action::TurnRight);
        assert_eq!(p.decide(&[1.0; 8]).action, Action::TurnRight);
    }

    #[test]
    fn frozen_inputs_are_ignored() {
        let mut g = Genome(vec![0.0; GENOME_LEN]);
        g.0[Genome::weight_index(0, 3)] = -10.0; // only input 3 could push y1 below theta
        g.0[Genome::bias_index(0)] = 1.0;
        g.0[Genome::bias_index(1)] = -1.0;
        let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(Perceptron::new(&g, &[0, 1, 2, 3], 0.0).decide(&x).action, Action::Forward);
        assert_eq!(Perceptron::new(&g, &[0, 1, 2], 0.0).decide(&x).action, Action::Backward);
    }

    /// The paper's sums written out from the genome, apart from the model's matrix: `net_j = b_j
    /// + w_j0 x_0 + w_j1 x_1 + ...` in input order, a frozen input's weight times 0.
    fn by_hand(g: &Genome, used: &[usize], theta: f32, x: &[f32; 8]) -> ([u32; 2], Action) {
        let mut net = [0.0f32; 2];
        for (j, n) in net.iter_mut().enumerate() {
            *n = g.0[Genome::bias_index(j)];
            for (i, x) in x.iter().enumerate() {
                let mask = if used.contains(&i) { 1.0 } else { 0.0 };
                *n += g.0[Genome::weight_index(j, i)] * mask * x;
            }
        }
        (net.map(f32::to_bits), Action::from_outputs(net[0] >= theta, net[1] >= theta))
    }

    #[test]
    fn decide_and_the_idle_shortcut_are_the_paper_sums_to_the_bit() {
        // Signed zeros: -0 biases with weights of either sign, and a -0 input (not all-zero bits).
        let mut g = Genome(vec![0.0; GENOME_LEN]);
        for (i, v) in g.0.iter_mut().enumerate() {
            *v = [-0.0, -0.25, 0.5, 0.125, -0.75][i % 5];
        }
        g.0[Genome::bias_index(0)] = -0.0;
        let inputs = [
            [0.0; 8],
            [-0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0],
            [0.9, 0.1, 0.3, 0.7, 0.0, 1.0, 0.2, 0.05],
        ];
        for used in [vec![0, 1, 2, 3, 4, 5, 6, 7], vec![1, 2, 5]] {
            for theta in [0.0, 0.3] {
                let p = Perceptron::new(&g, &used, theta);
                for x in &inputs {
                    let d = p.decide(x);
                    assert_eq!((d.net.map(f32::to_bits), d.action), by_hand(&g, &used, theta, x), "{x:?}");
                }
                let idle = p.idle();
                assert_eq!((idle.net.map(f32::to_bits), idle.action), by_hand(&g, &used, theta, &[0.0; 8]));
            }
        }
        // Learning changes the weights: decide and the shortcut follow them.
        let all = [0, 1, 2, 3, 4, 5, 6, 7];
        let mut p = Perceptron::new(&g, &all, 0.0);
        let before = p.idle();
        let x = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let d = p.decide(&x);
        p.learn(&x, &d, 1.0, 0.5);
        assert_ne!(before.net, p.idle().net);
        let learned = p.weights();
        assert_ne!(learned, g);
        for x in &inputs {
            let d = p.decide(x);
            assert_eq!((d.net.map(f32::to_bits), d.action), by_hand(&learned, &all, 0.0, x), "{x:?}");
        }
        let idle = p.idle();
        assert_eq!((idle.net.map(f32::to_bits), idle.action), by_hand(&learned, &all, 0.0, &[0.0; 8]));
    }
}
