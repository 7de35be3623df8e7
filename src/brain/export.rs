//! A Khepera controller as C99 source: one header and one file, no allocation and no global state
//! (the context a recurrent net carries lives in a struct its caller owns). The file computes as
//! the simulator does: the same float operations in the same order (ISO C's default of no fused
//! multiply-add), `tanhf` for tanh, so that its actions are the simulator's.

use std::fmt::Write as _;

use super::genome::Genome;
use super::onnx;
use crate::spec::{Activation, ControllerSettings, ModularSettings, Motors, NUM_SENSORS, Recurrence};

/// What a controller's C needs besides its genes: its shape, the sensors it reads, and the body's
/// top speed (the wheels' unit).
#[derive(Debug, Clone)]
pub struct NetExport<'a> {
    /// The genes, layer by layer as `best.json` holds them.
    pub genome: &'a Genome,
    /// The net they fill.
    pub controller: &'a ControllerSettings,
    /// The sensors the net reads (`sensors.used`); the others read 0, as in the simulator.
    pub used: &'a [usize],
    /// The wheels' top speed (`robot.v_max_mm_per_s`): an action drives them at it.
    pub v_max_mm_per_s: f32,
    /// Where the genome came from, for the file's comment.
    pub source: &'a str,
    /// The modular mode's battery and light follower, in that mode.
    pub modular: Option<ModularExport>,
}

/// A dense layer: each unit's weights (unit-major), then the units' biases.
struct Layer {
    inputs: usize,
    weights: Vec<f32>,
    bias: Vec<f32>,
}

impl Layer {
    /// The weights from each input to every unit, input by input.
    fn by_input(&self) -> Vec<Vec<f32>> {
        let units = self.bias.len();
        (0..self.inputs).map(|i| (0..units).map(|j| self.weights[j * self.inputs + i]).collect()).collect()
    }
}

struct Layers {
    hidden: Option<Layer>,
    output: Layer,
}

/// A float as a C literal that reads back to the same bits (Rust's shortest round-trip form).
pub fn c_literal(v: f32) -> String {
    let text = format!("{v:?}");
    let text = if text.contains(['.', 'e', 'E']) || text.contains("inf") || text.contains("NaN") {
        text
    } else {
        format!("{text}.0")
    };
    format!("{text}f")
}

/// `text` as it may stand inside a C comment whatever it holds: printable ASCII without `*`, `?`
/// and `\` (no comment's end or start, no trigraph, no line splice), each other character `_`.
pub fn c_comment_text(text: &str) -> String {
    text.chars()
        .map(|c| if (' '..='~').contains(&c) && !matches!(c, '*' | '?' | '\\') { c } else { '_' })
        .collect()
}

/// A float array as a C constant named `name`, six values a line.
pub fn c_array(name: &str, values: &[f32]) -> String {
    let body: Vec<String> = values.iter().map(|v| c_literal(*v)).collect();
    let mut s = format!("static const float {name}[{}] = {{", values.len().max(1));
    for (k, v) in body.iter().enumerate() {
        s.push_str(if k % 6 == 0 { "\n    " } else { " " });
        s.push_str(v);
        s.push(',');
    }
    if values.is_empty() {
        s.push_str("0.0f");
    }
    s.push_str("\n};\n");
    s
}

