//! The genome file reader on arbitrary bytes: it may reject them, never panic; what it accepts for
//! a controller (or the maze task's policy) has that controller's length and finite genes.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use neurogen::brain::GenomeFile;
use neurogen::spec::{Activation, ControllerSettings, Recurrence, Settings};

/// The maze task's settings, as validated settings give them.
fn maze() -> &'static Settings {
    static MAZE: OnceLock<Settings> = OnceLock::new();
    MAZE.get_or_init(|| {
        let text = "task = \"maze\"\n[ga]\nalgorithm = \"map_elites\"\n";
        let layer = Settings::parse_layer(text, "maze.toml").expect("the maze's settings parse");
        Settings::from_layers(&[("maze.toml".into(), layer)]).expect("the maze's settings hold")
    })
}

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
        if let Ok(genome) = file.genome_for_controller("fuzz.json", &controller) {
            assert_eq!(genome.0.len(), controller.genome_len());
            assert!(genome.0.iter().all(|g| g.is_finite()));
        }
    }
    if let Ok(genome) = file.genome_for("fuzz.json", maze()) {
        assert_eq!(genome.0.len(), maze().genome_len());
        assert!(genome.0.iter().all(|g| g.is_finite()));
    }
});
