//! The recordings: decoded with Rerun's own decoder and checked against the run's own outputs and
//! the simulator.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::common::rrd::{Rrd, keep_for_ci};
use crate::common::{neurogen, temp_dir};

fn evolve(out: &Path, rrd: &Path, extra: &[&str]) -> std::process::Output {
    let o = neurogen()
        .args([
            "evolve",
            "--env",
            "env2",
            "--seed",
            "3",
            "--population",
            "40",
            "--generations",
            "12",
            "--out",
        ])
        .arg(out)
        .arg("--save")
        .arg(rrd)
        .args(extra)
        .output()
        .expect("run neurogen");
    assert!(o.status.success(), "evolve failed: {}", String::from_utf8_lossy(&o.stderr));
    o
}

fn csv_column(text: &str, name: &str) -> Vec<f64> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap();
    lines.map(|l| l.split(',').nth(i).unwrap().parse().unwrap()).collect()
}

#[test]
fn an_evolution_recording_holds_the_figure_and_agrees_with_the_run() {
    let dir = temp_dir("recording-evolve");
    let rrd_path = dir.join("env2.rrd");
    evolve(&dir.join("run"), &rrd_path, &["--replay-every", "5"]);
    keep_for_ci(&rrd_path, "evolve-env2");
    let rrd = Rrd::read(&rrd_path);

    let paths = rrd.entity_paths();
    for p in [
        "/world/walls",
        "/world/obstacles/circles",
        "/fitness",
        "/events",
        "/figure/curves",
        "/figure/frame",
        "/before/robot",
        "/before/robot/sensors",
        "/before/robot/trail",
        "/before/robot/path",
        "/bars/before/inputs",
        "/before/net",
        "/before/fitness/cumulative",
        "/before/events",
        "/after/robot",
        "/after/fitness/cumulative",
        "/generation_005/robot",
        "/generation_010/robot",
    ] {
        assert!(paths.contains(p), "missing {p}; have {paths:?}");
    }
    let timelines = rrd.timelines();
    assert!(timelines.contains("generation") && timelines.contains("step"), "{timelines:?}");
    assert!(!rrd.blueprint_chunks.is_empty(), "a blueprint is sent with the recording");
    // The view properties the SDK's builder cannot set (legends, the events' columns) are in the
    // blueprint, each under one of its views.
    let blueprint: BTreeSet<String> =
        rrd.blueprint_chunks.iter().map(|c| c.entity_path().to_string()).collect();
    for property in ["PlotLegend", "TextLogColumns"] {
        let on: Vec<&String> = blueprint.iter().filter(|p| p.ends_with(&format!("/{property}"))).collect();
        assert!(!on.is_empty(), "no {property} in the blueprint: {blueprint:?}");
        for path in on {
            let view = path.trim_end_matches(&format!("/{property}"));
            assert!(view.starts_with("/view/") && blueprint.contains(view), "{path} is on no view");
        }
    }

    // The fitness series: one row per generation, the statistics CSV's values.
    let stats = std::fs::read_to_string(dir.join("run/stats.csv")).unwrap();
    for (i, series) in ["best", "mean", "worst"].into_iter().enumerate() {
        let logged = rrd.series("/fitness", "generation", i);
        let csv = csv_column(&stats, series);
        assert_eq!(logged.len(), csv.len(), "{series}: one row per generation");
        for (g, ((t, v), c)) in logged.iter().zip(&csv).enumerate() {
            assert_eq!(*t, g as i64);
            assert_eq!(v, c, "{series} at generation {g}");
        }
    }

    // The "after" replay: as many steps as the final best lived, ending at its fitness.
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run/best.json")).unwrap()).unwrap();
    let cumulative = rrd.scalars("/after/fitness/cumulative", "step");
    let fitness = best["fitness"].as_f64().unwrap();
    assert!((cumulative.last().unwrap().1 - fitness).abs() < 1e-9, "{:?} vs {fitness}", cumulative.last());
    let steps = rrd.body_centers("/after/robot");
    assert_eq!(steps.len() as i64 - 1, steps.last().unwrap().0, "step 0 (the start) and one row per step");

    // "before" is the best of generation 0: every first-generation net spins and is killed.
    let before = rrd.body_centers("/before/robot");
    let stats_steps = csv_column(&stats, "best_steps");
    assert_eq!(before.len() - 1, stats_steps[0] as usize, "the steps it lived in generation 0");
    let kills = rrd.texts("/before/events", "step");
    assert!(kills.iter().any(|(_, t)| t.contains("killed at step")), "{kills:?}");

    // One row per step lived of the net's two sums; its outputs (1 or 0) and the action they
    // choose as states, logged where each changes, and agreeing at every step.
    let net = rrd.rows::<rerun::components::Scalar>(
        "/after/net",
        "step",
        rerun::Scalars::descriptor_scalars().component,
    );
    assert_eq!(net.len(), steps.len() - 1, "a row per step lived");
    assert!(net.iter().all(|(_, v)| v.len() == 2), "net_1 and net_2 at every step");
    let states = |entity: &str| rrd.states(entity, "step");
    let state_at = |changes: &[(i64, String)], step: i64| -> String {
        changes.iter().rev().find(|(t, _)| *t <= step).map(|(_, s)| s.clone()).unwrap_or_default()
    };
    let (y1, y2, action) =
        (states("/after/outputs/y1"), states("/after/outputs/y2"), states("/after/outputs/action"));
    assert_eq!(action.first().map(|a| a.0), Some(1), "a state from the first step lived");
    assert!(action.windows(2).all(|w| w[0].1 != w[1].1), "a state only where it changes: {action:?}");
    for (step, _) in &net {
        let y = [&y1, &y2].map(|c| state_at(c, *step));
        assert!(y.iter().all(|v| v == "1" || v == "0"), "outputs at step {step}: {y:?}");
        let chosen = neurogen::spec::Action::from_outputs(y[0] == "1", y[1] == "1");
        assert_eq!(state_at(&action, *step), chosen.name(), "the action the outputs choose at step {step}");
    }
    // The heading and the eight cones, in the robot's frame at each step (each cone clipped where
    // it meets an obstacle); their transform puts them on the body, and each has its colour.
    let shapes = rrd.rows::<rerun::components::LineStrip2D>(
        "/after/robot/sensors",
        "step",
        rerun::LineStrips2D::descriptor_strips().component,
    );
    assert!(
        !shapes.is_empty() && shapes.iter().all(|(_, s)| s.len() == 9),
        "the heading and eight cones at every step"
    );
    let colors = rrd.rows::<rerun::components::Color>(
        "/after/robot/sensors",
        "step",
        rerun::LineStrips2D::descriptor_colors().component,
    );
    assert_eq!(colors.len(), steps.len());
    assert!(colors.iter().all(|(_, c)| c.len() == 9), "a colour a shape a step");
    let moved = rrd.rows::<rerun::components::Translation3D>(
        "/after/robot/sensors",
        "step",
        rerun::Transform3D::descriptor_translation().component,
    );
    assert_eq!(moved.len(), steps.len());
    for ((step, at), (body_step, center)) in moved.iter().zip(&steps) {
        assert_eq!(step, body_step);
        assert_eq!([at[0].0.0[0], at[0].0.0[1]], *center, "the cones on the body at step {step}");
    }
}