impl NetExport<'_> {
    fn context_units(&self) -> usize {
        self.controller.context_units()
    }

    /// The header: the state, the output, the three calls.
    pub fn header(&self) -> String {
        let c = self.controller;
        format!(
            "/* neurogen_controller.h: an evolved Khepera controller, from {source}.\n\
             * Written by `neurogen export`; docs/model.md (\"Export\") says every mapping. */\n\
             #ifndef NEUROGEN_CONTROLLER_H\n#define NEUROGEN_CONTROLLER_H\n\n\
             #define NEUROGEN_INPUTS {NUM_SENSORS}\n#define NEUROGEN_HIDDEN {hidden}\n\
             #define NEUROGEN_CONTEXT {context}\n\n\
             /* The robot's four actions, as the paper numbers its outputs (y1, y2). */\n\
             enum neurogen_action {{\n    NEUROGEN_FORWARD = 0,  /* (0, 0) */\n    NEUROGEN_BACKWARD = 1, /* (1, 0) */\n    \
             NEUROGEN_TURN_LEFT = 2, /* (0, 1) */\n    NEUROGEN_TURN_RIGHT = 3 /* (1, 1) */\n}};\n\n\
             /* What a recurrent net carries from one step to the next; owned by the caller. */\n\
             struct neurogen_state {{\n    float context[NEUROGEN_CONTEXT > 0 ? NEUROGEN_CONTEXT : 1];\n{state_extra}}};\n\n\
             /* One step's decision. */\n\
             struct neurogen_output {{\n    enum neurogen_action action; /* {action_words} */\n    \
             float net[2];                /* the two outputs' sums */\n    \
             float left_mm_per_s;         /* the left wheel's speed */\n    \
             float right_mm_per_s;        /* the right wheel's speed */\n{output_extra}}};\n\n\
             /* Clears the context: call it before a run's first step. */\n\
             void neurogen_reset(struct neurogen_state *state);\n\n\
             /* One step from the IR sensors' raw readings as the Khepera gives them, 0 to 1023 each,\n \
             * sensors 0 to 7 in the robot's own order (the scale of the .sam tables). */\n\
             struct neurogen_output neurogen_step_raw(struct neurogen_state *state, const unsigned short ir[NEUROGEN_INPUTS]);\n\n\
             /* One step from readings already scaled as the simulator's inputs (0 to 1). */\n\
             struct neurogen_output neurogen_step(struct neurogen_state *state, const float inputs[NEUROGEN_INPUTS]);\n\n\
             {modular_calls}#endif\n",
            source = c_comment_text(self.source),
            hidden = c.hidden_units,
            context = self.context_units(),
            state_extra = if self.modular.is_some() {
                "    int battery;      /* steps of energy left */\n    int homing;       /* 1 while the battery is low */\n    \
                 int on_charger;   /* the floor sensor at the last step */\n    int avoiding_for; /* steps the net keeps driving */\n    \
                 int stepped;      /* a step was taken since the reset */\n"
            } else {
                ""
            },
            output_extra = if self.modular.is_some() {
                "    int homing;                  /* 1 while homing to the charger */\n    \
                 int followed_light;          /* 1 when the light follower chose the action */\n    \
                 int battery_steps_left;      /* the battery before this step's energy */\n"
            } else {
                ""
            },
            modular_calls = self.modular.as_ref().map_or(String::new(), ModularExport::header),
            action_words = match c.motors {
                Motors::Actions => "the action the outputs choose",
                Motors::Wheels => "the action whose wheels turn the same ways (for display)",
            },
        )
    }

    /// The source: the weights as constants, the step.
    pub fn source(&self) -> String {
        let c = self.controller;
        let first_inputs = NUM_SENSORS + self.context_units();
        let layers = self.layers();
        let mut s = format!(
            "/* neurogen_controller.c: an evolved Khepera controller, from {source}.\n \
             * Written by `neurogen export`. Inputs: each IR reading divided by 1023, at most 1, the\n \
             * sensors the net does not read (sensors.used = {used:?}) 0; {layers}; outputs {outputs}.\n \
             * Computed as the simulator computes it: each sum is its bias plus each weight times its\n \
             * input, in input order, in float, without fused multiply-adds (compile as ISO C,\n \
             * -std=c99, or with -ffp-contract=off). */\n\
             #include <math.h>\n#include \"neurogen_controller.h\"\n\n",
            source = c_comment_text(self.source),
            used = self.used,
            layers = match (c.hidden_units, c.recurrent) {
                (0, Recurrence::None) => "no hidden layer".to_string(),
                (0, _) => "no hidden layer, the last outputs read as 2 more inputs".to_string(),
                (h, r) => format!(
                    "{h} hidden {} units{}",
                    if c.activation == Activation::Step { "step" } else { "tanh" },
                    match r {
                        Recurrence::None => "",
                        Recurrence::Hidden => ", their last activations read as more inputs",
                        Recurrence::Output => ", the last outputs read as 2 more inputs",
                    }
                ),
            },
            outputs = match c.motors {
                Motors::Actions =>
                    format!("1 when a sum reaches {}, the pair one of four actions", c.threshold),
                Motors::Wheels => format!("tanh of each sum, times {} mm/s, the wheels", self.v_max_mm_per_s),
            },
        );
        let mask: Vec<f32> =
            (0..NUM_SENSORS).map(|i| if self.used.contains(&i) { 1.0 } else { 0.0 }).collect();
        s.push_str(&c_array("mask", &mask));
        let steps = c.motors == Motors::Actions || (c.hidden_units > 0 && c.activation == Activation::Step);
        if steps {
            let _ = writeln!(s, "static const float threshold = {};", c_literal(c.threshold));
        }
        let _ = writeln!(s, "static const float v_max_mm_per_s = {};\n", c_literal(self.v_max_mm_per_s));
        if let Some(h) = &layers.hidden {
            s.push_str(&c_array("hidden_weights", &h.weights));
            s.push_str(&c_array("hidden_bias", &h.bias));
        }
        s.push_str(&c_array("output_weights", &layers.output.weights));
        s.push_str(&c_array("output_bias", &layers.output.bias));
        if let Some(m) = &self.modular {
            s.push_str(&m.constants());
        }
        s.push_str(&self.step_body(first_inputs, layers.output.inputs));
        if let Some(m) = &self.modular {
            s.push_str(&m.source());
        }
        s
    }

    /// The genes as layers, as `best.json` holds them (missing genes read 0: the genome's length
    /// is checked where it is read).
    fn layers(&self) -> Layers {
        let first_inputs = NUM_SENSORS + self.context_units();
        let mut genes = self.genome.0.iter().copied();
        let mut layer = |inputs: usize, units: usize| Layer {
            inputs,
            weights: (0..inputs * units).map(|_| genes.next().unwrap_or(0.0)).collect(),
            bias: (0..units).map(|_| genes.next().unwrap_or(0.0)).collect(),
        };
        match self.controller.hidden_units {
            0 => Layers { hidden: None, output: layer(first_inputs, 2) },
            h => {
                let hidden = layer(first_inputs, h);
                Layers { hidden: Some(hidden), output: layer(h, 2) }
            }
        }
    }

    fn step_body(&self, first_inputs: usize, outputs_in: usize) -> String {
        let c = self.controller;
        let k = self.context_units();
        let mut s = String::from(
            "\nvoid neurogen_reset(struct neurogen_state *state)\n{\n    int i;\n    \
             for (i = 0; i < (NEUROGEN_CONTEXT > 0 ? NEUROGEN_CONTEXT : 1); i++) {\n        state->context[i] = 0.0f;\n    }\n{reset_extra}}\n\n\
             /* net = b + w[0] x[0] + w[1] x[1] + ..., in order. */\n\
             static float sum(const float *w, float b, const float *x, int n)\n{\n    float net = b;\n    int i;\n    \
             for (i = 0; i < n; i++) {\n        net += w[i] * x[i];\n    }\n    return net;\n}\n\n\
             struct neurogen_output neurogen_step(struct neurogen_state *state, const float inputs[NEUROGEN_INPUTS])\n{\n    \
             struct neurogen_output out;\n",
        )
        .replace(
            "{reset_extra}",
            if self.modular.is_some() {
                "    state->battery = battery_steps;\n    state->homing = 0;\n    state->on_charger = 0;\n    \
                 state->avoiding_for = 0;\n    state->stepped = 0;\n"
            } else {
                ""
            },
        );
        let _ = writeln!(s, "    float x[{}];", first_inputs.max(1));
        if c.hidden_units > 0 {
            let _ = writeln!(s, "    float hidden[{}];", c.hidden_units);
        }
        s.push_str("    float y[2];\n    int i;\n");
        s.push_str(
            "    for (i = 0; i < NEUROGEN_INPUTS; i++) {\n        x[i] = inputs[i] * mask[i];\n    }\n",
        );
        if k > 0 {
            s.push_str("    for (i = 0; i < NEUROGEN_CONTEXT; i++) {\n        x[NEUROGEN_INPUTS + i] = state->context[i];\n    }\n");
        } else {
            s.push_str("    (void)state;\n");
        }
        let below = if c.hidden_units > 0 {
            let activate = match c.activation {
                Activation::Step => "net >= threshold ? 1.0f : 0.0f",
                Activation::Tanh => "tanhf(net)",
            };
            let _ = write!(
                s,
                "    for (i = 0; i < NEUROGEN_HIDDEN; i++) {{\n        float net = sum(&hidden_weights[i * {first_inputs}], hidden_bias[i], x, {first_inputs});\n        \
                 hidden[i] = {activate};\n    }}\n"
            );
            "hidden"
        } else {
            "x"
        };
        let _ = write!(
            s,
            "    for (i = 0; i < 2; i++) {{\n        out.net[i] = sum(&output_weights[i * {outputs_in}], output_bias[i], {below}, {outputs_in});\n    }}\n"
        );
        match c.motors {
            Motors::Actions => s.push_str(
                "    y[0] = out.net[0] >= threshold ? 1.0f : 0.0f;\n    y[1] = out.net[1] >= threshold ? 1.0f : 0.0f;\n    \
                 out.action = (enum neurogen_action)(y[0] > 0.5f ? (y[1] > 0.5f ? 3 : 1) : (y[1] > 0.5f ? 2 : 0));\n    \
                 out.left_mm_per_s = (out.action == NEUROGEN_FORWARD || out.action == NEUROGEN_TURN_RIGHT ? 1.0f : -1.0f) * v_max_mm_per_s;\n    \
                 out.right_mm_per_s = (out.action == NEUROGEN_FORWARD || out.action == NEUROGEN_TURN_LEFT ? 1.0f : -1.0f) * v_max_mm_per_s;\n",
            ),
            Motors::Wheels => s.push_str(
                "    y[0] = tanhf(out.net[0]);\n    y[1] = tanhf(out.net[1]);\n    \
                 out.action = (enum neurogen_action)(y[0] >= 0.0f ? (y[1] >= 0.0f ? 0 : 3) : (y[1] >= 0.0f ? 2 : 1));\n    \
                 out.left_mm_per_s = y[0] * v_max_mm_per_s;\n    out.right_mm_per_s = y[1] * v_max_mm_per_s;\n",
            ),
        }
        match c.recurrent {
            Recurrence::None => {}
            Recurrence::Hidden => s.push_str(
                "    for (i = 0; i < NEUROGEN_CONTEXT; i++) {\n        state->context[i] = hidden[i];\n    }\n",
            ),
            Recurrence::Output => s.push_str("    state->context[0] = y[0];\n    state->context[1] = y[1];\n"),
        }
        if self.modular.is_some() {
            // The net alone: its output says no behaviour took over.
            s.push_str("    out.homing = 0;\n    out.followed_light = 0;\n    out.battery_steps_left = state->battery;\n");
        }
        s.push_str(
            "    return out;\n}\n\n\
             struct neurogen_output neurogen_step_raw(struct neurogen_state *state, const unsigned short ir[NEUROGEN_INPUTS])\n{\n    \
             float inputs[NEUROGEN_INPUTS];\n    int i;\n    for (i = 0; i < NEUROGEN_INPUTS; i++) {\n        \
             float v = (float)ir[i] / 1023.0f;\n        inputs[i] = v < 1.0f ? v : 1.0f;\n    }\n    \
             return neurogen_step(state, inputs);\n}\n",
        );
        s
    }
}

