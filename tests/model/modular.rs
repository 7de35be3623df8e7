//! The modular mode (SPEC 7): battery, charging, light sensors, the light follower.

use crate::common::{avoider, constant_genome, sim_in};
use neurogen::rng::{Stream, stream};
use neurogen::sim::{KillCause, Life, Pose};
use neurogen::spec::Mode;
use neurogen::spec::{Action, EnvironmentSpec};

fn env1() -> EnvironmentSpec {
    EnvironmentSpec::load("env1").unwrap()
}

fn modular(edit: impl FnOnce(&mut neurogen::spec::Settings)) -> neurogen::sim::Sim {
    sim_in(env1(), |s| {
        s.khepera_mut().unwrap().mode = Mode::Modular;
        edit(s);
    })
}

#[test]
fn an_empty_battery_ends_the_life_at_its_last_step() {
    // A big arena with a charger far out of the way: drive a lap and never reach it.
    let mut env = crate::common::empty_arena(6000.0);
    env.lamp = env1().lamp;
    env.charging_area = env1().charging_area;
    let sim = sim_in(env, |s| s.khepera_mut().unwrap().mode = Mode::Modular);
    let capacity = sim.settings.khepera().unwrap().modular.battery_steps;
    let mut rng = stream(1, &[Stream::Test as u64]);
    let mut life =
        Life::new(&sim, &constant_genome(-1.0, -1.0), Pose { x_mm: 3000.0, y_mm: 200.0, heading_rad: 0.0 });
    let mut steps = 0;
    while !life.finished() {
        let r = life.step(&mut rng);
        steps += 1;
        let b = r.battery.unwrap();
        assert_eq!(b.level, capacity - steps);
        if steps < capacity {
            assert_eq!(r.kill, None);
        }
    }
    assert_eq!(steps, capacity, "dies at the step the battery empties");
    let o = life.outcome();
    assert_eq!((o.steps_lived, o.kill, o.charges), (capacity, Some(KillCause::BatteryEmpty), 0));
    // It drove straight in the open: 1 per step over 150 of 500 steps.
    assert!((o.fitness - capacity as f64 / sim.settings.ga.life_steps as f64).abs() < 1e-9);
}

#[test]
fn passing_over_the_charging_area_refills_and_gains_exactly_the_extra_steps() {
    // A charger in the middle of a big arena, so that nothing but the battery ends the life.
    let env = EnvironmentSpec::parse(
        "name = 'charger'\n[arena]\nwidth_mm = 4000.0\nheight_mm = 4000.0\n\
         [lamp]\nposition_mm = [2000.0, 2050.0]\n[charging_area]\ncenter_mm = [2000.0, 2000.0]\nradius_mm = 90.0\n",
        "test",
    )
    .unwrap();
    let sim = sim_in(env, |s| s.khepera_mut().unwrap().mode = Mode::Modular);
    let capacity = sim.settings.khepera().unwrap().modular.battery_steps;
    let c = sim.environment.charging_area.clone().unwrap();
    // 50 steps forward (400 mm) east of the charging area, heading west: it enters the area
    // on the way, then turns around on the spot until the battery is empty.
    let start = Pose {
        x_mm: c.center_mm[0] + c.radius_mm + 300.0,
        y_mm: c.center_mm[1],
        heading_rad: std::f32::consts::PI,
    };
    let mut rng = stream(2, &[Stream::Test as u64]);
    let mut life = Life::new(&sim, &constant_genome(-1.0, -1.0), start);
    let mut charged_at = None;
    let mut step = 0;
    while !life.finished() {
        step += 1;
        // Forward into the area, 9 turns (fewer than the kill window), then out again eastwards.
        let action = if step <= 45 {
            Action::Forward
        } else if step <= 54 {
            Action::TurnLeft
        } else {
            Action::Forward
        };
        let r = life.step_with(&mut rng, |_, _| action);
        let b = r.battery.unwrap();
        if b.charged {
            assert!(charged_at.is_none(), "one charge on entering, none while staying");
            charged_at = Some(r.step);
            assert_eq!(b.level, capacity);
            assert_eq!(r.floor, 1.0);
        }
    }
    let t = charged_at.expect("it entered the charging area");
    let o = life.outcome();
    assert_eq!(o.charges, 1);
    assert_eq!(o.kill, Some(KillCause::BatteryEmpty), "{o:?}");
    assert_eq!(o.steps_lived, t + capacity, "refilled at step {t}: {capacity} more steps from there");
}

#[test]
fn the_life_cap_holds_with_charging() {
    let sim = modular(|s| s.khepera_mut().unwrap().modular.battery_steps = 400);
    let c = sim.environment.charging_area.clone().unwrap();
    let mut rng = stream(3, &[Stream::Test as u64]);
    let start = Pose {
        x_mm: c.center_mm[0] + c.radius_mm + 50.0,
        y_mm: c.center_mm[1],
        heading_rad: std::f32::consts::PI,
    };
    let mut life = Life::new(&sim, &constant_genome(-1.0, -1.0), start);
    let mut step = 0;
    while !life.finished() {
        step += 1;
        let action = if step <= 10 {
            Action::Forward
        } else if step % 30 < 10 {
            Action::TurnLeft
        } else {
            Action::Forward
        };
        life.step_with(&mut rng, |_, _| action);
    }
    assert!(life.outcome().steps_lived <= sim.settings.ga.life_steps);
}

