//! The simulations the tests build: an empty arena, default settings edited, fixed genomes.

// Each test binary uses its own part of these.
#![allow(dead_code)]
use neurogen::brain::{GENOME_LEN, Genome};
use neurogen::sim::Sim;
use neurogen::spec::EnvironmentSpec;
use neurogen::spec::{EnvironmentSource, Settings};

/// An empty square arena of `size_mm`.
pub fn empty_arena(size_mm: f32) -> EnvironmentSpec {
    EnvironmentSpec::parse(
        &format!("name = 'empty'\n[arena]\nwidth_mm = {size_mm}\nheight_mm = {size_mm}\n"),
        "test",
    )
    .unwrap()
}

pub fn sim_in(env: EnvironmentSpec, edit: impl FnOnce(&mut Settings)) -> Sim {
    let mut s = Settings::defaults().unwrap();
    s.khepera_mut().unwrap().environment = EnvironmentSource::Inline(env);
    edit(&mut s);
    Sim::from_settings(s).unwrap()
}

/// Biases only: `(b0 >= 0, b1 >= 0)` is the action whatever the sensors say.
pub fn constant_genome(b0: f32, b1: f32) -> Genome {
    let mut g = vec![0.0; GENOME_LEN];
    g[Genome::bias_index(0)] = b0;
    g[Genome::bias_index(1)] = b1;
    Genome(g)
}

pub fn avoider() -> Genome {
    let file: neurogen::brain::GenomeFile = serde_json::from_str(neurogen::brain::AVOIDER_GENOME).unwrap();
    file.genome("avoider").unwrap()
}
