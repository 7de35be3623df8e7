//! The controller as a graph (a Graph view): a node per input, per bias and per unit, a node on
//! each connection that shows its weight (Rerun's graph edges carry no colour or width, and a
//! labelled node is drawn as its label: so the weight's value, warm for positive and blue for
//! negative, brighter the larger it is), and the action the outputs choose. Each step the inputs
//! show their activation and the units their sum and output; frozen inputs are grey.

use rerun::{GraphEdges, GraphNodes, RecordingStream, TimeColumn};

use super::style::{FROZEN_COLOR, ROBOT_COLOR, activation_color, weight_color};
use crate::brain::Wiring;
use crate::sim::{StepRecord, Trajectory};

const COLUMN: f32 = 300.0;
const ROW: f32 = 44.0;

/// Node ids and positions, and the edges, of a wiring: inputs, then each layer's units, their
/// biases and the weights into them, then the action.
struct Layout {
    ids: Vec<String>,
    positions: Vec<(f32, f32)>,
    edges: Vec<(String, String)>,
}

fn layout(w: &Wiring) -> Layout {
    let mut l = Layout { ids: Vec::new(), positions: Vec::new(), edges: Vec::new() };
    let centre = (w.inputs.len().max(1) - 1) as f32 * ROW / 2.0;
    let mut below: Vec<(String, (f32, f32))> = Vec::new();
    for i in 0..w.inputs.len() {
        let id = format!("in{i}");
        let at = (0.0, i as f32 * ROW);
        l.ids.push(id.clone());
        l.positions.push(at);
        below.push((id, at));
    }
    for (k, layer) in w.layers.iter().enumerate() {
        let x = COLUMN * (k + 1) as f32;
        let units: Vec<(String, (f32, f32))> = (0..layer.names.len())
            .map(|u| {
                let y = centre + (u as f32 - (layer.names.len() - 1) as f32 / 2.0) * 3.0 * ROW;
                (format!("l{k}u{u}"), (x, y))
            })
            .collect();
        let of = units.len() as f32;
        for (u, (id, at)) in units.iter().enumerate() {
            l.ids.push(id.clone());
            l.positions.push(*at);
            let bias = format!("l{k}b{u}");
            l.ids.push(bias.clone());
            l.positions.push((x - COLUMN * 0.25, at.1 + 1.3 * ROW));
            l.edges.push((bias, id.clone()));
            // Each unit's weights in a column of their own, level with the units they come from.
            let column = x - COLUMN * (0.75 - 0.3 * u as f32 / of);
            for (i, (from, from_at)) in below.iter().enumerate() {
                let weight = format!("l{k}w{u}_{i}");
                l.ids.push(weight.clone());
                l.positions.push((column, from_at.1 + (u as f32 - (of - 1.0) / 2.0) * 12.0));
                l.edges.push((from.clone(), weight.clone()));
                l.edges.push((weight, id.clone()));
            }
        }
        below = units;
    }
    let x = COLUMN * (w.layers.len() as f32 + 0.8);
    l.ids.push("action".into());
    l.positions.push((x, centre));
    for (from, _) in &below {
        l.edges.push((from.clone(), "action".into()));
    }
    l
}

/// What a node looks like: its label and its colour.
type Look = (String, rerun::Color);

/// Every node's look, in the layout's order, for a step's values (None: the start, before any
/// step): the IR inputs and any context the net read, the hidden units' activations, the
/// outputs' sums and values.
fn appearance(w: &Wiring, step: Option<&StepRecord>) -> Vec<Look> {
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
            let read = |s: &StepRecord| {
                s.inputs.get(i).or_else(|| s.thought.context.get(i - s.inputs.len())).copied()
            };
            let x = step.and_then(read).unwrap_or(0.0);
            (format!("{} {x:.2}", input.name), activation_color(x.abs()))
        });
    }
    for (k, layer) in w.layers.iter().enumerate() {
        let last = k + 1 == w.layers.len();
        for (u, name) in layer.names.iter().enumerate() {
            looks.push(match step {
                Some(s) if last => {
                    let d = &s.decision;
                    let net = d.net.get(u).copied().unwrap_or(0.0);
                    match d.wheels {
                        Some(wheels) => {
                            let v = wheels.get(u).copied().unwrap_or(0.0);
                            (format!("{name} = {v:+.2} (net {net:+.2})"), activation_color(v.abs()))
                        }
                        None => {
                            let on = d.outputs.get(u) == Some(&true);
                            let y = f32::from(u8::from(on));
                            (format!("{name} = {} (net {net:+.2})", u8::from(on)), activation_color(y))
                        }
                    }
                }
                Some(s) => {
                    let h = s.thought.hidden.get(u).copied().unwrap_or(0.0);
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
    let action = match step {
        None => "start".to_string(),
        Some(s) => match s.decision.wheels {
            Some([l, r]) => format!("wheels {l:+.2} {r:+.2}"),
            None => s.decision.action.name().to_string(),
        },
    };
    looks.push((action, ROBOT_COLOR));
    looks
}

/// The graph of `wiring` at `entity`: its structure static, and the nodes' appearance at each
/// step where it changes (the viewer shows the latest row at or before the time cursor).
pub fn log_controller(
    rec: &RecordingStream,
    entity: &str,
    wiring: &Wiring,
    life: &Trajectory,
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
    for k in 0..=life.steps.len() {
        let step = k.checked_sub(1).and_then(|i| life.steps.get(i));
        let now = match k.checked_sub(1).and_then(|i| life.weights.get(i)) {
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