#[test]
fn a_replay_logs_the_simulators_trajectory_step_by_step() {
    use neurogen::rng::{Stream, stream};
    let dir = temp_dir("recording-replay");
    let genome = dir.join("avoider.json");
    std::fs::write(&genome, neurogen::brain::AVOIDER_GENOME).unwrap();
    let rrd_path = dir.join("replay.rrd");
    let run = |path: &Path| {
        let o = neurogen()
            .args(["replay", "--genome"])
            .arg(&genome)
            .args(["--env", "env3", "--seed", "5", "--steps", "300", "--save"])
            .arg(path)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&rrd_path);
    keep_for_ci(&rrd_path, "replay-env3");
    let rrd = Rrd::read(&rrd_path);

    // The same life in the simulator: defaults, env3, 300 steps, the pose drawn from seed 5.
    let sim = crate::common::sim_in(neurogen::spec::EnvironmentSpec::load("env3").unwrap(), |s| {
        s.ga.life_steps = 300
    });
    let mut rng = stream(5, &[Stream::Replay as u64]);
    let start = sim.random_pose(&mut rng).unwrap();
    let mut trajectory = vec![start];
    let outcome = sim.live(&crate::common::avoider(), start, &mut rng, |r| trajectory.push(r.pose));

    let logged = rrd.body_centers("/replay/robot");
    assert_eq!(logged.len(), outcome.steps_lived + 1, "the start and every step lived");
    for ((step, c), p) in logged.iter().zip(&trajectory) {
        // Model y up, view y down: the recording flips y at the logging boundary.
        assert_eq!(*c, [p.x_mm, 1000.0 - p.y_mm], "step {step}");
    }
    // The same genome, pose and seed give the same recording.
    let again = dir.join("again.rrd");
    run(&again);
    assert_eq!(Rrd::read(&again).body_centers("/replay/robot"), logged);
    assert_eq!(
        Rrd::read(&again).scalars("/replay/fitness/cumulative", "step"),
        rrd.scalars("/replay/fitness/cumulative", "step")
    );
}

