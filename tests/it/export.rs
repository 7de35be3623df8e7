//! `neurogen export`: the C a robot runs is the simulator's net, step for step. Each controller
//! kind is exported, compiled warning-free by the system's C compiler, and fed the inputs of
//! relived lives (10 in each of env1, env2, env3); it must choose the simulator's action at every
//! step, with the same sums and wheel speeds.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use crate::common::{neurogen, refused, run_ok, temp_dir};
use neurogen::brain::Genome;
use neurogen::task::Episode;

/// A harness that reads lines (`r`: a new life; `s` and 8 inputs: a step) and prints each step's
/// action, sums and wheels as exact hex floats.
const HARNESS: &str = r#"
#include <stdio.h>
#include "neurogen_controller.h"
int main(void) {
    struct neurogen_state state;
    char tag[8];
    neurogen_reset(&state);
    while (scanf("%7s", tag) == 1) {
        float in[NEUROGEN_INPUTS];
        int i;
        struct neurogen_output out;
        if (tag[0] == 'r') { neurogen_reset(&state); continue; }
        for (i = 0; i < NEUROGEN_INPUTS; i++) {
            if (scanf("%a", &in[i]) != 1) return 2;
        }
        out = neurogen_step(&state, in);
        printf("%d %a %a %a %a\n", (int)out.action, out.net[0], out.net[1], out.left_mm_per_s, out.right_mm_per_s);
    }
    return 0;
}
"#;

fn compile(dir: &Path) -> std::path::PathBuf {
    compile_with(dir, HARNESS)
}

/// `harness` compiled with the exported C in `dir`, warnings as errors.
fn compile_with(dir: &Path, harness: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("harness.c"), harness).unwrap();
    let exe = dir.join("harness");
    let o = Command::new("cc")
        .args(["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2", "-ffp-contract=off", "-o"])
        .arg(&exe)
        .arg(dir.join("harness.c"))
        .arg(dir.join("neurogen_controller.c"))
        .arg(format!("-I{}", dir.display()))
        .arg("-lm")
        .output()
        .expect("the system's C compiler, cc");
    assert!(o.status.success(), "cc: {}", String::from_utf8_lossy(&o.stderr));
    exe
}

/// `len` genes drawn from `-spread..spread` (stream `seed`), written to `genome_path` and exported
/// under `config` into `out`.
fn exported_random_genes(
    genome_path: &Path,
    config: &Path,
    out: &Path,
    len: usize,
    seed: u64,
    spread: f32,
) -> Genome {
    let mut rng = neurogen::rng::stream(seed, &[len as u64]);
    let genes: Vec<f32> = (0..len).map(|_| rand::Rng::random_range(&mut rng, -spread..spread)).collect();
    std::fs::write(genome_path, serde_json::json!({ "genes": genes }).to_string()).unwrap();
    run_ok(
        neurogen()
            .args(["export", "--genome"])
            .arg(genome_path)
            .arg("--config")
            .arg(config)
            .arg("--out")
            .arg(out),
    );
    Genome(genes)
}

fn hex(v: f32) -> String {
    // C99's %a: a hex float that scanf reads back to the same bits.
    if v == 0.0 {
        return if v.is_sign_negative() { "-0x0p+0".into() } else { "0x0p+0".into() };
    }
    let bits = v.to_bits();
    let sign = if bits >> 31 == 1 { "-" } else { "" };
    let exp = ((bits >> 23) & 0xff) as i32;
    let mantissa = bits & 0x7f_ffff;
    if exp == 0 {
        format!("{sign}0x0.{:06x}p-126", mantissa << 1)
    } else {
        format!("{sign}0x1.{:06x}p{:+}", mantissa << 1, exp - 127)
    }
}

