//! `neurogen replay --log`: a real robot's run in the debugger. A log written from a simulated
//! life with sensor noise (the readings without the noise, the action the noisy robot took)
//! replays marking exactly the steps where the noise changed the decision, as the simulator's own
//! record says; the same life without noise marks none.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::common::rrd::{Rrd, keep_for_ci};
use crate::common::{neurogen, refused, temp_dir};
use neurogen::brain::{Brain, Controller, Genome, Thought};
use neurogen::task::Episode;

const AVOIDER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/genomes/avoider.json");

/// One life of the avoider under `settings_text`, written as a robot's log: each step's noise-free
/// counts (activation times 1023, exactly), the action taken and the pose; and the steps (from 1)
/// where the net decides otherwise from those readings.
fn logged_life(dir: &Path, settings_text: &str) -> (PathBuf, PathBuf, Vec<i64>, usize) {
    let config = dir.join("settings.toml");
    std::fs::write(&config, settings_text).unwrap();
    let layer = neurogen::spec::Settings::parse_layer(settings_text, config.as_path()).unwrap();
    let settings = neurogen::spec::Settings::from_layers(&[(config.as_path().into(), layer)]).unwrap();
    let genome = Genome(
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(AVOIDER).unwrap()).unwrap()["genes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|g| g.as_f64().unwrap() as f32)
            .collect(),
    );
    let task = neurogen::task::build(settings.clone()).unwrap();
    let mut rng = neurogen::ga::trial_rng(3, task.home().key(), 0);
    let start = task.start(0, &mut rng).unwrap();
    let Episode::Khepera(life) = task.relive(0, &genome, start, &mut rng) else { panic!("a Khepera life") };
    let k = settings.task.khepera().unwrap();
    let mut net = Controller::new(&genome, &k.controller, &k.sensors.used);
    let mut csv = String::from("# a simulated robot: readings without noise, the action it took\n");
    csv.push_str("step,ir0,ir1,ir2,ir3,ir4,ir5,ir6,ir7,action,x_mm,y_mm,heading_deg\n");
    let mut changed = Vec::new();
    for s in &life.steps {
        let counts: Vec<String> = s.sensed.iter().map(|v| format!("{}", f64::from(*v) * 1023.0)).collect();
        let p = s.pose_before;
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{}",
            s.step,
            counts.join(","),
            s.decision.action.name().replace(' ', "_"),
            p.x_mm,
            p.y_mm,
            p.heading_rad.to_degrees()
        );
        let mut clean = s.sensed;
        for (i, v) in clean.iter_mut().enumerate() {
            if !k.sensors.used.contains(&i) {
                *v = 0.0;
            }
        }
        let without_noise = net.think(&clean, clean.iter().any(|v| *v != 0.0), &mut Thought::default());
        if without_noise.action != s.decision.action {
            changed.push(s.step as i64);
        }
    }
    let log = dir.join("run.csv");
    std::fs::write(&log, csv).unwrap();
    (log, config, changed, life.steps.len())
}

fn replay_log(log: &Path, config: &Path, out: &Path) -> String {
    let o = neurogen()
        .args(["replay", "--genome", AVOIDER, "--log"])
        .arg(log)
        .arg("--config")
        .arg(config)
        .arg("--save")
        .arg(out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{stderr}");
    stderr
}

#[test]
fn a_noisy_lifes_log_marks_the_steps_where_noise_changed_the_decision() {
    let dir = temp_dir("robot-log-noisy");
    let noisy = "[sensors]\nnoise = \"gaussian\"\nnoise_amplitude = 0.05\n[kill]\nenabled = false\n";
    let (log, config, changed, steps) = logged_life(&dir, noisy);
    assert!(!changed.is_empty() && changed.len() < steps / 2, "noise changes some decisions: {changed:?}");
    let out = dir.join("log.rrd");
    let said = replay_log(&log, &config, &out);
    assert!(said.contains(&format!("not the net's at {} of {steps} steps", changed.len())), "{said}");
    keep_for_ci(&out, "robot-log");
    let rrd = Rrd::read(&out);
    let marked: Vec<i64> = rrd
        .texts("/replay/events", "step")
        .into_iter()
        .filter(|(_, text)| text.contains("the robot took"))
        .map(|(step, _)| step)
        .collect();
    assert_eq!(marked, changed, "the events mark the steps the simulator's record says noise changed");
    // The robot's action is a lane beside the net's; the marks are on the path.
    let taken = rrd.states("/replay/outputs/taken", "step");
    assert!(taken.len() > 1 && taken[0].0 == 1, "{taken:?}");
    let marks = rrd.rows::<rerun::components::Position2D>(
        "/replay/different",
        "step",
        rerun::Points2D::descriptor_positions().component,
    );
    assert_eq!(marks.len(), changed.len());
    assert_eq!(marks.last().map(|(_, m)| m.len()), Some(changed.len()));
    // The poses logged are the ones drawn: the body follows the robot's track.
    let body = rrd.body_centers("/replay/robot");
    assert_eq!(body.len(), steps + 1);
    // The README's example log is this life's, as the simulator writes it today.
    let steps_of =
        |text: &str| text.lines().filter(|l| !l.starts_with('#')).map(str::to_owned).collect::<Vec<_>>();
    let example =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/logs/noisy-avoider.csv"))
            .unwrap();
    assert_eq!(
        steps_of(&example),
        steps_of(&std::fs::read_to_string(&log).unwrap()),
        "assets/logs/noisy-avoider.csv"
    );
}

#[test]
fn a_noise_free_lifes_log_replays_with_the_robots_action_at_every_step() {
    let dir = temp_dir("robot-log-clean");
    let (log, config, changed, _) = logged_life(&dir, "[kill]\nenabled = false\n");
    assert!(changed.is_empty());
    let said = replay_log(&log, &config, &dir.join("log.rrd"));
    assert!(said.contains("the robot took the net's action at every logged step"), "{said}");
}

#[test]
fn a_log_at_fault_is_refused_naming_its_line_and_column() {
    let dir = temp_dir("robot-log-bad");
    let log = dir.join("bad.csv");
    std::fs::write(&log, "step,ir0,ir1,ir2,ir3,ir4,ir5,ir6,ir7\n1,0,0,0,0,0,0,0,0\n2,0,0,zero,0,0,0,0,0\n")
        .unwrap();
    let out = dir.join("out.rrd");
    let err =
        refused(neurogen().args(["replay", "--genome", AVOIDER, "--log"]).arg(&log).arg("--save").arg(&out));
    assert!(err.contains("bad.csv, line 3") && err.contains("column `ir2` (4)"), "{err}");
    assert!(!out.exists(), "nothing written");
    let maze = dir.join("maze.toml");
    std::fs::write(&maze, "task = \"maze\"\n").unwrap();
    std::fs::write(&log, "step,ir0,ir1,ir2,ir3,ir4,ir5,ir6,ir7\n1,0,0,0,0,0,0,0,0\n").unwrap();
    let genome = dir.join("maze.json");
    std::fs::write(&genome, serde_json::json!({ "genes": vec![0.0; 66] }).to_string()).unwrap();
    let err = refused(
        neurogen()
            .args(["replay", "--log"])
            .arg(&log)
            .arg("--genome")
            .arg(&genome)
            .arg("--config")
            .arg(&maze)
            .arg("--save")
            .arg(&out),
    );
    assert!(err.contains("a Khepera"), "{err}");
}
