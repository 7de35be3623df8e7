//! The library in a few lines: evolve the paper's controller in env2, then evaluate the champion
//! from fresh start poses, as `neurogen test` does. `cargo run --release --example evolve`.

use neurogen::ga::{self, Unobserved};
use neurogen::spec::{EnvironmentSource, Settings};

fn main() -> anyhow::Result<()> {
    // The paper's settings (assets/experiments/default.toml), made smaller to run in a second.
    let mut settings = Settings::defaults()?;
    neurogen::task::set_environment(&mut settings, EnvironmentSource::Named("env2".into()), "the example")?;
    settings.ga.population = 40;
    settings.ga.generations = 15;
    let task = neurogen::task::build(settings)?;

    let evolution = ga::evolve(&*task, &mut Unobserved);
    for g in evolution.history.iter().step_by(5) {
        println!("generation {:>2}: best {:.3}, mean {:.3}", g.generation, g.best, g.mean);
    }

    // The best of the last generation over 10 test lives, each from its own seeded pose.
    let best = &evolution.last[0];
    let test = ga::final_test(&*task, &best.genome, best.index, 10);
    println!(
        "champion: {:.3} in its evaluation; over 10 test lives {:.3}, {} killed",
        best.outcome.fitness, test.mean_fitness, test.kills
    );
    Ok(())
}
