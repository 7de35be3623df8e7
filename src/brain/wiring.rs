//! A controller's wiring, for drawing it: its inputs (the IR sensors, frozen or not, then any
//! context units), then each layer of units with the weights from the layer below and a bias each.

use super::genome::Genome;
use crate::spec::{ControllerSettings, Motors, NUM_SENSORS, Recurrence};

/// A controller's structure and weights, for drawing it as a graph.
#[derive(Debug, Clone, PartialEq)]
pub struct Wiring {
    /// The inputs: the eight IR sensors, then any context units.
    pub inputs: Vec<WiredInput>,
    /// The layers above the inputs: the hidden layer if any, then the outputs.
    pub layers: Vec<WiredLayer>,
}

/// One input of a controller.
#[derive(Debug, Clone, PartialEq)]
pub struct WiredInput {
    /// Its label (`IR 0`, `h1 before`, ...).
    pub name: String,
    /// Not used by the net (`sensors.used`): it reads 0 and its weights are ignored.
    pub frozen: bool,
}

/// One layer of units, with the weights from the layer below.
#[derive(Debug, Clone, PartialEq)]
pub struct WiredLayer {
    /// The units' labels (`h1`, `y1`, `left`, ...).
    pub names: Vec<String>,
    /// `weights[u][i]`: from unit `i` of the layer below (or input `i`) to unit `u`.
    pub weights: Vec<Vec<f32>>,
    /// Each unit's bias.
    pub bias: Vec<f32>,
}

impl Wiring {
    /// The wiring of `controller` with the weights of `genome` (the IR sensors not `used` frozen).
    pub fn new(genome: &Genome, controller: &ControllerSettings, used: &[usize]) -> Wiring {
        let mut inputs: Vec<WiredInput> = (0..NUM_SENSORS)
            .map(|i| WiredInput { name: format!("IR {i}"), frozen: !used.contains(&i) })
            .collect();
        let context = match controller.recurrent {
            Recurrence::None => Vec::new(),
            Recurrence::Hidden => (1..=controller.hidden_units).map(|u| format!("h{u} before")).collect(),
            Recurrence::Output => match controller.motors {
                Motors::Actions => vec!["y1 before".to_string(), "y2 before".to_string()],
                Motors::Wheels => vec!["left before".to_string(), "right before".to_string()],
            },
        };
        inputs.extend(context.into_iter().map(|name| WiredInput { name, frozen: false }));
        let outputs = match controller.motors {
            Motors::Actions => vec!["y1".to_string(), "y2".to_string()],
            Motors::Wheels => vec!["left".to_string(), "right".to_string()],
        };
        let mut shape = Vec::new();
        if controller.hidden_units > 0 {
            shape.push((
                (1..=controller.hidden_units).map(|u| format!("h{u}")).collect::<Vec<_>>(),
                inputs.len(),
            ));
            shape.push((outputs, controller.hidden_units));
        } else {
            shape.push((outputs, inputs.len()));
        }
        let layers = shape
            .into_iter()
            .map(|(names, below)| WiredLayer {
                weights: vec![vec![0.0; below]; names.len()],
                bias: vec![0.0; names.len()],
                names,
            })
            .collect();
        Wiring { inputs, layers }.with_genome(genome)
    }

    /// The maze task's policy of `genome`: a laser per angle of `laser_angles_deg` and two bumpers
    /// in, `hidden` ReLU units, the two wheels out. Its genome holds each layer's weights
    /// input-major (QDax's kernel), then the layer's biases.
    pub fn maze(genome: &Genome, laser_angles_deg: &[f32], hidden: usize) -> Wiring {
        let mut inputs: Vec<WiredInput> = laser_angles_deg
            .iter()
            .map(|a| WiredInput { name: format!("laser {a:+.0}°"), frozen: false })
            .collect();
        inputs.extend(["bumper left", "bumper right"].map(|n| WiredInput { name: n.into(), frozen: false }));
        let mut genes = genome.0.iter().copied();
        let mut layer = |names: Vec<String>, below: usize| {
            let n = names.len();
            let mut weights = vec![vec![0.0; below]; n];
            for i in 0..below {
                for unit in weights.iter_mut() {
                    unit[i] = genes.next().unwrap_or(0.0);
                }
            }
            let bias = (0..n).map(|_| genes.next().unwrap_or(0.0)).collect();
            WiredLayer { names, weights, bias }
        };
        let below = inputs.len();
        let hidden_layer = layer((1..=hidden).map(|u| format!("relu {u}")).collect(), below);
        let wheels = layer(vec!["left".into(), "right".into()], hidden);
        Wiring { inputs, layers: vec![hidden_layer, wheels] }
    }

    /// The same wiring with the weights of `genome`, read in the genome's layout: layer by layer,
    /// each unit's weights, then the layer's biases.
    pub fn with_genome(&self, genome: &Genome) -> Wiring {
        let mut genes = genome.0.iter().copied();
        let mut next = || genes.next().unwrap_or(0.0);
        let layers = self
            .layers
            .iter()
            .map(|l| WiredLayer {
                names: l.names.clone(),
                weights: l.weights.iter().map(|unit| unit.iter().map(|_| next()).collect()).collect(),
                bias: l.bias.iter().map(|_| next()).collect(),
            })
            .collect();
        Wiring { inputs: self.inputs.clone(), layers }
    }
}
