//! The genome file reader on arbitrary bytes: it may reject them, never panic; what it accepts for
//! a controller has that controller's length and finite genes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurogen::brain::GenomeFile;
use neurogen::spec::{Activation, ControllerSettings, Recurrence};

fuzz_target!(|data: &[u8]| {
    let Ok(file) = serde_json::from_slice::<GenomeFile>(data) else { return };
    // The paper's perceptron, and a recurrent hidden layer, as validated settings would give them.
    let recurrent = ControllerSettings {
        hidden_units: 3,
        activation: Activation::Tanh,
        recurrent: Recurrence::Hidden,
        ..ControllerSettings::perceptron()
    };
    for controller in [ControllerSettings::perceptron(), recurrent] {
        if let Ok(genome) = file.genome_for("fuzz.json", &controller) {
            assert_eq!(genome.0.len(), controller.genome_len());
            assert!(genome.0.iter().all(|g| g.is_finite()));
        }
    }
});