fn parse_hex(s: &str) -> f32 {
    let neg = s.starts_with('-');
    let s = s.trim_start_matches('-').trim_start_matches("0x");
    let (mantissa, exp) = s.split_once('p').unwrap();
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let mut value = u64::from_str_radix(int, 16).unwrap() as f64;
    for (k, c) in frac.chars().enumerate() {
        value += f64::from(c.to_digit(16).unwrap()) / 16f64.powi(k as i32 + 1);
    }
    let v = (value * 2f64.powi(exp.parse().unwrap())) as f32;
    if neg { -v } else { v }
}

/// One controller kind: its settings, exported from random genes, against 30 relived lives.
fn the_c_is_the_net(name: &str, settings_text: &str) {
    let dir = temp_dir(&format!("export-{name}"));
    std::fs::write(dir.join("settings.toml.in"), settings_text).unwrap();
    let config = dir.join("settings.toml.in");
    let layer = neurogen::spec::Settings::parse_layer(settings_text, config.as_path()).unwrap();
    let settings = neurogen::spec::Settings::from_layers(&[(config.as_path().into(), layer)]).unwrap();
    let len = settings.genome_len();
    let out = dir.join("c");
    let genome = exported_random_genes(&dir.join("genome.json"), &config, &out, len, 7, 2.0);
    let exe = compile(&out);
    let (mut input, mut expected) = (String::new(), Vec::new());
    for env in ["env1", "env2", "env3"] {
        let mut s = settings.clone();
        neurogen::task::set_environment(
            &mut s,
            neurogen::spec::EnvironmentSource::Named(env.into()),
            "--env",
        )
        .unwrap();
        let task = neurogen::task::build(s).unwrap();
        for life in 0..10 {
            let mut rng = neurogen::ga::trial_rng(1, task.home().key(), life);
            let start = task.start(0, &mut rng).unwrap();
            let Episode::Khepera(t) = task.relive(0, &genome, start, &mut rng) else {
                panic!("a Khepera life")
            };
            input.push_str("r\n");
            for step in &t.steps {
                input.push_str("s ");
                input.push_str(&step.inputs.map(hex).join(" "));
                input.push('\n');
                expected.push(step.decision);
            }
        }
    }
    let steps = dir.join("steps.txt");
    std::fs::write(&steps, &input).unwrap();
    let o = Command::new(&exe).stdin(std::fs::File::open(&steps).unwrap()).output().unwrap();
    assert!(o.status.success());
    let lines: Vec<String> = String::from_utf8_lossy(&o.stdout).lines().map(str::to_owned).collect();
    assert_eq!(lines.len(), expected.len(), "{name}: a line a step");
    let v_max = settings.task.khepera().unwrap().robot.v_max_mm_per_s;
    let mut actions = [0usize; 4];
    for (k, (line, d)) in lines.iter().zip(&expected).enumerate() {
        let f: Vec<&str> = line.split(' ').collect();
        let action: usize = f[0].parse().unwrap();
        assert_eq!(action, d.action.index(), "{name}, step {k}: {line} against {d:?}");
        actions[action] += 1;
        assert_eq!([parse_hex(f[1]), parse_hex(f[2])], d.net, "{name}, step {k}: the sums");
        let wheels = d.wheels.unwrap_or_else(|| {
            let (l, r) = d.action.wheel_factors();
            [l, r]
        });
        assert_eq!(
            [parse_hex(f[3]), parse_hex(f[4])],
            wheels.map(|w| w * v_max),
            "{name}, step {k}: the wheels"
        );
    }
    assert!(
        actions.iter().filter(|n| **n > 0).count() >= 2,
        "{name}: more than one action taken: {actions:?}"
    );
}

#[test]
fn the_papers_perceptron_in_c_chooses_the_simulators_actions() {
    the_c_is_the_net("perceptron", "[sensors]\nused = [0, 1, 2, 3, 4, 5]\n");
}

#[test]
fn a_hidden_step_layer_with_its_context_in_c_chooses_the_simulators_actions() {
    the_c_is_the_net("hidden", "[controller]\nhidden_units = 4\nrecurrent = \"hidden\"\n");
}