#[test]
fn a_replay_from_a_run_folder_relives_the_evaluated_life() {
    let dir = temp_dir("recording-replay-run");
    let out = dir.join("run");
    evolve(&out, &dir.join("evolve.rrd"), &[]);
    let rrd_path = dir.join("g12r0.rrd");
    let o = neurogen()
        .args(["replay", "--run"])
        .arg(&out)
        .args(["--generation", "12", "--rank", "0", "--save"])
        .arg(&rrd_path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rrd = Rrd::read(&rrd_path);
    let stats = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    let best = csv_column(&stats, "best")[12];
    let steps = csv_column(&stats, "best_steps")[12] as usize;
    let cumulative = rrd.scalars("/replay/fitness/cumulative", "step");
    assert_eq!(cumulative.len(), steps + 1);
    assert_eq!(cumulative.last().unwrap().1, best, "the same fitness as in evolution");
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// The viewer stand-in (`neurogen viewer-standin`) on `port`, once it listens.
fn start_standin(port: u16) -> std::process::Child {
    let viewer = neurogen()
        .args(["viewer-standin", "--port", &port.to_string()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < deadline, "the stand-in never listened");
        std::thread::sleep(Duration::from_millis(50));
    }
    viewer
}

#[test]
fn a_viewer_that_disappears_mid_run_costs_nothing() {
    let dir = temp_dir("recording-viewer-gone");
    let port = free_port();
    let mut viewer = start_standin(port);
    let rrd_path = dir.join("streamed.rrd");
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let mut run = neurogen()
        .args([
            "evolve",
            "--env",
            "env2",
            "--seed",
            "4",
            "--generations",
            "300",
            "--replay-every",
            "1",
            "--out",
        ])
        .arg(dir.join("run"))
        .arg("--save")
        .arg(&rrd_path)
        .args(["--connect", &url])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Let the run stream for a while, then take the viewer away.
    std::thread::sleep(Duration::from_millis(700));
    assert!(run.try_wait().unwrap().is_none(), "the run should still be going when the viewer goes");
    viewer.kill().unwrap();
    viewer.wait().unwrap();
    let started = Instant::now();
    let out = run.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    eprintln!("the run finished {:.1} s after the viewer went away", started.elapsed().as_secs_f64());
    keep_for_ci(&rrd_path, "viewer-gone");
    let rrd = Rrd::read(&rrd_path);
    assert_eq!(rrd.series("/fitness", "generation", 0).len(), 301, "every generation in the file");
    assert!(rrd.entity_paths().contains("/after/robot"), "the final replay too");
    let stats = std::fs::read_to_string(dir.join("run/stats.csv")).unwrap();
    assert_eq!(stats.lines().count(), 302);
}

/// `evolve --connect URL --save`, 300 generations (`extra`: `--replay-every 1` makes far more
/// messages than a lagging viewer's queue holds); the run's stderr, or a failure if it has not
/// ended in 60 s.
fn stream_to(url: &str, dir: &Path, extra: &[&str]) -> String {
    let mut run = neurogen()
        .args(["evolve", "--env", "env2", "--seed", "6", "--generations", "300", "--out"])
        .arg(dir.join("run"))
        .args(extra)
        .arg("--save")
        .arg(dir.join("streamed.rrd"))
        .args(["--connect", url])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    while run.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            run.kill().unwrap();
            panic!("the run was held up by the viewer at {url}: still going after 60 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = run.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{stderr}");
    // The file has everything, whatever the viewer missed.
    let rrd = Rrd::read(&dir.join("streamed.rrd"));
    assert_eq!(rrd.series("/fitness", "generation", 0).len(), 301, "every generation in the file");
    assert!(rrd.entity_paths().contains("/after/robot"), "the final replay too");
    stderr
}

#[test]
fn a_viewer_that_takes_nothing_does_not_hold_up_the_run() {
    // It accepts the connection and never reads from it: a frozen viewer.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("rerun+http://{}/proxy", listener.local_addr().unwrap());
    std::thread::spawn(move || {
        let held: Vec<_> = listener.incoming().collect();
        drop(held);
    });
    let stderr = stream_to(&url, &temp_dir("recording-viewer-frozen"), &["--replay-every", "1"]);
    assert!(stderr.contains("did not keep up") && stderr.contains("messages were not sent"), "{stderr}");
    assert!(stderr.contains("stopped taking data"), "{stderr}");
}

#[test]
fn a_viewer_that_was_never_there_does_not_hold_up_the_run() {
    let url = format!("rerun+http://127.0.0.1:{}/proxy", free_port());
    let stderr = stream_to(&url, &temp_dir("recording-viewer-absent"), &[]);
    assert!(stderr.contains("stopped taking data (or was never there)"), "{stderr}");
}

#[test]
fn a_viewer_that_keeps_up_gets_every_message() {
    let port = free_port();
    let mut viewer = start_standin(port);
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let stderr = stream_to(&url, &temp_dir("recording-viewer-live"), &["--replay-every", "50"]);
    viewer.kill().unwrap();
    viewer.wait().unwrap();
    assert!(!stderr.contains("warning"), "no message dropped, no viewer given up on: {stderr}");
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_run_cleanly_with_a_complete_recording() {
    let dir = temp_dir("recording-ctrl-c");
    let rrd_path = dir.join("interrupted.rrd");
    let child = neurogen()
        .args([
            "evolve",
            "--env",
            "env2",
            "--seed",
            "5",
            "--generations",
            "100000",
            "--population",
            "30",
            "--out",
        ])
        .arg(dir.join("run"))
        .arg("--save")
        .arg(&rrd_path)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let status = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted") && stderr.contains("interrupted.rrd"), "{stderr}");
    keep_for_ci(&rrd_path, "interrupted");
    let rrd = Rrd::read(&rrd_path);
    let logged = rrd.series("/fitness", "generation", 0);
    let stats = std::fs::read_to_string(dir.join("run/stats.csv")).unwrap();
    assert!(logged.len() > 1, "some generations ran");
    assert_eq!(
        logged.len() + 1,
        stats.lines().count(),
        "the recording and stats.csv hold the same generations"
    );
    assert!(rrd.entity_paths().contains("/after/robot"), "the best so far is replayed");
}

#[test]
fn a_modular_recording_shows_battery_behaviour_light_and_recharges() {
    let dir = temp_dir("recording-modular");
    let rrd_path = dir.join("modular.rrd");
    let o = neurogen()
        .args(["evolve", "--env", "env1", "--mode", "modular", "--seed", "1", "--generations", "40", "--out"])
        .arg(dir.join("run"))
        .arg("--save")
        .arg(&rrd_path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    keep_for_ci(&rrd_path, "modular-env1");
    let rrd = Rrd::read(&rrd_path);
    let paths = rrd.entity_paths();
    for p in [
        "/world/lamp",
        "/world/charging_area",
        "/after/battery/level",
        "/after/behaviour/task",
        "/bars/after/light",
        "/after/behaviour/floor",
    ] {
        assert!(paths.contains(p), "missing {p}");
    }
    let level = rrd.scalars("/after/battery/level", "step");
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run/best.json")).unwrap()).unwrap();
    assert_eq!(level.len() as f64, rrd.body_centers("/after/robot").len() as f64 - 1.0);
    // Every rise of the battery is a recharge, and each is in the event log.
    let rises = level.windows(2).filter(|w| w[1].1 > w[0].1).count();
    let recharges =
        rrd.texts("/after/events", "step").iter().filter(|(_, t)| t.contains("recharged")).count();
    assert_eq!(rises, recharges);
    assert!(rises >= 1, "the final best of a 40-generation modular run recharges at least once ({best})");
    // The task is a state lane: it homes and it avoids, each from where it changes.
    let task: Vec<String> = rrd.states("/after/behaviour/task", "step").into_iter().map(|(_, t)| t).collect();
    assert!(task.iter().any(|t| t == "homing") && task.iter().any(|t| t == "avoiding"), "{task:?}");
    assert!(task.windows(2).all(|w| w[0] != w[1]), "a state only where it changes: {task:?}");
    // Each recharge is marked on the path from its step on, where the body was then.
    let marks = rrd.rows::<rerun::components::Position2D>(
        "/after/recharges",
        "step",
        rerun::Points2D::descriptor_positions().component,
    );
    assert_eq!(marks.len(), recharges, "a row per recharge");
    let bodies = rrd.body_centers("/after/robot");
    for (k, (step, row)) in marks.iter().enumerate() {
        assert_eq!(row.len(), k + 1, "the marks so far at step {step}");
        let at = bodies.iter().find(|(t, _)| t == step).unwrap().1;
        let mark = row[k].0;
        assert_eq!([mark.x(), mark.y()], at, "recharge {k} is marked where the body was");
    }
}

#[test]
fn a_recording_appears_under_its_name_only_when_whole() {
    let dir = temp_dir("recording-whole");
    let rrd = dir.join("whole.rrd");
    evolve(&dir.join("run"), &rrd, &[]);
    let parts = || -> Vec<_> {
        std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".part"))
            .collect()
    };
    assert!(
        rrd.is_file() && parts().is_empty(),
        "a finished run leaves the .rrd and no .part: {:?}",
        parts()
    );
    Rrd::read(&rrd);

    // A run killed outright leaves only the part, never a footerless file under the final name.
    let killed = dir.join("killed.rrd");
    let mut child = neurogen()
        .args(["evolve", "--env", "env2", "--generations", "100000", "--out"])
        .arg(dir.join("run-killed"))
        .arg("--save")
        .arg(&killed)
        .stderr(Stdio::null())
        .spawn()
        .expect("run neurogen");
    // `killed.rrd.PID.N.part`: this process's own.
    let prefix = format!("killed.rrd.{}.", child.id());
    let deadline = Instant::now() + Duration::from_secs(60);
    let killed_part = loop {
        let found = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.path()).find(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.starts_with(&prefix) && name.ends_with(".part")
        });
        if let Some(part) = found {
            break part;
        }
        assert!(Instant::now() < deadline, "no .part file appeared");
        std::thread::sleep(Duration::from_millis(20));
    };
    std::thread::sleep(Duration::from_millis(300));
    child.kill().expect("kill");
    child.wait().expect("wait");
    assert!(killed_part.is_file(), "the killed run's part is kept");
    assert!(!killed.exists(), "no recording under the final name for a killed run");
}

