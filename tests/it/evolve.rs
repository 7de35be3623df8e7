//! `neurogen evolve` end to end: outputs, determinism across runs and thread counts, and that
//! evolution works.

use std::path::Path;

use crate::common::{neurogen, sim_in, temp_dir};
use neurogen::brain::GenomeFile;
use neurogen::ga::{self, evaluation_rng};
use neurogen::rng::{Stream, stream};
use neurogen::spec::EnvironmentSpec;

/// Runs `evolve` in `out`'s parent folder, where its default recording goes
/// (`recordings/<experiment>.rrd`), not in the checkout.
fn run(out: &Path, args: &[&str]) {
    let dir = out.parent().expect("an output folder inside a test folder");
    let status = neurogen()
        .current_dir(dir)
        .args(["evolve", "--out"])
        .arg(out)
        .args(args)
        .status()
        .expect("run neurogen");
    assert!(status.success(), "neurogen evolve {args:?} failed");
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

const SMALL: [&str; 8] = ["--env", "env2", "--seed", "7", "--population", "30", "--generations", "6"];

#[test]
fn same_seed_gives_identical_files_whatever_the_thread_count() {
    let dir = temp_dir("determinism");
    let (a, b, c) = (dir.join("a"), dir.join("b"), dir.join("c"));
    run(&a, &[&SMALL[..], &["--threads", "1"]].concat());
    run(&b, &[&SMALL[..], &["--threads", "2"]].concat());
    run(&c, &[&SMALL[..], &["--threads", "2"]].concat());
    for f in ["stats.csv", "best.json", "settings.toml"] {
        assert_eq!(read(&a.join(f)), read(&b.join(f)), "{f}: 1 thread vs 2");
        assert_eq!(read(&b.join(f)), read(&c.join(f)), "{f}: two runs");
    }
    let stats = String::from_utf8(read(&a.join("stats.csv"))).unwrap();
    assert_eq!(stats.lines().count(), 1 + 7, "header and generations 0..=6");
    // Named no sink, a run records to recordings/<experiment>.rrd where it was started, the
    // experiment named after its environment and the flags that change it, and after its folder
    // where that is another.
    assert!(dir.join("recordings/env2-seed7-pop30-gen6-a.rrd").is_file(), "the default recording");

    // Another seed gives other results.
    let d = dir.join("d");
    let mut other = SMALL.to_vec();
    other[3] = "8";
    run(&d, &other);
    assert_ne!(read(&a.join("stats.csv")), read(&d.join("stats.csv")));
}

#[test]
fn the_resolved_settings_rerun_the_same_experiment() {
    let dir = temp_dir("rerun");
    let (a, b) = (dir.join("a"), dir.join("b"));
    run(&a, &SMALL);
    let config = a.join("settings.toml");
    run(&b, &["--config", config.to_str().unwrap()]);
    assert_eq!(read(&a.join("stats.csv")), read(&b.join("stats.csv")));
    let best: GenomeFile = serde_json::from_slice(&read(&b.join("best.json"))).unwrap();
    assert_eq!(best.genes.len(), 18);
    assert_eq!(best.generation, Some(6));
}

struct Quiet;
impl ga::Observer for Quiet {
    fn generation(&mut self, _: &ga::GenerationReport<'_>) -> std::ops::ControlFlow<()> {
        std::ops::ControlFlow::Continue(())
    }
}

/// Thresholds come from measured runs: over seeds 1-10, 30 generations in env2 give a best of
/// 0.92-0.94 and a mean of 0.40-0.57 in generations 25-30 (generation 0: 0 and 0, every net spins),
/// and the final best is killed in 5 of 100 replays from fresh poses, with 0 blocked moves in 9 of
/// the 10 runs.
#[test]
fn evolution_in_env2_improves_and_the_best_avoids_obstacles() {
    let mut killed = 0;
    for seed in [1, 2, 3] {
        let sim = sim_in(EnvironmentSpec::load("env2").unwrap(), |s| {
            s.seed = seed;
            s.ga.generations = 30;
        });
        let evolution = ga::evolve(&sim, &mut Quiet);
        let h = &evolution.history;
        assert_eq!(h.len(), 31);
        let first = &h[0];
        let late_best = h[25..].iter().map(|g| g.best).sum::<f64>() / 6.0;
        let late_mean = h[25..].iter().map(|g| g.mean).sum::<f64>() / 6.0;
        eprintln!(
            "seed {seed}: gen 0 best {:.3} mean {:.3}; gens 25-30 best {late_best:.3} mean {late_mean:.3}",
            first.best, first.mean
        );
        assert!(
            late_best > first.best + 0.5 && late_best > 0.85,
            "best rises: {} -> {late_best}",
            first.best
        );
        assert!(late_mean > first.mean + 0.3, "mean rises: {} -> {late_mean}", first.mean);

        // The final best, replayed from 10 fresh random poses for 500 steps.
        let ga = &sim.settings.ga;
        let champion = ga::select_champion(&sim, &evolution, ga.final_candidates, ga.final_test_lives);
        let (mut kills, mut collisions) = (0, 0);
        for i in 0..10 {
            let mut rng = stream(99, &[Stream::Test as u64, i]);
            let start = sim.random_pose(&mut rng).unwrap();
            let o = sim.live(&champion.individual.genome, start, &mut rng, |_| {});
            kills += usize::from(o.kill.is_some());
            collisions += o.collisions;
        }
        eprintln!(
            "seed {seed}: final best (rank {}) killed in {kills} of 10 replays, {collisions} blocked moves",
            champion.rank
        );
        assert!(kills <= 1, "seed {seed}: killed in {kills} of 10 replays");
        assert!(collisions <= 25, "seed {seed}: {collisions} blocked moves in 5000 steps");
        killed += kills;

        // Evaluations are reproducible from the generator of (seed, generation, index).
        let e = &evolution.last[0];
        let again = ga::evaluate(&sim, 0, &e.genome, &mut evaluation_rng(seed, 30, e.index), e.index);
        assert_eq!(again.outcome, e.outcome);
    }
    assert!(killed <= 2, "{killed} of 30 replays killed");
}