#[test]
fn a_tanh_net_driving_the_wheels_in_c_drives_them_as_the_simulator() {
    the_c_is_the_net(
        "wheels",
        "[controller]\nhidden_units = 3\nactivation = \"tanh\"\nrecurrent = \"output\"\nmotors = \"wheels\"\n",
    );
}

#[test]
fn raw_readings_are_scaled_as_the_tables_are() {
    // The raw entry divides each count by 1023 and stops at 1: a count's input is the table's.
    let dir = temp_dir("export-raw");
    run_ok(
        neurogen()
            .args(["export", "--genome"])
            .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/genomes/avoider.json"))
            .arg("--out")
            .arg(&dir),
    );
    let main = r#"
#include <stdio.h>
#include "neurogen_controller.h"
int main(void) {
    struct neurogen_state s;
    unsigned short ir[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    struct neurogen_output out;
    int k;
    neurogen_reset(&s);
    out = neurogen_step_raw(&s, ir);
    printf("%d\n", (int)out.action);
    for (k = 0; k < 3; k++) ir[k] = 1023;
    out = neurogen_step_raw(&s, ir);
    printf("%d %a\n", (int)out.action, out.net[0]);
    for (k = 0; k < 8; k++) ir[k] = 0;
    for (k = 3; k < 6; k++) ir[k] = 2000;
    out = neurogen_step_raw(&s, ir);
    printf("%d %a\n", (int)out.action, out.net[0]);
    return 0;
}
"#;
    std::fs::write(dir.join("harness.c"), main).unwrap();
    let exe = dir.join("raw");
    let o = Command::new("cc")
        .args(["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-ffp-contract=off", "-o"])
        .arg(&exe)
        .arg(dir.join("harness.c"))
        .arg(dir.join("neurogen_controller.c"))
        .arg(format!("-I{}", dir.display()))
        .arg("-lm")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&Command::new(&exe).output().unwrap().stdout).into_owned();
    let lines: Vec<&str> = said.lines().collect();
    // The avoider: forward when clear, right when its left senses, left when its right does.
    assert_eq!(lines[0], "0");
    let left = neurogen::brain::Perceptron::new(
        &Genome(vec![
            2.0, 2.0, 2.0, -2.0, -2.0, -2.0, 0.0, 0.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 0.0, 0.0, -0.5, -0.5,
        ]),
        &[0, 1, 2, 3, 4, 5, 6, 7],
        0.0,
    )
    .decide(&[1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let f: Vec<&str> = lines[1].split(' ').collect();
    assert_eq!(f[0], left.action.index().to_string(), "{said}");
    assert_eq!(parse_hex(f[1]), left.net[0], "{said}");
    assert!(lines[2].starts_with("2 "), "counts past 1023 read as 1: {}", lines[2]);
}

#[test]
fn a_hostile_genome_path_cannot_open_the_c_comment() {
    // A trigraph, a comment's end and start, a newline and a bidi control in the genome's path:
    // the files' comments quote it harmlessly, and the C compiles warning-free.
    let dir = temp_dir("export-hostile-path");
    let folder = dir.join("a*??/\n/ extern int injected; \u{202e}/*x");
    std::fs::create_dir_all(&folder).unwrap();
    let genome = folder.join("g*??.json");
    std::fs::copy(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/genomes/avoider.json"), &genome).unwrap();
    let out = dir.join("c");
    run_ok(neurogen().args(["export", "--genome"]).arg(&genome).arg("--out").arg(&out));
    let c = std::fs::read_to_string(out.join("neurogen_controller.c")).unwrap();
    assert!(c.contains("extern int injected;"), "the path is quoted");
    compile(&out);
    let o = Command::new("cc")
        .args(["-std=c99", "-E", "-P"])
        .arg(out.join("neurogen_controller.c"))
        .output()
        .unwrap();
    assert!(!String::from_utf8_lossy(&o.stdout).contains("injected"), "no code from the path");
}

#[test]
fn what_cannot_be_exported_exactly_is_refused_naming_the_setting() {
    let dir = temp_dir("export-refused");
    let avoider = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/genomes/avoider.json");
    let config = dir.join("learning.toml");
    std::fs::write(&config, "[ga]\nlifetime_learning = true\n").unwrap();
    let err = refused(
        neurogen()
            .args(["export", "--genome", avoider, "--config"])
            .arg(&config)
            .arg("--out")
            .arg(dir.join("out")),
    );
    assert!(err.contains("ga.lifetime_learning") && err.contains("learning.toml"), "{err}");
    // An output folder that is a link to nothing is refused before any work, naming it.
    let dangling = dir.join("dangling");
    std::os::unix::fs::symlink(dir.join("nowhere"), &dangling).unwrap();
    let err = refused(neurogen().args(["export", "--genome", avoider, "--out"]).arg(&dangling));
    assert!(err.contains("--out") && err.contains("a symbolic link to no file or folder"), "{err}");
    let err = refused(neurogen().args(["export", "--out"]).arg(dir.join("out")));
    assert!(err.contains("--genome, --run"), "{err}");
    assert!(!dir.join("out").exists(), "nothing written");
}

/// A harness for a maze policy: lines of `s` and the observation (exact hex floats) print each
/// step's two actions and wheel displacements; `w` and the raw readings (laser mm, bumpers 0/1)
/// print the same from `neurogen_step_raw`.
const MAZE_HARNESS: &str = r#"
#include <stdio.h>
#include "neurogen_controller.h"
static void print(struct neurogen_output out) {
    printf("%a %a %a %a\n", out.actions[0], out.actions[1], out.left_mm, out.right_mm);
}
int main(void) {
    char tag[8];
    while (scanf("%7s", tag) == 1) {
        int i;
        if (tag[0] == 's') {
            float in[NEUROGEN_INPUTS];
            for (i = 0; i < NEUROGEN_INPUTS; i++) {
                if (scanf("%a", &in[i]) != 1) return 2;
            }
            print(neurogen_step(in));
        } else {
            float mm[NEUROGEN_LASERS];
            int bumpers[2];
            for (i = 0; i < NEUROGEN_LASERS; i++) {
                if (scanf("%a", &mm[i]) != 1) return 2;
            }
            if (scanf("%d %d", &bumpers[0], &bumpers[1]) != 2) return 2;
            print(neurogen_step_raw(mm, bumpers));
        }
    }
    return 0;
}
"#;

#[test]
fn the_maze_policy_in_c_drives_the_wheels_as_the_stepper_from_the_robots_readings() {
    let dir = temp_dir("export-maze");
    let mut expected: Vec<[f32; 4]> = Vec::new();
    for map in ["kheperax-standard", "kheperax-pointmaze", "kheperax-snake"] {
        let config = dir.join(format!("{map}.toml"));
        let text = format!("task = \"maze\"\n[maze]\nmap = \"{map}\"\nepisode_steps = 120\n");
        std::fs::write(&config, &text).unwrap();
        let layer = neurogen::spec::Settings::parse_layer(&text, config.as_path()).unwrap();
        let settings = neurogen::spec::Settings::from_layers(&[(config.as_path().into(), layer)]).unwrap();
        let task = neurogen::task::build(settings).unwrap();
        let out = dir.join(map);
        let genome_path = dir.join(format!("{map}.json"));
        let genome = exported_random_genes(&genome_path, &config, &out, task.genome_len(), 11, 1.0);
        // Every map's export is compiled; each feeds its own lives.
        let exe = compile_with(&out, MAZE_HARNESS);
        let mut rng = neurogen::rng::stream(12, &[task.genome_len() as u64]);
        let arena = task.home().arena.clone();
        let (mut lives, mut tries) = (0, 0);
        let mut map_input = String::new();
        let mut map_expected = Vec::new();
        while lives < 10 {
            tries += 1;
            assert!(tries < 10_000, "{map}: free starts");
            let start = neurogen::sim::Pose {
                x_mm: rand::Rng::random_range(&mut rng, 0.0..arena.width_mm),
                y_mm: rand::Rng::random_range(&mut rng, 0.0..arena.height_mm),
                heading_rad: rand::Rng::random_range(&mut rng, -3.1f32..3.1),
            };
            if !task.is_free(0, &start) {
                continue;
            }
            lives += 1;
            let mut draws = neurogen::rng::stream(1, &[0]);
            let Episode::Maze(m) = task.relive(0, &genome, start, &mut draws) else {
                panic!("a maze episode")
            };
            for step in &m.life.steps {
                let observation: Vec<f32> = step.lasers.iter().chain(&step.bumpers).copied().collect();
                map_input.push_str("s ");
                map_input.push_str(&observation.into_iter().map(hex).collect::<Vec<_>>().join(" "));
                map_input.push('\n');
                let d = step.actions.map(|a| a * m.wheel_step_mm);
                map_expected.push([step.actions[0], step.actions[1], d[0], d[1]]);
                // The same step from the robot's own readings: each laser's distance in mm (or
                // past its range when it saw nothing), the bumpers touching or not.
                map_input.push_str("w ");
                for l in &step.lasers {
                    let mm = if *l == m.no_hit { m.laser_range_mm * 2.0 } else { l * m.unit_mm };
                    map_input.push_str(&hex(mm));
                    map_input.push(' ');
                }
                let touching = step.bumpers.map(|b| u8::from(b > 0.0));
                map_input.push_str(&format!("{} {}\n", touching[0], touching[1]));
            }
        }
        let steps = out.join("steps.txt");
        std::fs::write(&steps, &map_input).unwrap();
        let o = Command::new(&exe).stdin(std::fs::File::open(&steps).unwrap()).output().unwrap();
        assert!(o.status.success(), "{map}: the harness ran");
        let lines: Vec<String> = String::from_utf8_lossy(&o.stdout).lines().map(str::to_owned).collect();
        assert_eq!(lines.len(), 2 * map_expected.len(), "{map}: two lines a step");
        for (k, want) in map_expected.iter().enumerate() {
            for (line, entry) in [(&lines[2 * k], "the observation"), (&lines[2 * k + 1], "the raw readings")]
            {
                let got: Vec<f32> = line.split(' ').map(parse_hex).collect();
                if entry == "the raw readings" {
                    // A reading in mm divided by the unit is the stepper's only up to a rounding.
                    for (g, w) in got.iter().zip(want) {
                        assert!(
                            (g - w).abs() <= 1e-4 * (1.0 + w.abs()),
                            "{map} step {k} from {entry}: {line}"
                        );
                    }
                } else {
                    assert_eq!(got, want.to_vec(), "{map} step {k} from {entry}: {line}");
                }
            }
        }
        expected.extend(map_expected);
    }
    // The policies respond to what they sense: their actions vary from step to step.
    let distinct: std::collections::BTreeSet<[i32; 2]> =
        expected.iter().map(|e| [(e[0] * 100.0) as i32, (e[1] * 100.0) as i32]).collect();
    assert!(distinct.len() >= 20, "actions vary: {} distinct", distinct.len());
}

/// A harness for the modular mode: `r` resets; `m`, the 8 inputs, the 8 light readings (exact hex
/// floats) and the floor sensor print the step's action, whether the light follower chose it, and
/// the battery before the step's energy.
const MODULAR_HARNESS: &str = r#"
#include <stdio.h>
#include "neurogen_controller.h"
int main(void) {
    struct neurogen_state state;
    char tag[8];
    neurogen_reset(&state);
    while (scanf("%7s", tag) == 1) {
        float in[NEUROGEN_INPUTS], light[NEUROGEN_INPUTS];
        int i, floor;
        struct neurogen_output out;
        if (tag[0] == 'r') { neurogen_reset(&state); continue; }
        for (i = 0; i < NEUROGEN_INPUTS; i++) {
            if (scanf("%a", &in[i]) != 1) return 2;
        }
        for (i = 0; i < NEUROGEN_INPUTS; i++) {
            if (scanf("%a", &light[i]) != 1) return 2;
        }
        if (scanf("%d", &floor) != 1) return 2;
        out = neurogen_step_modular(&state, in, light, floor);
        printf("%d %d %d\n", (int)out.action, out.followed_light, out.battery_steps_left);
    }
    return 0;
}
"#;

#[test]
fn the_modular_mode_in_c_homes_and_recharges_as_the_simulator() {
    let dir = temp_dir("export-modular");
    let text = "mode = \"modular\"\nenvironment = \"env1\"\n[controller]\nhidden_units = 3\nrecurrent = \"hidden\"\n[kill]\nenabled = false\n";
    let config = dir.join("modular.toml");
    std::fs::write(&config, text).unwrap();
    let layer = neurogen::spec::Settings::parse_layer(text, config.as_path()).unwrap();
    let mut settings = neurogen::spec::Settings::from_layers(&[(config.as_path().into(), layer)]).unwrap();
    neurogen::task::set_environment(
        &mut settings,
        neurogen::spec::EnvironmentSource::Named("env1".into()),
        "--env",
    )
    .unwrap();
    let task = neurogen::task::build(settings.clone()).unwrap();
    // A net evolved for the mode (random ones spin where the lamp is too far to follow).
    let run = dir.join("run");
    run_ok(
        neurogen()
            .args(["evolve", "--generations", "30", "--no-recording", "--config"])
            .arg(&config)
            .arg("--out")
            .arg(&run),
    );
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("best.json")).unwrap()).unwrap();
    let genes: Vec<f32> =
        best["genes"].as_array().unwrap().iter().map(|g| g.as_f64().unwrap() as f32).collect();
    let out = dir.join("c");
    run_ok(neurogen().args(["export", "--run"]).arg(&run).arg("--out").arg(&out));
    let exe = compile_with(&out, MODULAR_HARNESS);
    let genome = Genome(genes);
    let capacity = settings.task.khepera().unwrap().modular.battery_steps;
    let (mut input, mut expected) = (String::new(), Vec::new());
    let mut recharges = 0;
    for life in 0..30 {
        let mut rng = neurogen::ga::trial_rng(1, task.home().key(), life);
        let start = task.start(0, &mut rng).unwrap();
        let Episode::Khepera(t) = task.relive(0, &genome, start, &mut rng) else { panic!("a Khepera life") };
        input.push_str("r\n");
        recharges += t.outcome.charges;
        for (j, step) in t.steps.iter().enumerate() {
            let before = j.checked_sub(1).map(|i| &t.steps[i]);
            let floor = before.map_or(0, |b| u8::from(b.floor > 0.5));
            let _ = writeln!(
                input,
                "m {} {} {floor}",
                step.inputs.map(hex).join(" "),
                step.light.map(hex).join(" ")
            );
            let battery = step.battery.unwrap();
            let left = before.map_or(capacity, |b| b.battery.unwrap().level);
            expected.push((step.decision.action.index(), u8::from(battery.followed_light), left));
        }
    }
    let steps = dir.join("steps.txt");
    std::fs::write(&steps, &input).unwrap();
    let o = Command::new(&exe).stdin(std::fs::File::open(&steps).unwrap()).output().unwrap();
    assert!(o.status.success());
    let lines: Vec<String> = String::from_utf8_lossy(&o.stdout).lines().map(str::to_owned).collect();
    assert_eq!(lines.len(), expected.len(), "a line a step");
    for (k, (line, (action, followed, left))) in lines.iter().zip(&expected).enumerate() {
        assert_eq!(*line, format!("{action} {followed} {left}"), "step {k}");
    }
    let followed = expected.iter().filter(|e| e.1 == 1).count();
    assert!(
        followed > 0 && recharges > 0,
        "the lives home ({followed} steps) and recharge ({recharges} times)"
    );
}