#[test]
fn a_recording_replaces_the_one_under_its_name() {
    let dir = temp_dir("recording-replaced");
    let rrd = dir.join("old.rrd");
    std::fs::write(&rrd, b"an old recording").unwrap();
    let o = neurogen()
        .args(["evolve", "--env", "env2", "--generations", "2", "--out"])
        .arg(dir.join("run"))
        .arg("--save")
        .arg(&rrd)
        .output()
        .expect("run neurogen");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(Rrd::read(&rrd).entity_paths().contains("/after/robot"), "the new recording, whole");
}

#[test]
fn runs_saving_to_the_same_name_at_once_each_write_their_own_file() {
    let dir = temp_dir("recording-same-name");
    let rrd = dir.join("same.rrd");
    let start = |seed: &str, out: &str| {
        neurogen()
            .args(["evolve", "--env", "env2", "--generations", "20", "--seed", seed, "--out"])
            .arg(dir.join(out))
            .arg("--save")
            .arg(&rrd)
            .stderr(Stdio::piped())
            .spawn()
            .expect("run neurogen")
    };
    let runs = [start("1", "a"), start("2", "b"), start("3", "c")];
    for run in runs {
        let o = run.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    // The last to finish left a whole recording under the name, and no run's part is left over.
    let whole = Rrd::read(&rrd);
    assert!(whole.entity_paths().contains("/after/robot"), "a whole recording");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".part"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn sensor_cones_stop_where_they_meet_a_wall() {
    let dir = temp_dir("recording-cones");
    let rrd_path = dir.join("cones.rrd");
    // Facing the east wall, the body's front 12.5 mm from it.
    let robot = neurogen::spec::Settings::defaults().unwrap().khepera().unwrap().robot.clone();
    let x = 1000.0 - robot.radius_mm - 12.5;
    let o = neurogen()
        .args(["replay", "--genome"])
        .arg(format!("{}/assets/genomes/avoider.json", env!("CARGO_MANIFEST_DIR")))
        .args(["--env", "env2", "--pose", &format!("{x},500,0"), "--steps", "1", "--save"])
        .arg(&rrd_path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rrd = Rrd::read(&rrd_path);
    let rows = rrd.rows::<rerun::components::LineStrip2D>(
        "/replay/robot/sensors",
        "step",
        rerun::LineStrips2D::descriptor_strips().component,
    );
    let (_, strips) = rows.iter().find(|(t, _)| *t == 0).expect("the cones at the start");
    // In the body's frame (x ahead): how far each cone reaches from the body's centre.
    let reach =
        |k: usize| strips[k + 1].0.iter().map(|p| (p.x().powi(2) + p.y().powi(2)).sqrt()).fold(0.0, f32::max);
    let full = robot.radius_mm + robot.sensor_range_mm;
    let front = (0..8)
        .min_by(|a, b| robot.sensor_angles_deg[*a].abs().total_cmp(&robot.sensor_angles_deg[*b].abs()))
        .unwrap();
    let back = (0..8)
        .max_by(|a, b| robot.sensor_angles_deg[*a].abs().total_cmp(&robot.sensor_angles_deg[*b].abs()))
        .unwrap();
    assert!(
        reach(front) < robot.radius_mm + 12.5 / 0.9,
        "the front cone stops at the wall: {} mm",
        reach(front)
    );
    assert!((reach(back) - full).abs() < 1.0, "the back cone sees nothing: {} of {full} mm", reach(back));
    // Static strips would shadow these in the viewer (static data wins over temporal).
    let fixed = rrd.static_values::<rerun::components::LineStrip2D>(
        "/replay/robot/sensors",
        rerun::LineStrips2D::descriptor_strips().component,
    );
    assert!(fixed.is_empty(), "no static cones under the clipped ones: {} strips", fixed.len());
}