impl NetExport<'_> {
    /// The net as an ONNX model (opset [`onnx::OPSET`]): inputs `inputs` (`[batch, 8]`, the
    /// readings scaled as `neurogen_step` takes them) and, for a recurrent net, `context`
    /// (`[batch, K]`, zeros at a run's start); outputs `sums`, `outputs`, `action` (0 forward, 1
    /// backward, 2 left, 3 right), `wheels_mm_per_s` and, for a recurrent net, `context_out`, the
    /// next step's `context`. Each sum is computed in the simulator's order (see
    /// [`onnx::ordered_sums`]).
    pub fn onnx(&self) -> Vec<u8> {
        use onnx::{Attr, Dim, Elem, Graph};
        let c = self.controller;
        let k = self.context_units();
        let layers = self.layers();
        let mut g = Graph::default();
        let batch = Dim::Named("batch");
        g.input("inputs", &[batch, Dim::Fixed(NUM_SENSORS)], "the IR readings, each count / 1023, at most 1");
        let mask: Vec<f32> =
            (0..NUM_SENSORS).map(|i| if self.used.contains(&i) { 1.0 } else { 0.0 }).collect();
        let mask = g.constant(&[NUM_SENSORS], &mask);
        let masked = g.op("Mul", &["inputs", &mask], &[]);
        let mut x = onnx::columns(&mut g, &masked, NUM_SENSORS);
        if k > 0 {
            g.input("context", &[batch, Dim::Fixed(k)], "the last step's context_out; zeros at the start");
            x.extend(onnx::columns(&mut g, "context", k));
        }
        let threshold = std::cell::OnceCell::new();
        let step = |g: &mut Graph, sums: &str| {
            let threshold = threshold.get_or_init(|| g.constant(&[], &[c.threshold])).clone();
            let at_least = g.op("GreaterOrEqual", &[sums, &threshold], &[]);
            g.op("Cast", &[&at_least], &[Attr::Int("to", Elem::Float as i64)])
        };
        let below = match &layers.hidden {
            Some(h) => {
                let sums = onnx::ordered_sums(&mut g, &x, &h.by_input(), &h.bias);
                let hidden = match c.activation {
                    Activation::Step => step(&mut g, &sums),
                    Activation::Tanh => g.op("Tanh", &[&sums], &[]),
                };
                if c.recurrent == Recurrence::Hidden {
                    g.node("Identity", &[&hidden], &["context_out"], &[]);
                }
                onnx::columns(&mut g, &hidden, h.bias.len())
            }
            None => x,
        };
        let sums = onnx::ordered_sums(&mut g, &below, &layers.output.by_input(), &layers.output.bias);
        g.node("Identity", &[&sums], &["sums"], &[]);
        let y = match c.motors {
            Motors::Actions => step(&mut g, "sums"),
            Motors::Wheels => g.op("Tanh", &["sums"], &[]),
        };
        g.node("Identity", &[&y], &["outputs"], &[]);
        if c.recurrent == Recurrence::Output {
            g.node("Identity", &[&y], &["context_out"], &[]);
        }
        let index = match c.motors {
            // (y1, y2) read as y1 + 2 y2: the paper's numbering of the four actions.
            Motors::Actions => {
                let place = g.constant(&[2, 1], &[1.0, 2.0]);
                g.op("MatMul", &["outputs", &place], &[])
            }
            // Which wheels turn backward, (l, r): (0, 0) forward, (1, 1) backward, (1, 0) left,
            // (0, 1) right, read as 2 l + 3 r - 4 l r.
            Motors::Wheels => {
                let zero = g.constant(&[], &[0.0]);
                let below_zero = g.op("Less", &["outputs", &zero], &[]);
                let back = g.op("Cast", &[&below_zero], &[Attr::Int("to", Elem::Float as i64)]);
                let place = g.constant(&[2, 1], &[2.0, 3.0]);
                let placed = g.op("MatMul", &[&back, &place], &[]);
                let both =
                    g.op("ReduceProd", &[&back], &[Attr::Ints("axes", vec![1]), Attr::Int("keepdims", 1)]);
                let four = g.constant(&[], &[4.0]);
                let both4 = g.op("Mul", &[&both, &four], &[]);
                g.op("Sub", &[&placed, &both4], &[])
            }
        };
        let index = g.op("Cast", &[&index], &[Attr::Int("to", Elem::Int64 as i64)]);
        let axis = g.constant_i64(&[1], &[1]);
        g.node("Squeeze", &[&index, &axis], &["action"], &[]);
        match c.motors {
            Motors::Actions => {
                let table: Vec<f32> = crate::spec::Action::ALL
                    .iter()
                    .flat_map(|a| {
                        let (l, r) = a.wheel_factors();
                        [l * self.v_max_mm_per_s, r * self.v_max_mm_per_s]
                    })
                    .collect();
                let table = g.constant(&[4, 2], &table);
                g.node("Gather", &[&table, "action"], &["wheels_mm_per_s"], &[Attr::Int("axis", 0)]);
            }
            Motors::Wheels => {
                let v_max = g.constant(&[], &[self.v_max_mm_per_s]);
                g.node("Mul", &["outputs", &v_max], &["wheels_mm_per_s"], &[]);
            }
        }
        let two = [batch, Dim::Fixed(2)];
        g.output("sums", Elem::Float, &two, "the two output units' sums");
        g.output("outputs", Elem::Float, &two, "y1, y2: 0 or 1 (actions), or each wheel's -1..1 (wheels)");
        g.output("action", Elem::Int64, &[batch], "0 forward, 1 backward, 2 turn left, 3 turn right");
        g.output("wheels_mm_per_s", Elem::Float, &two, "the left and right wheels' speeds, mm/s");
        if k > 0 {
            g.output("context_out", Elem::Float, &[batch, Dim::Fixed(k)], "the next step's context");
        }
        let doc = format!(
            "An evolved Khepera controller from {}, written by neurogen export; docs/model.md (\"Export\").",
            self.source
        );
        g.model("neurogen_controller", &doc)
    }
}

