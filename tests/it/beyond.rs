//! Beyond the paper: other controllers and their genome files, seeded populations, moving
//! obstacles, NSGA-II, and `assets/experiments/beyond.toml` as a whole.

use crate::common::{constant_genome, neurogen, sim_in, temp_dir};
use neurogen::rng::{Stream, stream};
use neurogen::sim::{Life, Pose};
use neurogen::spec::{EnvironmentSpec, ObstacleMotion};

fn write(dir: &std::path::Path, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// An arena 1000 mm wide with one cylinder moving back and forth at 50 mm/s along y = 500.
fn moving_arena() -> EnvironmentSpec {
    EnvironmentSpec::parse(
        "name = 'moving'\n[arena]\nwidth_mm = 1000.0\nheight_mm = 1000.0\n\
         [[obstacles]]\nshape = 'circle'\ncenter_mm = [200.0, 500.0]\nradius_mm = 30.0\n\
         motion = { kind = 'segment', to_mm = [800.0, 500.0], speed_mm_per_s = 50.0 }\n",
        "test",
    )
    .unwrap()
}

#[test]
fn a_moving_obstacle_is_where_its_track_puts_it_and_waits_for_the_robot() {
    let env = moving_arena();
    let sim = sim_in(env.clone(), |_| {});
    let motion = ObstacleMotion::Segment { to_mm: [800.0, 500.0], speed_mm_per_s: 50.0 };
    // A robot spinning far from the track: the cylinder moves 5 mm a step, then back from 800.
    let mut rng = stream(1, &[Stream::Test as u64]);
    let mut life =
        Life::new(&sim, &constant_genome(1.0, -1.0), Pose { x_mm: 500.0, y_mm: 150.0, heading_rad: 0.0 });
    for k in 1..=9 {
        let r = life.step(&mut rng);
        assert_eq!(r.movers.len(), 1);
        let expected = motion.position([200.0, 500.0], 5.0 * k as f32);
        assert!(
            (r.movers[0][0] - expected[0]).abs() < 1e-3 && r.movers[0][1] == 500.0,
            "step {k}: {:?}",
            r.movers
        );
        assert!((r.movers[0][0] - (200.0 + 5.0 * k as f32)).abs() < 1e-3, "step {k}");
    }
    // Past the far end it comes back: 600 mm out, then 100 back.
    assert!((motion.position([200.0, 500.0], 700.0)[0] - 700.0).abs() < 1e-3);

    // A robot standing in its way, facing it: the cylinder stops short of the body rather than push
    // into it, and the robot driving forward into it is blocked.
    let mut rng = stream(2, &[Stream::Test as u64]);
    let mut life = Life::new(
        &sim,
        &constant_genome(-1.0, -1.0),
        Pose { x_mm: 330.0, y_mm: 500.0, heading_rad: std::f32::consts::PI },
    );
    let mut blocked = 0;
    let mut last = 0.0f32;
    for _ in 0..40 {
        let r = life.step(&mut rng);
        blocked += usize::from(r.blocked);
        let gap = (r.pose.x_mm - r.movers[0][0]).abs() - 30.0 - 27.5;
        assert!(gap >= -1e-3, "the cylinder never overlaps the robot: gap {gap}");
        last = r.movers[0][0];
        if r.kill.is_some() {
            break;
        }
    }
    assert!(blocked > 0, "driving into the waiting cylinder is a blocked move");
    assert!(last < 330.0 - 57.0, "the cylinder waited in front of the robot: at {last}");
    // The robot senses it: its front sensors read the cylinder when it is close.
    let mut rng = stream(3, &[Stream::Test as u64]);
    let mut life = Life::new(
        &sim,
        &constant_genome(1.0, 1.0),
        Pose { x_mm: 275.0, y_mm: 500.0, heading_rad: std::f32::consts::PI },
    );
    let r = life.step(&mut rng);
    assert!(
        r.inputs[2] > 0.1 || r.inputs[3] > 0.1,
        "the front sensors see the cylinder 17.5 mm away: {:?}",
        r.inputs
    );
}

#[test]
fn a_seeded_population_starts_from_the_files_genome() {
    let dir = temp_dir("beyond-seeded");
    let genome = write(&dir, "avoider.json", neurogen::brain::AVOIDER_GENOME);
    let config = write(
        &dir,
        "seeded.toml",
        &format!("[ga]\nseed_genome = '{}'\nseed_mutation_probability = 0.3\n", genome.display()),
    );
    let o = neurogen()
        .args(["evolve", "--no-recording", "--generations", "0", "--population", "30", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(dir.join("run"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let avoider: Vec<f32> = crate::common::avoider().0;
    let text = std::fs::read_to_string(dir.join("run/population.csv")).unwrap();
    let rows: Vec<(usize, Vec<f32>)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[2].parse().unwrap(), f[10..].iter().map(|g| g.parse().unwrap()).collect())
        })
        .collect();
    assert_eq!(rows.len(), 30);
    let original = rows.iter().find(|(index, _)| *index == 0).unwrap();
    assert_eq!(original.1, avoider, "individual 0 is the file's genome, unchanged");
    let copies: Vec<&Vec<f32>> = rows.iter().filter(|(index, _)| *index != 0).map(|(_, g)| g).collect();
    assert!(copies.iter().all(|g| *g != &avoider), "the others are mutated copies");
    let same_genes =
        copies.iter().map(|g| g.iter().zip(&avoider).filter(|(a, b)| a == b).count()).sum::<usize>();
    let share = same_genes as f64 / (copies.len() * avoider.len()) as f64;
    assert!((0.55..0.85).contains(&share), "about 70 % of the copies' genes are the file's: {share}");
    // The resolved settings hold the genes, so that the run reruns without the file.
    let settings = std::fs::read_to_string(dir.join("run/settings.toml")).unwrap();
    assert!(settings.contains("seed_genome = ["), "{settings}");
}

#[test]
fn genomes_that_do_not_fit_their_controller_are_refused() {
    let dir = temp_dir("beyond-bad");
    let avoider = write(&dir, "avoider.json", neurogen::brain::AVOIDER_GENOME);
    let hidden = write(&dir, "hidden.toml", "[controller]\nhidden_units = 4\nactivation = 'tanh'\n");
    // A hidden-layer run's best genome, to replay under the wrong settings.
    let o = neurogen()
        .args(["evolve", "--no-recording", "--generations", "1", "--population", "10", "--config"])
        .arg(&hidden)
        .arg("--out")
        .arg(dir.join("hidden-run"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("hidden-run/best.json")).unwrap()).unwrap();
    assert_eq!(
        best["genes"].as_array().unwrap().len(),
        4 * 8 + 4 + 2 * 4 + 2,
        "the genome's length follows the net"
    );
    assert_eq!(best["controller"]["hidden_units"], 4, "best.json says which net it is for");
    // Its best.json, relived alone, is relived under its run's settings (the hidden layer).
    let o = neurogen()
        .args(["replay", "--genome"])
        .arg(dir.join("hidden-run/best.json"))
        .arg("--save")
        .arg(dir.join("own-settings.rrd"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Its replay, under the run's own settings, draws the net with its hidden layer.
    let hidden_rrd = dir.join("hidden.rrd");
    let o = neurogen()
        .args(["replay", "--run"])
        .arg(dir.join("hidden-run"))
        .arg("--save")
        .arg(&hidden_rrd)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    crate::common::rrd::keep_for_ci(&hidden_rrd, "replay-hidden-layer");
    let paths = crate::common::rrd::Rrd::read(&hidden_rrd).entity_paths();
    assert!(paths.iter().any(|p| p.ends_with("/controller")), "the controller graph: {paths:?}");
    let recurrent_alone = write(&dir, "recurrent.toml", "[controller]\nrecurrent = 'hidden'\n");
    let learning =
        write(&dir, "learning.toml", "[controller]\nhidden_units = 2\n[ga]\nlifetime_learning = true\n");
    let short_seed = write(&dir, "seed.toml", "[ga]\nseed_genome = [0.1, 0.2]\n");
    let hidden_best = dir.join("hidden-run/best.json");
    let plain = write(&dir, "plain.toml", "environment = \"env2\"\n");
    let cases: Vec<(Vec<std::ffi::OsString>, &str)> = vec![
        (
            vec![
                "replay".into(),
                "--genome".into(),
                avoider.clone().into(),
                "--config".into(),
                hidden.clone().into(),
            ],
            "genes",
        ),
        (
            vec![
                "replay".into(),
                "--genome".into(),
                hidden_best.clone().into(),
                "--config".into(),
                plain.clone().into(),
            ],
            "controller",
        ),
        // In its run's folder the genome is tested under the run's settings; under others', refused.
        (
            vec!["test".into(), "--genome".into(), hidden_best.into(), "--config".into(), plain.into()],
            "controller",
        ),
        (vec!["evolve".into(), "--config".into(), recurrent_alone.into()], "controller.recurrent"),
        (vec!["evolve".into(), "--config".into(), learning.into()], "ga.lifetime_learning"),
        (vec!["evolve".into(), "--config".into(), short_seed.into()], "ga.seed_genome"),
    ];
    for (args, field) in cases {
        let out = dir.join("out");
        let to_out: Vec<std::ffi::OsString> = match args[0].to_str() {
            Some("replay") => vec!["--save".into(), out.join("x.rrd").into()],
            _ => vec!["--out".into(), out.clone().into()],
        };
        let o = neurogen().args(&args).args(&to_out).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(field), "{args:?} names {field}: {stderr}");
        assert!(!out.exists(), "{args:?} wrote nothing");
    }
}

#[test]
fn beyond_toml_runs_every_feature_into_one_report() {
    let dir = temp_dir("beyond-toml");
    let config = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/experiments/beyond.toml");
    let o = neurogen()
        .args(["reproduce", "--config"])
        .arg(&config)
        .args(["--generations", "4", "--population", "24", "--replications", "2", "--out"])
        .arg(dir.join("out"))
        .arg("--recordings")
        .arg(dir.join("recordings"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(dir.join("out/report.md")).unwrap();
    for name in [
        "perceptron-env2",
        "hidden-env2",
        "recurrent-env2",
        "wheels-env2",
        "set2-env1-seeded",
        "moving-env4",
        "nsga2-env2",
    ] {
        assert!(report.contains(&format!("| {name} | 2 |")), "{name} in the report's table");
    }
    assert!(report.contains("start from the best individual of `set1-env1`"), "{report}");
    assert!(report.contains("first front") && dir.join("out/figures/nsga2-env2-d-pareto.png").is_file());
    // The seeded experiment's first generation holds the avoider Set 1 env1 found.
    let best: serde_json::Value = {
        let csv = std::fs::read_to_string(dir.join("out/report.csv")).unwrap();
        let row = csv.lines().find(|l| l.starts_with("set1-env1,")).unwrap().to_string();
        let header: Vec<String> = csv.lines().next().unwrap().split(',').map(String::from).collect();
        let run =
            row.split(',').nth(header.iter().position(|h| h == "best_run").unwrap()).unwrap().to_string();
        serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("out/set1-env1/run_{run}/best.json"))).unwrap(),
        )
        .unwrap()
    };
    let seeded = std::fs::read_to_string(dir.join("out/set2-env1-seeded/run_1/population.csv")).unwrap();
    let genes: Vec<f64> = best["genes"].as_array().unwrap().iter().map(|g| g.as_f64().unwrap()).collect();
    let found = seeded.lines().skip(1).filter(|l| l.starts_with("0,")).any(|l| {
        let row: Vec<f64> = l.split(',').skip(10).map(|g| g.parse::<f32>().unwrap() as f64).collect();
        row.iter().zip(&genes).all(|(a, b)| (*a as f32) == (*b as f32))
    });
    assert!(found, "the seeded population's generation 0 holds set1-env1's best");
    // The moving obstacles are in the recording, where they are each step.
    crate::common::rrd::keep_for_ci(&dir.join("recordings/moving-env4.rrd"), "moving-env4");
    crate::common::rrd::keep_for_ci(&dir.join("recordings/nsga2-env2.rrd"), "nsga2-env2");
    let rrd = crate::common::rrd::Rrd::read(&dir.join("recordings/moving-env4.rrd"));
    assert!(rrd.entity_paths().contains("/after/movers"));
    assert!(rrd.entity_paths().contains("/world/obstacles/tracks"));
    let nsga = crate::common::rrd::Rrd::read(&dir.join("recordings/nsga2-env2.rrd"));
    assert!(nsga.entity_paths().contains("/pareto/run_1/front"), "{:?}", nsga.entity_paths());
}
