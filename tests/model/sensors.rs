//! Sensor readings: the project's default tables everywhere, the real Khepera tables when
//! NEUROGEN_REAL_TABLES names their folder (`.ci/run` points it at the real tables beside the checkout).

use std::path::PathBuf;

use crate::common::{constant_genome, empty_arena, sim_in};
use neurogen::rng::{Stream, stream};
use neurogen::sensors::SamTable;
use neurogen::sim::{Life, Pose};

const REAL: &str = "NEUROGEN_REAL_TABLES";

fn real_dir() -> PathBuf {
    PathBuf::from(
        std::env::var(REAL).expect("set NEUROGEN_REAL_TABLES to the folder of the real .sam tables"),
    )
}

/// The inputs of a robot at `gap_mm` from the east wall of a 1000 mm arena, heading `heading_deg`.
fn reading(sim: &neurogen::sim::Sim, gap_mm: f32, heading_deg: f32) -> [f32; 8] {
    let x = 1000.0 - sim.settings.khepera().unwrap().robot.radius_mm - gap_mm;
    let mut life = Life::new(
        sim,
        &constant_genome(-1.0, -1.0),
        Pose { x_mm: x, y_mm: 500.0, heading_rad: heading_deg.to_radians() },
    );
    life.step(&mut stream(1, &[Stream::Test as u64])).inputs
}

#[test]
fn default_tables_fall_from_saturation_to_zero_past_45_mm() {
    let sim = sim_in(empty_arena(1000.0), |_| {});
    let front = |gap: f32| {
        let r = reading(&sim, gap, 0.0);
        r[2].max(r[3])
    };
    assert!(front(1.0) > 0.95, "close up: {}", front(1.0));
    assert!(front(5.0) > 0.95, "at 5 mm: {}", front(5.0));
    let mut last = 1.0;
    for gap in (1..60).map(|g| g as f32) {
        let v = front(gap);
        assert!(v <= last + 1e-6, "falls monotonically: {v} at {gap} mm after {last}");
        last = v;
    }
    assert!(front(25.0) > 0.05 && front(25.0) < 0.9, "a steep fall in between: {}", front(25.0));
    for gap in [45.0, 50.0, 100.0] {
        assert_eq!(reading(&sim, gap, 0.0), [0.0; 8], "nothing past the range, at {gap} mm");
    }
}

#[test]
fn default_tables_see_with_the_sensor_on_the_side_of_the_wall() {
    let sim = sim_in(empty_arena(1000.0), |_| {});
    // Heading north, the east wall is on the robot's right: sensors 4 and 5.
    let r = reading(&sim, 10.0, 90.0);
    assert!(r[5] > 0.5 && r[0] < 0.05 && r[1] < 0.05, "{r:?}");
    // Heading south, it is on the left: sensors 0 and 1.
    let r = reading(&sim, 10.0, -90.0);
    assert!(r[0] > 0.5 && r[5] < 0.05 && r[4] < 0.05, "{r:?}");
}

#[test]
fn fewer_sensors_freeze_the_rest_at_zero() {
    let sim = sim_in(empty_arena(1000.0), |s| s.khepera_mut().unwrap().sensors.used = vec![0, 1, 4, 5]);
    let r = reading(&sim, 5.0, 0.0);
    assert_eq!((r[2], r[3], r[6], r[7]), (0.0, 0.0, 0.0, 0.0));
    let all = sim_in(empty_arena(1000.0), |_| {});
    assert!(reading(&all, 5.0, 0.0)[2] > 0.9);
}

#[test]
#[ignore = "needs the real Khepera tables: set NEUROGEN_REAL_TABLES to a folder of wall.sam, round.sam, small.sam, light.sam"]
fn facing_a_wall_at_10_mm_reads_the_real_wall_table() {
    let dir = real_dir();
    let wall = SamTable::parse(&std::fs::read_to_string(dir.join("wall.sam")).unwrap(), "wall.sam").unwrap();
    let sim = sim_in(empty_arena(1000.0), |s| {
        s.khepera_mut().unwrap().tables = neurogen::spec::TablesSource::Folder(dir.clone())
    });
    let r = reading(&sim, 10.0, 0.0);
    // 10 mm is bin 2.5 of 5..43 mm in 2 mm steps: the nearest lookup takes bin 3 (11 mm); angle 0
    // is the file's last row once mirrored (index nangles - 1 - 0).
    for (s, read) in r.iter().enumerate() {
        let expected = f32::from(wall.get(3, wall.nangles - 1, s)) / 1023.0;
        assert_eq!(*read, expected, "sensor {s}");
    }
    assert!(r[2] > 0.9 && r[3] > 0.9, "the front sensors see it: {r:?}");
}

#[test]
#[ignore = "needs the real Khepera tables: set NEUROGEN_REAL_TABLES to a folder of wall.sam, round.sam, small.sam, light.sam"]
fn real_tables_give_sensible_readings_on_each_side() {
    let dir = real_dir();
    let sim = sim_in(empty_arena(1000.0), |s| {
        s.khepera_mut().unwrap().tables = neurogen::spec::TablesSource::Folder(dir.clone())
    });
    // The mirrored angle index puts a wall on the right into sensors 4-5, on the left into 0-1.
    let right = reading(&sim, 10.0, 90.0);
    assert!(right[4] + right[5] > 1.0 && right[0] + right[1] < 0.1, "{right:?}");
    let left = reading(&sim, 10.0, -90.0);
    assert!(left[0] + left[1] > 1.0 && left[4] + left[5] < 0.1, "{left:?}");
    // And they fall off like the README of the samples says: saturated near, nothing past 35 mm.
    let front = |gap| {
        let r = reading(&sim, gap, 0.0);
        r[2].max(r[3])
    };
    assert!(front(9.0) > 0.99 && front(39.0) < 0.02, "{} {}", front(9.0), front(39.0));
}

#[test]
#[ignore = "needs the real Khepera tables: set NEUROGEN_REAL_TABLES to a folder of wall.sam, round.sam, small.sam, light.sam"]
fn the_default_tables_model_fits_the_real_ones() {
    let dir = real_dir();
    // The figures of docs/usage.md, "Sensor tables" ("Fit error (RMS of 1023)"), to their printed tenth.
    for (name, documented) in [("wall", 28.1), ("round", 18.9), ("small", 37.9), ("light", 38.1)] {
        let real = SamTable::parse(&std::fs::read_to_string(dir.join(format!("{name}.sam"))).unwrap(), name)
            .unwrap();
        let ours = SamTable::parse(
            neurogen::sensors::BUILTIN_TABLES.iter().find(|(n, _)| *n == name).unwrap().1,
            name,
        )
        .unwrap();
        assert_eq!((ours.nangles, ours.ndistances), (real.nangles, real.ndistances));
        let rms = (ours
            .raw
            .iter()
            .zip(&real.raw)
            .map(|(a, b)| (f64::from(*a) - f64::from(*b)).powi(2))
            .sum::<f64>()
            / real.raw.len() as f64)
            .sqrt();
        eprintln!("{name}: the default table is {rms:.2} of 1023 from the real one");
        assert!(
            rms < documented + 0.05,
            "{name}: the default table is {rms:.2} of 1023 from the real one, not {documented} as docs/usage.md says"
        );
    }
}