#[test]
fn light_sensors_read_more_toward_the_lamp_than_away_from_it() {
    let sim = modular(|_| {});
    let lamp = sim.environment.lamp.clone().unwrap().position_mm;
    // 250 mm from the lamp along the diagonal, facing it, then facing away.
    let (x, y) = (lamp[0] + 177.0, lamp[1] - 177.0);
    let toward = (lamp[1] - y).atan2(lamp[0] - x);
    let read = |heading: f32| {
        let mut life =
            Life::new(&sim, &constant_genome(-1.0, -1.0), Pose { x_mm: x, y_mm: y, heading_rad: heading });
        life.step(&mut stream(4, &[Stream::Test as u64])).light
    };
    let facing = read(toward);
    let away = read(toward + std::f32::consts::PI);
    let front = |l: [f32; 8]| l[2] + l[3];
    let back = |l: [f32; 8]| l[6] + l[7];
    assert!(front(facing) > front(away) + 0.2, "front: {facing:?} vs {away:?}");
    assert!(back(away) > back(facing) + 0.2, "back: {away:?} vs {facing:?}");
    // Farther from the lamp, less light.
    let mut far = Life::new(
        &sim,
        &constant_genome(-1.0, -1.0),
        Pose { x_mm: lamp[0] + 400.0, y_mm: lamp[1] - 400.0, heading_rad: toward },
    );
    let far = far.step(&mut stream(5, &[Stream::Test as u64])).light;
    assert!(front(far) < front(facing), "{far:?} vs {facing:?}");
}

/// From the far corner with a fixed obstacle avoider, homing from the first step: does the light
/// follower bring it to the charger within one battery?
#[test]
fn the_light_follower_reaches_the_charger_from_the_far_corner() {
    let sim = modular(|s| s.khepera_mut().unwrap().modular.low_fraction = 0.999);
    let w = sim.environment.arena.width_mm;
    let capacity = sim.settings.khepera().unwrap().modular.battery_steps;
    let mut reached = 0;
    let mut steps_needed = Vec::new();
    for i in 0..20u64 {
        let mut rng = stream(i, &[Stream::Test as u64]);
        // The corner opposite the charger, 60 to 120 mm from both walls, any heading.
        let x = w - 60.0 - rand::Rng::random::<f32>(&mut rng) * 60.0;
        let y = 60.0 + rand::Rng::random::<f32>(&mut rng) * 60.0;
        let heading = (rand::Rng::random::<f32>(&mut rng) * 2.0 - 1.0) * std::f32::consts::PI;
        let mut life = Life::new(&sim, &avoider(), Pose { x_mm: x, y_mm: y, heading_rad: heading });
        let mut followed = 0;
        while !life.finished() {
            let r = life.step(&mut rng);
            let b = r.battery.unwrap();
            followed += usize::from(b.followed_light);
            if b.charged {
                reached += 1;
                steps_needed.push(r.step);
                break;
            }
        }
        eprintln!("start {i}: followed the light for {followed} steps, {:?}", life.outcome());
    }
    eprintln!("reached the charger from the far corner in {reached} of 20 starts; steps: {steps_needed:?}");
    assert!(reached >= 15, "reached in {reached} of 20");
    assert!(steps_needed.iter().all(|s| *s <= capacity));
}

/// Measured over seeds 1-6 (100 generations, Table 1, env1): the final best recharged and outlived
/// one battery in 6, 6, 8, 6, 10 and 10 of 10 replays from fresh random poses.
#[test]
fn an_evolved_modular_best_recharges_and_outlives_one_battery() {
    struct Quiet;
    impl neurogen::ga::Observer for Quiet {
        fn generation(&mut self, _: &neurogen::ga::GenerationReport<'_>) -> std::ops::ControlFlow<()> {
            std::ops::ControlFlow::Continue(())
        }
    }
    for seed in [1, 4] {
        let sim = modular(|s| s.seed = seed);
        let evolution = neurogen::ga::evolve(&sim, &mut Quiet);
        let ga = &sim.settings.ga;
        let champion =
            neurogen::ga::select_champion(&sim, &evolution, ga.final_candidates, ga.final_test_lives);
        let capacity = sim.settings.khepera().unwrap().modular.battery_steps;
        let mut good = 0;
        for i in 0..10 {
            let mut rng = stream(77, &[Stream::Test as u64, i]);
            let start = sim.random_pose(&mut rng).unwrap();
            let o = sim.live(&champion.individual.genome, start, &mut rng, |_| {});
            good += usize::from(o.charges >= 1 && o.steps_lived > capacity);
        }
        eprintln!("seed {seed}: the final best recharged and outlived its battery in {good} of 10 replays");
        assert!(good >= 6, "seed {seed}: {good} of 10");
    }
}

#[test]
#[ignore = "needs the real Khepera tables: set NEUROGEN_REAL_TABLES to a folder of wall.sam, round.sam, small.sam, light.sam"]
fn the_real_light_table_loads_and_reads_more_toward_the_lamp() {
    let dir = std::env::var("NEUROGEN_REAL_TABLES").expect("NEUROGEN_REAL_TABLES");
    let sim = modular(|s| s.khepera_mut().unwrap().tables = neurogen::spec::TablesSource::Folder(dir.into()));
    let lamp = sim.environment.lamp.clone().unwrap().position_mm;
    let (x, y) = (lamp[0] + 150.0, lamp[1] - 150.0);
    let toward = (lamp[1] - y).atan2(lamp[0] - x);
    let read = |heading: f32| {
        let mut life =
            Life::new(&sim, &constant_genome(-1.0, -1.0), Pose { x_mm: x, y_mm: y, heading_rad: heading });
        life.step(&mut stream(6, &[Stream::Test as u64])).light
    };
    let (facing, away) = (read(toward), read(toward + std::f32::consts::PI));
    assert!(facing[2] + facing[3] > away[2] + away[3] + 0.2, "{facing:?} vs {away:?}");
}
