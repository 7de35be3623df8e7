//! A maze policy (Kheperax's MLP: ReLU hidden units, two tanh outputs) as C99 and as ONNX, for a
//! robot with range finders and two bumpers: from the robot's laser distances in mm and its
//! bumpers' contacts to the two wheel actions and each wheel's displacement in a step, computed as
//! the stepper computes them.

use std::fmt::Write as _;

use super::stepper::MazeTask;
use crate::brain::Genome;
use crate::brain::onnx::{self, Dim, Elem, Graph};
use crate::brain::{c_array, c_comment_text, c_literal};
use crate::spec::maze_genome_len;

/// A maze policy to export: the task (its lasers, units and wheels) and the genes.
pub struct MazeExport<'a> {
    /// The task: its lasers, units and wheels, and the policy's size.
    pub task: &'a MazeTask,
    /// The policy's genes.
    pub genome: &'a Genome,
    /// Where the genome came from, for the files' comments.
    pub source: &'a str,
}

/// The genes split into the layers, input-major as QDax flattens them (missing genes read 0).
struct Mlp {
    /// `hidden_weights[i * hidden + j]`: input `i` to hidden unit `j`.
    hidden_weights: Vec<f32>,
    hidden_bias: Vec<f32>,
    /// `output_weights[j * 2 + k]`: hidden unit `j` to wheel `k`.
    output_weights: Vec<f32>,
    output_bias: Vec<f32>,
}

