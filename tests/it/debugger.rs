//! The debugger's views, decoded from the recordings and checked against the run's own files: the
//! controller graph of a replay, a whole generation in one recording, the genome over a run; and
//! `neurogen test`'s tables.

use std::path::Path;

use crate::common::rrd::{Rrd, keep_for_ci, tensor_f32};
use crate::common::{neurogen, run_ok, temp_dir};

/// A short evolution into `dir/run`, recorded to `dir/evolve.rrd`.
fn evolve(dir: &Path, generations: &str) {
    run_ok(
        neurogen()
            .args([
                "evolve",
                "--env",
                "env2",
                "--seed",
                "8",
                "--population",
                "100",
                "--generations",
                generations,
            ])
            .arg("--out")
            .arg(dir.join("run"))
            .arg("--save")
            .arg(dir.join("evolve.rrd")),
    );
}

/// The rows of `population.csv` of `generation`: (rank, fitness, kill cause, genes).
fn population(dir: &Path, generation: usize) -> Vec<(usize, f64, String, Vec<f32>)> {
    let text = std::fs::read_to_string(dir.join("run/population.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[0].parse::<usize>().unwrap() == generation)
        .map(|f| {
            (
                f[1].parse().unwrap(),
                f[3].parse().unwrap(),
                f[5].to_string(),
                f[10..].iter().map(|g| g.parse().unwrap()).collect(),
            )
        })
        .collect()
}

#[test]
fn a_replay_draws_its_controller_as_a_graph_with_each_steps_values() {
    let dir = temp_dir("debugger-graph");
    let genome = dir.join("avoider.json");
    std::fs::write(&genome, neurogen::brain::AVOIDER_GENOME).unwrap();
    let rrd_path = dir.join("replay.rrd");
    run_ok(
        neurogen()
            .args(["replay", "--genome"])
            .arg(&genome)
            .args(["--env", "env2", "--seed", "4", "--steps", "400", "--save"])
            .arg(&rrd_path),
    );
    keep_for_ci(&rrd_path, "replay-graph");
    let rrd = Rrd::read(&rrd_path);
    let entity = "/replay/controller";
    let nodes: Vec<String> = rrd
        .static_values::<rerun::components::GraphNode>(
            entity,
            rerun::GraphNodes::descriptor_node_ids().component,
        )
        .iter()
        .map(|n| n.0.to_string())
        .collect();
    // 8 inputs; per output its unit, its bias and its 8 weights; the action.
    assert_eq!(nodes.len(), 8 + 2 * (1 + 1 + 8) + 1, "{nodes:?}");
    let edges = rrd.static_values::<rerun::components::GraphEdge>(
        entity,
        rerun::GraphEdges::descriptor_edges().component,
    );
    assert_eq!(
        edges.len(),
        2 * (1 + 2 * 8) + 2,
        "a bias edge and two per weight into each output, two to the action"
    );

    // Per step (where the drawing changes), the inputs' activations and the chosen action; at
    // any step the latest row is the step's, and it agrees with the robot's own label there.
    let labels =
        rrd.rows::<rerun::components::Text>(entity, "step", rerun::GraphNodes::descriptor_labels().component);
    assert!(labels.len() > 5, "rows where the drawing changes: {}", labels.len());
    assert!(labels.iter().all(|(_, row)| row.len() == nodes.len()), "a label for every node in each row");
    let actions = rrd.rows::<rerun::components::Text>(
        "/replay/label",
        "step",
        rerun::Points2D::descriptor_labels().component,
    );
    let action_of =
        |step: i64| actions.iter().find(|(t, _)| *t == step).map(|(_, v)| v[0].0.to_string()).unwrap();
    let mut checked = 0;
    for (step, row) in &labels {
        let said = action_of(*step);
        if !said.starts_with("killed: ") {
            assert_eq!(row.last().unwrap().0.to_string(), said, "the action node at step {step}");
            checked += 1;
        }
    }
    assert!(checked + 1 >= labels.len(), "every step's action but a kill's: {checked} of {}", labels.len());
    // The label hangs beneath the body, over neither it nor its cones: its anchor is past the
    // cones' reach each step.
    let anchors = rrd.rows::<rerun::components::Position2D>(
        "/replay/label",
        "step",
        rerun::Points2D::descriptor_positions().component,
    );
    let bodies = rrd.rows::<rerun::components::Position2D>(
        "/replay/robot",
        "step",
        rerun::Ellipses2D::descriptor_centers().component,
    );
    assert_eq!(anchors.len(), bodies.len(), "a label for every pose");
    let robot = neurogen::spec::Settings::defaults().unwrap().khepera().unwrap().robot.clone();
    let reach_mm = robot.radius_mm + robot.sensor_range_mm;
    for ((t, a), (_, b)) in anchors.iter().zip(&bodies) {
        let (a, b) = (a[0].0, b[0].0);
        let gap = ((a.x() - b.x()).powi(2) + (a.y() - b.y()).powi(2)).sqrt();
        assert!(gap > reach_mm, "step {t}: the label's anchor is {gap:.1} mm from the centre");
    }
    let sensing: Vec<&(i64, Vec<rerun::components::Text>)> =
        labels.iter().filter(|(_, row)| row[..8].iter().any(|l| !l.0.ends_with(" 0.00"))).collect();
    assert!(!sensing.is_empty(), "some step senses an obstacle: the inputs show it");
    // The inputs as bars on a fixed 0…1 scale (full height 100): each bar is its input's reading.
    let inputs = rrd.rows::<rerun::components::HalfSize2D>(
        "/bars/replay/inputs",
        "step",
        rerun::Boxes2D::descriptor_half_sizes().component,
    );
    assert_eq!(inputs.len(), actions.len(), "the bars at every step");
    for (_, bars) in &inputs {
        assert_eq!(bars.len(), 8);
        assert!(bars.iter().all(|b| b.0.y() > 0.0 && b.0.y() <= 50.0), "within the scale: {bars:?}");
    }
    let (step, row) = sensing[0];
    let bars = &inputs.iter().find(|(t, _)| t == step).unwrap().1;
    for (i, bar) in bars.iter().enumerate() {
        let value = (2.0 * bar.0.y() / 100.0).max(0.0);
        let shown = row[i].0.to_string();
        let read: f32 = shown.rsplit(' ').next().unwrap().parse().unwrap();
        assert!((read - value).abs() <= 0.012, "input {i} at step {step}: {shown} against a bar of {value}");
    }
    let names: Vec<String> = rrd
        .static_values::<rerun::components::Text>(
            "/bars/replay/inputs/frame",
            rerun::Points2D::descriptor_labels().component,
        )
        .iter()
        .map(|t| t.0.to_string())
        .collect();
    for i in 0..8 {
        assert!(names.contains(&format!("S{i}")), "the bars are named S0…S7: {names:?}");
    }
}

#[test]
fn a_whole_generation_relives_each_individual_with_its_rank_and_kill() {
    let dir = temp_dir("debugger-generation");
    evolve(&dir, "6");
    let rrd_path = dir.join("generation.rrd");
    let stderr = {
        let o = neurogen()
            .args(["replay", "--run"])
            .arg(dir.join("run"))
            .args(["--generation", "3", "--all", "--save"])
            .arg(&rrd_path)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    assert!(stderr.contains("100 individuals"), "{stderr}");
    keep_for_ci(&rrd_path, "generation-all");
    let rrd = Rrd::read(&rrd_path);
    let paths = rrd.entity_paths();
    let rows = population(&dir, 3);
    assert_eq!(rows.len(), 100);
    let mut kills = 0;
    for (rank, fitness, kill, _) in &rows {
        let base = format!("/generation_003/rank_{rank:03}");
        assert!(paths.contains(&format!("{base}/robot")), "{base}");
        // Its own life: the cumulative fitness ends at the fitness it had in evolution.
        let cumulative = rrd.scalars(&format!("{base}/fitness/cumulative"), "step");
        assert_eq!(cumulative.last().unwrap().1, *fitness, "{base}");
        let mark = rrd.rows::<rerun::components::Position2D>(
            &format!("{base}/killed"),
            "step",
            rerun::Points2D::descriptor_positions().component,
        );
        // A hundred labels would hide the arena: a kill is a mark (its cause is in the events).
        assert!(!paths.contains(&format!("{base}/label")), "{base} is unlabelled");
        // Trails in the world view; the whole path a tab away, out of the life's subtree.
        assert!(paths.contains(&format!("{base}/robot/trail")), "{base}: a trail");
        assert!(!paths.contains(&format!("{base}/robot/path")), "{base}: no whole path in the world view");
        assert!(paths.contains(&format!("/whole_paths{base}")), "{base}: its whole path on demand");
        if kill.is_empty() {
            assert!(mark.is_empty(), "{base} was not killed");
        } else {
            assert_eq!(mark.len(), 1, "{base}: one kill mark");
            kills += 1;
        }
    }
    assert!(kills > 0, "a generation-3 population has killed individuals");
    // Each robot in its rank's colour: the best and the worst differ.
    let colour = |rank: usize| {
        rrd.static_values::<rerun::components::Color>(
            &format!("/generation_003/rank_{rank:03}/robot"),
            rerun::Ellipses2D::descriptor_colors().component,
        )
    };
    assert_ne!(colour(0), colour(99));

    // --ranks picks a few, and a generation the run does not have is bad input.
    let few = dir.join("few.rrd");
    run_ok(
        neurogen()
            .args(["replay", "--run"])
            .arg(dir.join("run"))
            .args(["--ranks", "2..4", "--save"])
            .arg(&few),
    );
    let few_paths: Vec<String> =
        Rrd::read(&few).entity_paths().into_iter().filter(|p| p.ends_with("/robot")).collect();
    assert_eq!(
        few_paths,
        [
            "/generation_006/rank_002/robot",
            "/generation_006/rank_003/robot",
            "/generation_006/rank_004/robot"
        ]
    );
    let o = neurogen()
        .args(["replay", "--run"])
        .arg(dir.join("run"))
        .args(["--generation", "9", "--all"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn an_evolution_recording_shows_the_genome_over_the_generations() {
    let dir = temp_dir("debugger-genome");
    evolve(&dir, "10");
    let rrd = Rrd::read(&dir.join("evolve.rrd"));
    for what in ["best", "mean", "spread"] {
        let heatmap = rrd.static_values::<rerun::components::TensorData>(
            &format!("/genome/heatmap/{what}"),
            rerun::Tensor::descriptor_data().component,
        );
        assert_eq!(heatmap.len(), 1, "{what}");
        assert_eq!(heatmap[0].0.shape(), [18, 11], "{what}: gene by generation");
    }
    // The best's genes in the heatmap are population.csv's rank 0, generation by generation.
    let best = &rrd.static_values::<rerun::components::TensorData>(
        "/genome/heatmap/best",
        rerun::Tensor::descriptor_data().component,
    )[0];
    let cells = tensor_f32(best);
    for g in [0, 5, 10] {
        let genes = &population(&dir, g)[0].3;
        for (i, gene) in genes.iter().enumerate() {
            assert_eq!(cells[i * 11 + g], *gene, "gene {i} at generation {g}");
        }
    }
    // The diversity series: one value a generation, the rms distance between two genomes.
    let diversity = rrd.series("/genome/summary", "generation", 0);
    assert_eq!(diversity.len(), 11);
    for (g, value) in [&diversity[0], &diversity[10]] {
        let genomes: Vec<Vec<f64>> = population(&dir, *g as usize)
            .into_iter()
            .map(|r| r.3.into_iter().map(f64::from).collect())
            .collect();
        let (mut sum, mut pairs) = (0.0, 0.0);
        for a in &genomes {
            for b in &genomes {
                sum += a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>();
                pairs += 1.0;
            }
        }
        let n = genomes.len() as f64;
        let rms = (sum / (pairs - n)).sqrt();
        assert!((value - rms).abs() < 1e-3 * rms.max(1.0), "generation {g}: {value} against {rms}");
    }
    // The first generation's genes are hundredths of a percent (Table 1), so close together;
    // mutation spreads them.
    assert!(diversity[0].1 < 0.05 && diversity[10].1 > diversity[0].1, "{diversity:?}");
}

/// `(genome, environment, life) -> (start_x, start_y, fitness)` from a `lives.csv`.
fn lives(dir: &Path) -> Vec<(String, String, usize, f64, f64, f64)> {
    let text = std::fs::read_to_string(dir.join("lives.csv")).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("genome,environment,life,start_x_mm,start_y_mm"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].into(),
                f[1].into(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
                f[4].parse().unwrap(),
                f[6].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn neurogen_test_compares_genomes_from_the_same_poses_deterministically() {
    let dir = temp_dir("debugger-test");
    let genome = dir.join("avoider.json");
    std::fs::write(&genome, neurogen::brain::AVOIDER_GENOME).unwrap();
    let spinner = dir.join("spinner.json");
    std::fs::write(&spinner, format!("{{\"genes\": [{}]}}", ["0.5"; 18].join(", "))).unwrap();
    let test = |seed: &str, out: &str, threads: &str| {
        run_ok(
            neurogen()
                .args(["test", "--genome"])
                .arg(&genome)
                .arg("--genome")
                .arg(&spinner)
                .args(["--env", "env2,env3", "--lives", "12", "--seed", seed, "--threads", threads, "--out"])
                .arg(dir.join(out)),
        )
    };
    let printed = test("3", "a", "2");
    test("3", "b", "1");
    test("4", "c", "2");
    for f in ["test.csv", "test.md", "lives.csv"] {
        assert_eq!(
            std::fs::read(dir.join("a").join(f)).unwrap(),
            std::fs::read(dir.join("b").join(f)).unwrap(),
            "{f}: the same seed gives the same table, whatever the threads"
        );
    }
    let (a, c) = (lives(&dir.join("a")), lives(&dir.join("c")));
    assert_eq!(a.len(), 2 * 2 * 12);
    // The same poses for both genomes; other poses for another seed.
    for l in a.iter().filter(|l| l.0 == "avoider") {
        let twin = a.iter().find(|m| m.0 == "spinner" && m.1 == l.1 && m.2 == l.2).unwrap();
        assert_eq!((l.3, l.4), (twin.3, twin.4), "life {} in {}", l.2, l.1);
    }
    assert!(a.iter().zip(&c).all(|(x, y)| (x.3, x.4) != (y.3, y.4)), "seed 4 starts elsewhere");

    // test.csv read back: each row's mean is the mean of its lives, and the spinner is killed.
    let text = std::fs::read_to_string(dir.join("a/test.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(String::from).collect()).collect();
    assert_eq!(rows.len(), 4, "two genomes by two environments");
    for row in &rows {
        let mine: Vec<f64> = a
            .iter()
            .filter(|l| l.0 == row[col("genome")] && l.1 == row[col("environment")])
            .map(|l| l.5)
            .collect();
        let mean: f64 = row[col("fitness_mean")].parse().unwrap();
        assert!((mean - mine.iter().sum::<f64>() / mine.len() as f64).abs() < 1e-12, "{row:?}");
        assert_eq!(row[col("lives")], "12");
        if row[col("genome")] == "spinner" {
            assert_eq!(row[col("killed_spinning")], "12", "every spinner life ends spinning: {row:?}");
        }
    }
    assert!(
        printed.contains("avoider") && printed.contains("spinner") && printed.contains("env3"),
        "{printed}"
    );

    // Bad input: exit 2, and nothing written.
    for bad in [
        vec!["test", "--lives", "0", "--genome"],
        vec!["test", "--env", "env9", "--genome"],
        vec!["test", "--worst", "2", "--genome"],
    ] {
        let out = dir.join("bad");
        let o = neurogen().args(&bad).arg(&genome).arg("--out").arg(&out).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(!out.exists(), "{bad:?} wrote nothing");
    }

    // The worst lives recorded: each genome's 2 worst in each environment.
    let rrd_path = dir.join("worst.rrd");
    run_ok(
        neurogen()
            .args(["test", "--genome"])
            .arg(&genome)
            .args(["--env", "env2,env3", "--lives", "12", "--seed", "3", "--worst", "2", "--out"])
            .arg(dir.join("d"))
            .arg("--save")
            .arg(&rrd_path),
    );
    let robots: Vec<String> =
        Rrd::read(&rrd_path).entity_paths().into_iter().filter(|p| p.ends_with("/robot")).collect();
    let mut worst: Vec<&(String, String, usize, f64, f64, f64)> =
        a.iter().filter(|l| l.0 == "avoider" && l.1 == "env2").collect();
    worst.sort_by(|x, y| x.5.total_cmp(&y.5).then(x.2.cmp(&y.2)));
    assert_eq!(robots.len(), 4, "{robots:?}");
    assert!(robots.contains(&format!("/env2/lives/avoider/life_{:03}/robot", worst[0].2)), "{robots:?}");
}

/// Without `--env`, each genome lives in its own environment: a run evolved in env1 and one in
/// env3 are each tested, labelled and drawn in theirs (not both in the first one's).
#[test]
fn neurogen_test_without_env_tests_each_genome_in_its_own_environment() {
    let dir = temp_dir("debugger-test-own-env");
    for env in ["env1", "env3"] {
        run_ok(
            neurogen()
                .args(["evolve", "--env", env, "--generations", "1", "--population", "6", "--no-recording"])
                .arg("--out")
                .arg(dir.join(env)),
        );
    }
    let rrd_path = dir.join("own.rrd");
    run_ok(
        neurogen()
            .args(["test", "--run"])
            .arg(dir.join("env1"))
            .arg("--run")
            .arg(dir.join("env3"))
            .args(["--lives", "3", "--out"])
            .arg(dir.join("t"))
            .arg("--save")
            .arg(&rrd_path),
    );
    keep_for_ci(&rrd_path, "test-own-environments");
    let text = std::fs::read_to_string(dir.join("t/test.csv")).unwrap();
    let rows: Vec<(String, String)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].to_string(), f[1].to_string())
        })
        .collect();
    assert_eq!(rows, [("env1".to_string(), "env1".to_string()), ("env3".to_string(), "env3".to_string())]);
    let paths = Rrd::read(&rrd_path).entity_paths();
    for env in ["env1", "env3"] {
        assert!(paths.iter().any(|p| p.starts_with(&format!("/{env}/world"))), "{env}'s world: {paths:?}");
        assert!(
            paths.iter().any(|p| p.starts_with(&format!("/{env}/lives/{env}/life_000"))),
            "{env}'s genome drawn in {env}: {paths:?}"
        );
    }
}
