//! The model of SPEC 1-4: fitness terms, actions, kills, normalisation.

use crate::common::{constant_genome, empty_arena, sim_in};
use neurogen::rng::{Stream, stream};
use neurogen::sim::{KillCause, Life, Pose};
use neurogen::spec::Action;

fn pose(x: f32, y: f32, heading_deg: f32) -> Pose {
    Pose { x_mm: x, y_mm: y, heading_rad: heading_deg.to_radians() }
}

#[test]
fn straight_forward_near_nothing_scores_one_per_step() {
    let sim = sim_in(empty_arena(4000.0), |_| {});
    let mut rng = stream(1, &[Stream::Test as u64]);
    let mut life = Life::new(&sim, &constant_genome(-1.0, -1.0), pose(1000.0, 2000.0, 0.0));
    for step in 1..=100 {
        let r = life.step(&mut rng);
        assert_eq!(r.decision.action, Action::Forward);
        assert_eq!(r.increment, 1.0, "step {step}");
        assert!(!r.blocked && r.kill.is_none());
        assert!((r.pose.x_mm - (1000.0 + 8.0 * step as f32)).abs() < 1e-2);
    }
}

#[test]
fn spinning_on_the_spot_scores_zero_and_dies_at_the_window() {
    let sim = sim_in(empty_arena(2000.0), |_| {});
    let mut rng = stream(2, &[Stream::Test as u64]);
    let mut life = Life::new(&sim, &constant_genome(1.0, 1.0), pose(1000.0, 1000.0, 0.0));
    let window = sim.settings.khepera().unwrap().kill.window_steps;
    for step in 1..=window {
        let r = life.step(&mut rng);
        assert_eq!(r.decision.action, Action::TurnRight);
        assert_eq!(r.increment, 0.0);
        let expected = if step == window { Some(KillCause::Spinning) } else { None };
        assert_eq!(r.kill, expected, "step {step}");
    }
    assert!(life.finished());
    assert_eq!(life.outcome().steps_lived, window);
    assert_eq!(life.outcome().fitness, 0.0);
}

#[test]
fn a_saturated_sensor_scores_zero() {
    // Touching the wall ahead: the front sensors saturate, the forward move is blocked.
    let sim = sim_in(empty_arena(1000.0), |_| {});
    let mut rng = stream(3, &[Stream::Test as u64]);
    let x = 1000.0 - sim.settings.khepera().unwrap().robot.radius_mm - 1.0;
    let mut life = Life::new(&sim, &constant_genome(-1.0, -1.0), pose(x, 500.0, 0.0));
    let r = life.step(&mut rng);
    assert_eq!(r.inputs.iter().copied().fold(0.0, f32::max), 1.0, "{:?}", r.inputs);
    assert!(r.blocked);
    assert_eq!(r.increment, 0.0);
}

#[test]
fn a_robot_pushing_a_wall_is_stuck_at_the_window() {
    let sim = sim_in(empty_arena(1000.0), |_| {});
    let mut rng = stream(4, &[Stream::Test as u64]);
    let x = 1000.0 - sim.settings.khepera().unwrap().robot.radius_mm - 3.0;
    let mut life = Life::new(&sim, &constant_genome(-1.0, -1.0), pose(x, 500.0, 0.0));
    let window = sim.settings.khepera().unwrap().kill.window_steps;
    let mut kills = Vec::new();
    while !life.finished() {
        let r = life.step(&mut rng);
        kills.push(r.kill);
    }
    assert_eq!(kills.len(), window);
    assert_eq!(kills[window - 1], Some(KillCause::Stuck));
    assert!(kills[..window - 1].iter().all(Option::is_none));
}