/// The modular mode's fixed behaviours around the net, for its C: the battery and its charger,
/// and the light follower that homes when the battery is low.
#[derive(Debug, Clone)]
pub struct ModularExport {
    /// `[modular]`: the battery, the thresholds, the follower's dead zone.
    pub settings: ModularSettings,
    /// The ambient light sensors' directions from the heading (the IR sensors' own).
    pub light_directions_rad: [f32; NUM_SENSORS],
}

impl ModularExport {
    /// The header's additions: the battery in the state, the behaviour in the output, the calls.
    fn header(&self) -> String {
        "/* The modular mode: the battery, and homing to the charger by the light when it is low. The\n \
         * light sensors are the same 8 positions as the IR; floor is 1 over the charging area. */\n\
         struct neurogen_output neurogen_step_modular(struct neurogen_state *state, const float inputs[NEUROGEN_INPUTS],\n    \
         const float light[NEUROGEN_INPUTS], int floor);\n\
         struct neurogen_output neurogen_step_modular_raw(struct neurogen_state *state, const unsigned short ir[NEUROGEN_INPUTS],\n    \
         const unsigned short light[NEUROGEN_INPUTS], int floor);\n\n"
            .to_string()
    }

    /// The modular mode's settings as constants.
    fn constants(&self) -> String {
        let m = &self.settings;
        let low = (m.battery_steps as f32 * m.low_fraction).floor() as usize;
        let mut s = String::from("\n/* The modular mode (docs/model.md, \"Modular mode\"). */\n");
        let _ = writeln!(s, "static const int battery_steps = {};", m.battery_steps);
        let _ = writeln!(s, "static const int battery_low = {low};");
        let _ = writeln!(s, "static const float obstacle_threshold = {};", c_literal(m.obstacle_threshold));
        let _ = writeln!(s, "static const float light_threshold = {};", c_literal(m.light_threshold));
        let _ = writeln!(
            s,
            "static const float dead_zone_rad = {};",
            c_literal(m.follow_dead_zone_deg.to_radians())
        );
        let _ = writeln!(s, "static const int avoid_persistence_steps = {};", m.avoid_persistence_steps);
        let _ =
            writeln!(s, "static const int charge_while_avoiding = {};", u8::from(m.charge_while_avoiding));
        s.push_str(&c_array("light_directions_rad", &self.light_directions_rad));
        s
    }

