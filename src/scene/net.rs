//! The controller as a graph (a Graph view): a node per input, per bias and per unit, a node on
//! each connection that shows its weight (Rerun's graph edges carry no colour or width, and a
//! labelled node is drawn as its label: so the weight's value, warm for positive and blue for
//! negative, brighter the larger it is), and the action the outputs choose. Each step the inputs
//! show their activation and the units their sum and output; frozen inputs are grey.

use rerun::{GraphEdges, GraphNodes, RecordingStream, TimeColumn};

use super::style::{FROZEN_COLOR, ROBOT_COLOR, activation_color, weight_color};
use crate::brain::Wiring;
use crate::sim::StepRecord;

/// Vertical distance between two inputs.
const INPUT_ROW: f32 = 44.0;
/// Vertical distance between two weights of one unit's block.
const WEIGHT_ROW: f32 = 22.0;
/// Horizontal distance between two columns of one unit's block.
const WEIGHT_COL: f32 = 62.0;
/// Space between two units' blocks of weights.
const BLOCK_GAP: f32 = 44.0;
/// From a layer (or the inputs) to the weight blocks above it, and from a block to its unit.
const TO_WEIGHTS: f32 = 230.0;
const TO_UNIT: f32 = 170.0;

/// Node ids and positions, and the edges, of a wiring: inputs, then each layer's units, their
/// biases and the weights into them, then the action.
struct Layout {
    ids: Vec<String>,
    positions: Vec<(f32, f32)>,
    edges: Vec<(String, String)>,
}

impl Layout {
    fn node(&mut self, id: String, at: (f32, f32)) {
        self.ids.push(id);
        self.positions.push(at);
    }
}

/// Each unit's weights stand in a block of their own just before it, in the order of the units
/// they come from (row by row), its bias last: which weight feeds which unit reads without
/// tracing edges. A layer of more than two units puts each block in columns, so that the graph
/// keeps the shape of a panel rather than a column of dozens of weights.
fn layout(w: &Wiring) -> Layout {
    let mut l = Layout { ids: Vec::new(), positions: Vec::new(), edges: Vec::new() };
    let centre = (w.inputs.len().max(1) - 1) as f32 * INPUT_ROW / 2.0;
    let mut below: Vec<String> = Vec::new();
    for i in 0..w.inputs.len() {
        l.node(format!("in{i}"), (0.0, i as f32 * INPUT_ROW));
        below.push(format!("in{i}"));
    }
    let mut x = 0.0;
    for (k, layer) in w.layers.iter().enumerate() {
        let cols = layer.names.len().div_ceil(2).clamp(1, 3);
        let rows = (below.len() + 1).div_ceil(cols);
        let block = rows as f32 * WEIGHT_ROW;
        let units = layer.names.len() as f32;
        let top = centre - (units * block + (units - 1.0) * BLOCK_GAP) / 2.0;
        let weights_x = x + TO_WEIGHTS;
        let unit_x = weights_x + (cols - 1) as f32 * WEIGHT_COL + TO_UNIT;
        let cell = |block_top: f32, i: usize| {
            (weights_x + (i % cols) as f32 * WEIGHT_COL, block_top + (i / cols) as f32 * WEIGHT_ROW)
        };
        let mut units_here = Vec::new();
        for u in 0..layer.names.len() {
            let block_top = top + u as f32 * (block + BLOCK_GAP);
            let id = format!("l{k}u{u}");
            l.node(id.clone(), (unit_x, block_top + (block - WEIGHT_ROW) / 2.0));
            let bias = format!("l{k}b{u}");
            l.node(bias.clone(), cell(block_top, below.len()));
            l.edges.push((bias, id.clone()));
            for (i, from) in below.iter().enumerate() {
                let weight = format!("l{k}w{u}_{i}");
                l.node(weight.clone(), cell(block_top, i));
                l.edges.push((from.clone(), weight.clone()));
                l.edges.push((weight, id.clone()));
            }
            units_here.push(id);
        }
        below = units_here;
        x = unit_x;
    }
    l.node("action".into(), (x + TO_WEIGHTS, centre));
    for from in &below {
        l.edges.push((from.clone(), "action".into()));
    }
    l
}

/// What a node looks like: its label and its colour.
type Look = (String, rerun::Color);