#[test]
fn an_oscillator_between_two_cells_dies_at_the_window() {
    let sim = sim_in(empty_arena(2000.0), |_| {});
    let cell = sim.settings.khepera().unwrap().kill.cell_size_mm;
    let mut rng = stream(5, &[Stream::Test as u64]);
    // Just short of a cell boundary: forward crosses it, backward comes back.
    let mut life =
        Life::new(&sim, &constant_genome(-1.0, -1.0), pose(cell * 30.0 - 4.0, 1000.0 + cell / 2.0, 0.0));
    let window = sim.settings.khepera().unwrap().kill.window_steps;
    for step in 1..=window {
        let a = if step % 2 == 1 { Action::Forward } else { Action::Backward };
        let r = life.step_with(&mut rng, |_, _| a);
        assert!(r.increment > 0.99, "forward and backward both score");
        let expected = if step == window { Some(KillCause::Oscillating) } else { None };
        assert_eq!(r.kill, expected, "step {step}");
    }
}

#[test]
fn a_large_circle_is_not_killed() {
    let sim = sim_in(empty_arena(3000.0), |_| {});
    let mut rng = stream(6, &[Stream::Test as u64]);
    let mut life = Life::new(&sim, &constant_genome(-1.0, -1.0), pose(1500.0, 1300.0, 0.0));
    let (mut min_x, mut max_x) = (f32::MAX, f32::MIN);
    while !life.finished() {
        let step = life.outcome().steps_lived;
        // Three steps forward, one turn left: a circle of about 80 mm radius.
        let r =
            life.step_with(&mut rng, |_, _| if step % 4 == 3 { Action::TurnLeft } else { Action::Forward });
        min_x = min_x.min(r.pose.x_mm);
        max_x = max_x.max(r.pose.x_mm);
        assert_eq!(r.kill, None);
    }
    assert_eq!(life.outcome().steps_lived, sim.settings.ga.life_steps);
    let diameter = max_x - min_x;
    assert!((120.0..200.0).contains(&diameter), "it drove a circle: {diameter} mm across");
}

#[test]
fn fitness_is_normalised_by_the_maximum_life() {
    let sim = sim_in(empty_arena(2000.0), |_| {});
    let mut rng = stream(7, &[Stream::Test as u64]);
    let mut life = Life::new(&sim, &constant_genome(-1.0, -1.0), pose(1000.0, 1000.0, 0.0));
    let mut step = 0;
    while !life.finished() {
        step += 1;
        life.step_with(&mut rng, |_, _| if step <= 5 { Action::Forward } else { Action::TurnLeft });
    }
    let o = life.outcome();
    // 5 steps scoring 1, then turning on the spot: killed once 10 steps were all turns in one cell.
    assert_eq!(o.steps_lived, 15);
    assert_eq!(o.kill, Some(KillCause::Spinning));
    let expected = 5.0 / sim.settings.ga.life_steps as f64;
    assert!((o.fitness - expected).abs() < 1e-12, "{} vs {expected}", o.fitness);

    // A whole life of straight driving scores exactly 1.
    let big = sim_in(empty_arena(9000.0), |_| {});
    let o = big.live(&constant_genome(-1.0, -1.0), pose(500.0, 4500.0, 0.0), &mut rng, |_| {});
    assert_eq!(o.fitness, 1.0);
}

#[test]
fn the_printed_speed_difference_rewards_spinning() {
    // The reading matters: with |vL + vR| a spin scores 1 per step and forward 0.
    let sim = sim_in(empty_arena(2000.0), |s| {
        s.khepera_mut().unwrap().fitness.speed_difference = neurogen::spec::SpeedDifference::PrintedSum;
        s.khepera_mut().unwrap().kill.enabled = false;
    });
    assert_eq!(sim.speed_score(Action::TurnLeft), 1.0);
    assert_eq!(sim.speed_score(Action::Forward), 0.0);
}

#[test]
fn blocked_moves_keep_the_pose() {
    let sim = sim_in(empty_arena(1000.0), |_| {});
    let mut rng = stream(8, &[Stream::Test as u64]);
    let start = pose(1000.0 - sim.settings.khepera().unwrap().robot.radius_mm - 2.0, 500.0, 0.0);
    let mut life = Life::new(&sim, &constant_genome(-1.0, -1.0), start);
    let r = life.step(&mut rng);
    assert!(r.blocked);
    assert_eq!(r.pose, start);
    assert_eq!(life.outcome().collisions, 1);
}