    /// The battery and the follower around the net's step; computed as `sim::modular` does.
    fn source(&self) -> String {
        let mut s = String::new();
        s.push_str(
            "\n/* The fixed light follower: toward the mean direction of the light sensors weighted by what\n \
             * each reads above the dimmest; forward once it is within the dead zone. */\n\
             static enum neurogen_action follow_light(const float light[NEUROGEN_INPUTS])\n{\n    \
             float lowest = light[0], x = 0.0f, y = 0.0f, bearing;\n    int i;\n    \
             for (i = 1; i < NEUROGEN_INPUTS; i++) {\n        if (light[i] < lowest) lowest = light[i];\n    }\n    \
             for (i = 0; i < NEUROGEN_INPUTS; i++) {\n        \
             x += (light[i] - lowest) * cosf(light_directions_rad[i]);\n        \
             y += (light[i] - lowest) * sinf(light_directions_rad[i]);\n    }\n    \
             bearing = atan2f(y, x);\n    \
             if (fabsf(bearing) <= dead_zone_rad) return NEUROGEN_FORWARD;\n    \
             return bearing > 0.0f ? NEUROGEN_TURN_LEFT : NEUROGEN_TURN_RIGHT;\n}\n\n\
             struct neurogen_output neurogen_step_modular(struct neurogen_state *state, const float inputs[NEUROGEN_INPUTS],\n    \
             const float light[NEUROGEN_INPUTS], int floor)\n{\n    \
             struct neurogen_output out;\n    float highest = 0.0f, brightest = light[0], dimmest = light[0];\n    int i;\n    \
             if (state->stepped) {\n        \
             /* The last step's energy, then the floor sensor after its move: entering the area fills\n         \
             * the battery and the robot avoids again. */\n        \
             int entered = floor && !state->on_charger;\n        \
             if (state->battery > 0) state->battery -= 1;\n        \
             state->on_charger = floor != 0;\n        \
             if (entered && (charge_while_avoiding || state->homing)) {\n            \
             state->battery = battery_steps;\n            state->homing = 0;\n        }\n    }\n    \
             state->stepped = 1;\n    \
             out = neurogen_step(state, inputs);\n    \
             out.followed_light = 0;\n    \
             if (!state->homing && state->battery <= battery_low) state->homing = 1;\n    \
             out.homing = state->homing;\n    \
             out.battery_steps_left = state->battery;\n    \
             if (!state->homing) return out;\n    \
             for (i = 0; i < NEUROGEN_INPUTS; i++) {\n        float v = inputs[i] * mask[i];\n        if (v > highest) highest = v;\n    }\n    \
             if (highest > obstacle_threshold) {\n        state->avoiding_for = avoid_persistence_steps;\n        return out;\n    }\n    \
             if (state->avoiding_for > 0) {\n        state->avoiding_for -= 1;\n        return out;\n    }\n    \
             for (i = 1; i < NEUROGEN_INPUTS; i++) {\n        \
             if (light[i] > brightest) brightest = light[i];\n        if (light[i] < dimmest) dimmest = light[i];\n    }\n    \
             if (!(brightest - dimmest > light_threshold)) return out;\n    \
             out.action = follow_light(light);\n    out.followed_light = 1;\n    \
             out.left_mm_per_s = (out.action == NEUROGEN_FORWARD || out.action == NEUROGEN_TURN_RIGHT ? 1.0f : -1.0f) * v_max_mm_per_s;\n    \
             out.right_mm_per_s = (out.action == NEUROGEN_FORWARD || out.action == NEUROGEN_TURN_LEFT ? 1.0f : -1.0f) * v_max_mm_per_s;\n    \
             return out;\n}\n\n\
             struct neurogen_output neurogen_step_modular_raw(struct neurogen_state *state, const unsigned short ir[NEUROGEN_INPUTS],\n    \
             const unsigned short light[NEUROGEN_INPUTS], int floor)\n{\n    \
             float inputs[NEUROGEN_INPUTS], ambient[NEUROGEN_INPUTS];\n    int i;\n    \
             for (i = 0; i < NEUROGEN_INPUTS; i++) {\n        \
             float v = (float)ir[i] / 1023.0f, a = (float)light[i] / 1023.0f;\n        \
             inputs[i] = v < 1.0f ? v : 1.0f;\n        ambient[i] = a < 1.0f ? a : 1.0f;\n    }\n    \
             return neurogen_step_modular(state, inputs, ambient, floor);\n}\n",
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_comment_holds_any_text_without_ending_or_splicing() {
        let hostile = "a*??/\n/ extern int x; /*b*/ c\\\u{202e}é";
        let said = c_comment_text(hostile);
        assert_eq!(said, "a___/_/ extern int x; /_b_/ c___");
        assert!(!said.contains("*/") && !said.contains("/*") && !said.contains("??"));
        assert_eq!(c_comment_text("runs/env2/best.json"), "runs/env2/best.json");
    }
}