/// What a controller's graph shows at one step: what the net read (the inputs, then any
/// context), its hidden units, its outputs' sums and values, and what it did.
#[derive(Debug, Clone, PartialEq)]
pub struct NetState {
    /// What the first layer read: the inputs, then the context.
    pub read: Vec<f32>,
    /// The hidden units' activations (empty without a hidden layer).
    pub hidden: Vec<f32>,
    /// The outputs' sums.
    pub net: Vec<f32>,
    /// The outputs: each wheel's speed, or each binary output.
    pub outputs: Outputs,
    /// What the robot did, in words.
    pub action: String,
}

/// A net's outputs at one step.
#[derive(Debug, Clone, PartialEq)]
pub enum Outputs {
    /// Wheel speeds, each in -1..1.
    Wheels(Vec<f32>),
    /// The perceptron's binary outputs.
    Binary(Vec<bool>),
}

impl NetState {
    /// The Khepera's step as its graph shows it.
    pub fn of_step(s: &StepRecord) -> NetState {
        let d = &s.decision;
        let read = s.inputs.iter().chain(&s.thought.context).copied().collect();
        let (outputs, action) = match d.wheels {
            Some([l, r]) => (Outputs::Wheels(vec![l, r]), format!("wheels {l:+.2} {r:+.2}")),
            None => (Outputs::Binary(d.outputs.to_vec()), d.action.name().to_string()),
        };
        NetState { read, hidden: s.thought.hidden.clone(), net: d.net.to_vec(), outputs, action }
    }
}

/// Every node's look, in the layout's order, for a step's values (None: the start, before any
/// step): the IR inputs and any context the net read, the hidden units' activations, the
/// outputs' sums and values.
fn appearance(w: &Wiring, step: Option<&NetState>) -> Vec<Look> {
    let mut looks = Vec::new();
    let max = w
        .layers
        .iter()
        .flat_map(|l| l.weights.iter().flatten().chain(&l.bias))
        .fold(0.0f32, |m, v| m.max(v.abs()))
        .max(1e-6);
    let weight = |label: String, v: f32, frozen: bool| -> Look {
        (label, if frozen { FROZEN_COLOR } else { weight_color(v, max) })
    };
    for (i, input) in w.inputs.iter().enumerate() {
        looks.push(if input.frozen {
            (format!("{} frozen", input.name), FROZEN_COLOR)
        } else {
            let x = step.and_then(|s| s.read.get(i).copied()).unwrap_or(0.0);
            (format!("{} {x:.2}", input.name), activation_color(x.abs()))
        });
    }
    for (k, layer) in w.layers.iter().enumerate() {
        let last = k + 1 == w.layers.len();
        for (u, name) in layer.names.iter().enumerate() {
            looks.push(match step {
                Some(s) if last => {
                    let net = s.net.get(u).copied().unwrap_or(0.0);
                    match &s.outputs {
                        Outputs::Wheels(wheels) => {
                            let v = wheels.get(u).copied().unwrap_or(0.0);
                            (format!("{name} = {v:+.2} (net {net:+.2})"), activation_color(v.abs()))
                        }
                        Outputs::Binary(outputs) => {
                            let on = outputs.get(u) == Some(&true);
                            let y = f32::from(u8::from(on));
                            (format!("{name} = {} (net {net:+.2})", u8::from(on)), activation_color(y))
                        }
                    }
                }
                Some(s) => {
                    let h = s.hidden.get(u).copied().unwrap_or(0.0);
                    (format!("{name} = {h:+.2}"), activation_color(h.abs()))
                }
                None => (name.clone(), activation_color(0.0)),
            });
            looks.push(weight(format!("b {:+.2}", layer.bias[u]), layer.bias[u], false));
            for (i, v) in layer.weights[u].iter().enumerate() {
                let frozen = k == 0 && w.inputs.get(i).is_some_and(|x| x.frozen);
                looks.push(weight(format!("{v:+.2}"), *v, frozen));
            }
        }
    }
    let action = step.map_or_else(|| "start".to_string(), |s| s.action.clone());
    looks.push((action, ROBOT_COLOR));
    looks
}