#[test]
fn random_start_poses_are_collision_free() {
    let sim = sim_in(neurogen::spec::EnvironmentSpec::load("env3").unwrap(), |_| {});
    let mut rng = stream(9, &[Stream::Test as u64]);
    for _ in 0..500 {
        let p = sim.random_pose(&mut rng).unwrap();
        assert!(sim.world.is_free(&p.position(), sim.settings.khepera().unwrap().robot.radius_mm, 0.0));
    }
}

#[test]
fn a_turn_and_go_manoeuvre_in_one_cell_is_killed_only_under_the_always_rule() {
    use neurogen::spec::OneCellRule;
    // Seven turns then three steps forward (24 mm), all inside one 27.5 mm cell.
    let script = |step: usize| {
        if step <= 7 { Action::TurnLeft } else { Action::Forward }
    };
    let cell = 27.5f32;
    let start = pose(cell * 41.0 - 2.0, cell * 41.0 - 2.0, 90.0);
    for (rule, expected) in [(OneCellRule::Pure, None), (OneCellRule::Always, Some(KillCause::Spinning))] {
        let sim = sim_in(empty_arena(3000.0), |s| s.khepera_mut().unwrap().kill.one_cell = rule);
        let mut rng = stream(10, &[Stream::Test as u64]);
        let mut life = Life::new(&sim, &constant_genome(-1.0, -1.0), start);
        let mut last = None;
        for step in 1..=10 {
            let r = life.step_with(&mut rng, |_, _| script(step));
            assert!(
                (r.pose.x_mm / cell).floor() == 40.0 && (r.pose.y_mm / cell).floor() == 40.0,
                "{:?}",
                r.pose
            );
            last = r.kill;
        }
        assert_eq!(last, expected, "{rule:?}");
    }
}

/// Evaluation's unobserved loop (`run_to_end`: compiled apart for plain lives, and for this CPU's
/// instruction set where it has one) lives exactly the life that stepping with records lives:
/// the same outcome to the bit, for random nets, with and without the modular mode's stages.
#[test]
fn unobserved_lives_are_the_observed_lives_to_the_bit() {
    use neurogen::spec::{EnvironmentSource, Mode, Settings};
    for (env, mode) in
        [("env2", Mode::ObstacleAvoidance), ("env3", Mode::ObstacleAvoidance), ("env1", Mode::Modular)]
    {
        let mut s = Settings::defaults().unwrap();
        s.khepera_mut().unwrap().environment = EnvironmentSource::Named(env.into());
        s.khepera_mut().unwrap().mode = mode;
        let sim = neurogen::sim::Sim::from_settings(s).unwrap();
        let genomes = neurogen::ga::initial_population(7, &sim.settings.ga, neurogen::brain::GENOME_LEN);
        let mut differing_lives = 0;
        for (i, genome) in genomes.iter().chain([&crate::common::avoider()]).enumerate() {
            let mut rng = stream(11, &[Stream::Test as u64, i as u64]);
            let start = sim.random_pose(&mut rng).unwrap();
            let (mut observed_rng, mut unobserved_rng) = (rng.clone(), rng);
            let observed = sim.live(genome, start, &mut observed_rng, |_| {});
            let mut life = Life::new(&sim, genome, start);
            life.run_to_end(&mut unobserved_rng);
            let unobserved = life.outcome();
            assert_eq!(observed.fitness.to_bits(), unobserved.fitness.to_bits(), "{env}, net {i}");
            assert_eq!(observed, unobserved, "{env}, net {i}");
            differing_lives += usize::from(observed.steps_lived != sim.settings.ga.life_steps);
        }
        // The nets are random: some die early, so the kill check's paths are compared too.
        assert!(differing_lives > 0, "{env}: every life ran its whole length");
    }
}
