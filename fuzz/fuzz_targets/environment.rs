//! The environment reader on arbitrary bytes: it may reject them, never panic; what it accepts
//! builds a simulator (or is refused with an error) that lives a short life without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurogen::brain::Genome;
use neurogen::rng::{Stream, stream};
use neurogen::sensors::SensorTables;
use neurogen::sim::{Life, Sim};
use neurogen::spec::EnvironmentSpec;
use neurogen::spec::Settings;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(env) = EnvironmentSpec::parse(text, "fuzz.toml") else { return };
    let Ok(mut settings) = Settings::defaults() else { return };
    settings.ga.start_pose_attempts = settings.ga.start_pose_attempts.min(200);
    let Some(khepera) = settings.khepera() else { return };
    let Ok(tables) = SensorTables::builtin(khepera.sensors.distance_lookup) else { return };
    let genome = Genome(vec![1.0; khepera.controller.genome_len()]);
    let Ok(sim) = Sim::new(settings, env, tables) else { return };
    let mut rng = stream(1, &[Stream::Test as u64]);
    let Some(start) = sim.random_pose(&mut rng) else { return };
    let mut life = Life::new(&sim, &genome, start);
    for _ in 0..50 {
        let record = life.step(&mut rng);
        assert!(record.pose.x_mm.is_finite() && record.pose.y_mm.is_finite());
        if record.kill.is_some() {
            break;
        }
    }
});