impl MazeExport<'_> {
    fn inputs(&self) -> usize {
        self.task.inputs()
    }

    fn lasers(&self) -> usize {
        self.inputs() - 2
    }

    fn mlp(&self) -> Mlp {
        let (n, h) = (self.inputs(), self.task.hidden_units());
        let mut genes = self.genome.0.iter().copied();
        let mut take = |k: usize| (0..k).map(|_| genes.next().unwrap_or(0.0)).collect::<Vec<f32>>();
        debug_assert_eq!(maze_genome_len(n, h), n * h + h + 2 * h + 2);
        Mlp {
            hidden_weights: take(n * h),
            hidden_bias: take(h),
            output_weights: take(2 * h),
            output_bias: take(2),
        }
    }

    fn robot(&self) -> &crate::spec::MazeRobotSpec {
        &self.task.file.maze.robot
    }

    /// The header: the output and the two calls.
    pub fn header(&self) -> String {
        format!(
            "/* neurogen_controller.h: an evolved maze policy, from {source}.\n\
             * Written by `neurogen export`; docs/model.md (\"Export\") says every mapping. */\n\
             #ifndef NEUROGEN_CONTROLLER_H\n#define NEUROGEN_CONTROLLER_H\n\n\
             #define NEUROGEN_LASERS {lasers}\n#define NEUROGEN_INPUTS {inputs}\n#define NEUROGEN_HIDDEN {hidden}\n\n\
             /* One step's decision. */\n\
             struct neurogen_output {{\n    float actions[2];     /* the left and right wheel actions, -1 to 1 */\n    \
             float left_mm;        /* the left wheel's displacement this step */\n    \
             float right_mm;       /* the right wheel's displacement this step */\n}};\n\n\
             /* One step from the robot's readings: each laser's distance to the nearest wall in mm, its\n \
             * lasers in the order of the maze file's laser_angles_deg ({angles:?} deg from the heading,\n \
             * counter-clockwise); a distance past {range} mm, negative or not a number reads as no wall.\n \
             * The bumpers: left then right, nonzero while touching. */\n\
             struct neurogen_output neurogen_step_raw(const float laser_mm[NEUROGEN_LASERS], const int bumpers[2]);\n\n\
             /* One step from the observation as the simulator builds it: each laser's distance in the\n \
             * maze's unit ({unit} mm), or {no_hit} for no wall; then the bumpers, 1 touching, -1 not. */\n\
             struct neurogen_output neurogen_step(const float observation[NEUROGEN_INPUTS]);\n\n\
             #endif\n",
            source = c_comment_text(self.source),
            lasers = self.lasers(),
            inputs = self.inputs(),
            hidden = self.task.hidden_units(),
            angles = self.robot().laser_angles_deg,
            range = self.robot().laser_range_mm,
            unit = self.task.file.maze.unit_mm,
            no_hit = self.robot().laser_no_hit,
        )
    }

    /// The source: the weights as constants, the step.
    pub fn source(&self) -> String {
        let r = self.robot();
        let m = self.mlp();
        let h = self.task.hidden_units();
        let mut s = format!(
            "/* neurogen_controller.c: an evolved maze policy, from {source}.\n \
             * Written by `neurogen export`. Inputs: the lasers' distances in the maze's unit (or the\n \
             * no-hit value), the bumpers 1 or -1; {h} hidden ReLU units; two tanh outputs, the wheel\n \
             * actions, clipped to -1..1, each times {step} mm a step. Computed as the simulator\n \
             * computes it: each sum is its bias plus each weight times its input, in input order, in\n \
             * float, without fused multiply-adds (compile as ISO C, -std=c99, or with\n \
             * -ffp-contract=off). */\n\
             #include <math.h>\n#include \"neurogen_controller.h\"\n\n",
            source = c_comment_text(self.source),
            step = r.wheel_step_mm,
        );
        let _ = writeln!(s, "static const float unit_mm = {};", c_literal(self.task.file.maze.unit_mm));
        let _ = writeln!(s, "static const float laser_range_mm = {};", c_literal(r.laser_range_mm));
        let _ = writeln!(s, "static const float laser_no_hit = {};", c_literal(r.laser_no_hit));
        let _ = writeln!(s, "static const float wheel_step_mm = {};\n", c_literal(r.wheel_step_mm));
        s.push_str(&c_array("hidden_weights", &m.hidden_weights));
        s.push_str(&c_array("hidden_bias", &m.hidden_bias));
        s.push_str(&c_array("output_weights", &m.output_weights));
        s.push_str(&c_array("output_bias", &m.output_bias));
        let _ = write!(
            s,
            "\nstruct neurogen_output neurogen_step(const float observation[NEUROGEN_INPUTS])\n{{\n    \
             struct neurogen_output out;\n    float hidden[{units}];\n    int i, j, k;\n    \
             for (j = 0; j < NEUROGEN_HIDDEN; j++) {{\n        float net = hidden_bias[j];\n        \
             for (i = 0; i < NEUROGEN_INPUTS; i++) {{\n            net += observation[i] * hidden_weights[i * NEUROGEN_HIDDEN + j];\n        }}\n        \
             hidden[j] = net > 0.0f ? net : 0.0f;\n    }}\n    \
             for (k = 0; k < 2; k++) {{\n        float net = output_bias[k];\n        float a;\n        \
             for (j = 0; j < NEUROGEN_HIDDEN; j++) {{\n            net += hidden[j] * output_weights[j * 2 + k];\n        }}\n        \
             a = tanhf(net);\n        out.actions[k] = a < -1.0f ? -1.0f : (a > 1.0f ? 1.0f : a);\n    }}\n    \
             out.left_mm = out.actions[0] * wheel_step_mm;\n    out.right_mm = out.actions[1] * wheel_step_mm;\n    \
             (void)hidden;\n    return out;\n}}\n\n\
             struct neurogen_output neurogen_step_raw(const float laser_mm[NEUROGEN_LASERS], const int bumpers[2])\n{{\n    \
             float observation[NEUROGEN_INPUTS];\n    int i;\n    for (i = 0; i < NEUROGEN_LASERS; i++) {{\n        \
             float d = laser_mm[i];\n        observation[i] = d >= 0.0f && d <= laser_range_mm ? d / unit_mm : laser_no_hit;\n    }}\n    \
             observation[NEUROGEN_LASERS] = bumpers[0] ? 1.0f : -1.0f;\n    \
             observation[NEUROGEN_LASERS + 1] = bumpers[1] ? 1.0f : -1.0f;\n    \
             return neurogen_step(observation);\n}}\n",
            units = h.max(1),
        );
        s
    }

    /// The policy as an ONNX model: input `observation` (`[batch, lasers + 2]`, as
    /// `neurogen_step` takes it), outputs `sums`, `actions` (-1..1) and `wheel_steps_mm`, each
    /// `[batch, 2]`. Each sum is computed in the stepper's order ([`onnx::ordered_sums`]).
    pub fn onnx(&self) -> Vec<u8> {
        let (n, h) = (self.inputs(), self.task.hidden_units());
        let m = self.mlp();
        let mut g = Graph::default();
        let batch = Dim::Named("batch");
        g.input(
            "observation",
            &[batch, Dim::Fixed(n)],
            "each laser's distance in the maze's unit or the no-hit value, then the bumpers (1 or -1)",
        );
        let x = onnx::columns(&mut g, "observation", n);
        let by_input: Vec<Vec<f32>> = (0..n).map(|i| m.hidden_weights[i * h..(i + 1) * h].to_vec()).collect();
        let hidden = if h > 0 {
            let sums = onnx::ordered_sums(&mut g, &x, &by_input, &m.hidden_bias);
            let relu = g.op("Relu", &[&sums], &[]);
            onnx::columns(&mut g, &relu, h)
        } else {
            Vec::new()
        };
        let by_unit: Vec<Vec<f32>> = (0..h).map(|j| m.output_weights[j * 2..j * 2 + 2].to_vec()).collect();
        let sums = onnx::ordered_sums(&mut g, &hidden, &by_unit, &m.output_bias);
        g.node("Identity", &[&sums], &["sums"], &[]);
        let tanh = g.op("Tanh", &["sums"], &[]);
        let (lo, hi) = (g.constant(&[], &[-1.0]), g.constant(&[], &[1.0]));
        g.node("Clip", &[&tanh, &lo, &hi], &["actions"], &[]);
        let step = g.constant(&[], &[self.robot().wheel_step_mm]);
        g.node("Mul", &["actions", &step], &["wheel_steps_mm"], &[]);
        let two = [batch, Dim::Fixed(2)];
        g.output("sums", Elem::Float, &two, "the two output units' sums");
        g.output("actions", Elem::Float, &two, "the left and right wheel actions, -1..1");
        g.output("wheel_steps_mm", Elem::Float, &two, "each wheel's displacement this step, mm");
        let doc = format!(
            "An evolved maze policy from {}, written by neurogen export; docs/model.md (\"Export\").",
            self.source
        );
        g.model("neurogen_maze_policy", &doc)
    }
}