/// The graph of `wiring` at `entity`: its structure static, and the nodes' appearance at each
/// step where it changes (the viewer shows the latest row at or before the time cursor): step
/// k + 1 shows `states[k]`, with the weights `weights[k]` when lifetime learning changed them.
pub fn log_controller(
    rec: &RecordingStream,
    entity: &str,
    wiring: &Wiring,
    states: &[NetState],
    weights: &[crate::brain::Genome],
) -> rerun::RecordingStreamResult<()> {
    let l = layout(wiring);
    rec.log_static(
        entity,
        &[
            &GraphNodes::new(l.ids.clone()).with_positions(l.positions.clone()) as &dyn rerun::AsComponents,
            &GraphEdges::new(l.edges.clone()).with_directed_edges(),
        ],
    )?;
    let (mut times, mut looks) = (Vec::new(), Vec::new());
    let mut last: Option<Vec<Look>> = None;
    for k in 0..=states.len() {
        let step = k.checked_sub(1).and_then(|i| states.get(i));
        let now = match k.checked_sub(1).and_then(|i| weights.get(i)) {
            Some(learnt) => appearance(&wiring.with_genome(learnt), step),
            None => appearance(wiring, step),
        };
        if last.as_ref() != Some(&now) {
            times.push(k as i64);
            looks.extend(now.iter().cloned());
            last = Some(now);
        }
    }
    let rows = std::iter::repeat_n(l.ids.len(), times.len());
    rec.send_columns(
        entity,
        [TimeColumn::new_sequence(super::paths::STEP, times)],
        GraphNodes::update_fields()
            .with_labels(looks.iter().map(|l| l.0.clone()))
            .with_colors(looks.iter().map(|l| l.1))
            .columns(rows)?,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brain::Genome;
    use crate::spec::{Recurrence, Settings};

    /// The wiring of the default controller with `hidden_units` and `recurrent`, zero weights.
    fn wiring(hidden_units: usize, recurrent: Recurrence) -> Wiring {
        let mut c = Settings::defaults().unwrap().khepera().unwrap().controller.clone();
        (c.hidden_units, c.recurrent) = (hidden_units, recurrent);
        if hidden_units > 0 {
            c.activation = crate::spec::Activation::Tanh;
        }
        Wiring::new(&Genome(vec![0.0; 200]), &c, &[0, 1, 2, 3, 4, 5, 6, 7])
    }

    #[test]
    fn each_units_weights_form_a_block_of_their_own_and_no_labels_meet() {
        for (hidden, recurrent) in [(0, Recurrence::None), (4, Recurrence::None), (4, Recurrence::Hidden)] {
            let w = wiring(hidden, recurrent);
            let l = layout(&w);
            assert_eq!(l.ids.len(), appearance(&w, None).len(), "a look per node");
            let at = |id: &str| l.positions[l.ids.iter().position(|x| x == id).unwrap()];
            for (k, layer) in w.layers.iter().enumerate() {
                let span = |u: usize| {
                    let ys: Vec<f32> = (0..layer.weights[u].len())
                        .map(|i| at(&format!("l{k}w{u}_{i}")).1)
                        .chain([at(&format!("l{k}b{u}")).1])
                        .collect();
                    (ys.iter().copied().fold(f32::MAX, f32::min), ys.iter().copied().fold(f32::MIN, f32::max))
                };
                for u in 1..layer.names.len() {
                    assert!(
                        span(u - 1).1 < span(u).0,
                        "layer {k}: unit {u}'s weights below unit {}'s",
                        u - 1
                    );
                    let unit = at(&format!("l{k}u{u}")).1;
                    assert!(span(u).0 <= unit && unit <= span(u).1, "unit {u} level with its own block");
                }
            }
            // A label is 18 high (in the graph's units), a weight's ("+0.88", "b -0.30") at most
            // 56 wide and any other at most 140.
            let width = |id: &str| {
                let weight = id.starts_with('l') && (id.contains('w') || id.contains('b'));
                if weight { 56.0 } else { 140.0 }
            };
            for (i, a) in l.positions.iter().enumerate() {
                for (j, b) in l.positions.iter().enumerate().skip(i + 1) {
                    let reach = (width(&l.ids[i]) + width(&l.ids[j])) / 2.0;
                    let apart = (a.0 - b.0).abs() >= reach || (a.1 - b.1).abs() >= 18.0;
                    assert!(apart, "hidden {hidden} {recurrent:?}: nodes at {a:?} and {b:?} overlap");
                }
            }
        }
    }
}
