//! The controllers: the genome and its file; the paper's perceptron (8 IR inputs, 2 binary
//! outputs, one bias each), compiled for the fast loop; general nets beyond it (a hidden layer, a
//! context, wheel outputs); a pilot driven from outside; their wiring, for drawing; and their C,
//! for a robot.

mod controller;
mod export;
mod genome;
mod net;
pub mod onnx;
mod perceptron;
mod pilot;
mod wiring;

pub use controller::{Brain, Controller};
pub use export::{ModularExport, NetExport, c_array, c_comment_text, c_literal};
pub use genome::{AVOIDER_GENOME, GENOME_LEN, Genome, GenomeFile, MazePolicy, resolve_seed_genome};
pub use net::{Net, Thought};
pub use perceptron::{Decision, NUM_OUTPUTS, Perceptron};
pub use pilot::Pilot;
pub use wiring::{WiredInput, WiredLayer, Wiring};
