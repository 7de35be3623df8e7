//! The robot log reader (`neurogen replay --log`) on arbitrary bytes: it may reject them, never
//! panic; a log it accepts relives through the avoider's net in the default arena with a finite
//! path and fitness.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurogen::brain::{AVOIDER_GENOME, GenomeFile};
use neurogen::error::Origin;
use neurogen::sim::{RobotLog, Sim};
use neurogen::spec::Settings;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(log) = RobotLog::parse(text, &Origin::from("fuzz.csv")) else { return };
    let Ok(settings) = Settings::defaults() else { return };
    let Ok(sim) = Sim::from_settings(settings) else { return };
    let Ok(avoider) = serde_json::from_str::<GenomeFile>(AVOIDER_GENOME) else { return };
    let Ok(genome) = avoider.genome("avoider") else { return };
    let life = sim.relive_log(&genome, &log);
    assert_eq!(life.steps.len(), log.rows.len());
    assert!(life.outcome.fitness.is_finite());
    for s in &life.steps {
        assert!(s.inputs.iter().all(|v| (0.0..=1.0).contains(v)));
    }
});
