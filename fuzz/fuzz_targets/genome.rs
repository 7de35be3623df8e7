//! The genome file reader on arbitrary bytes: it may reject them, never panic; what it accepts is
//! 18 finite genes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurogen::brain::GenomeFile;

fuzz_target!(|data: &[u8]| {
    let Ok(file) = serde_json::from_slice::<GenomeFile>(data) else { return };
    if let Ok(genome) = file.genome("fuzz.json") {
        assert!(genome.0.iter().all(|g| g.is_finite()));
    }
});
