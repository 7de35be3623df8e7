//! Bad input never crashes: each case gets exit code 2, a message naming the file or flag and the
//! field, and nothing in the output folder.

use crate::common::{neurogen, temp_dir};

struct Case {
    what: &'static str,
    /// Files to write into the case's folder first: (name, contents).
    files: &'static [(&'static str, &'static str)],
    /// Arguments; `{dir}` is the case's folder.
    args: &'static [&'static str],
    /// All must appear in the error message.
    expect: &'static [&'static str],
}

/// A case built at run time (the bad tables), or a [`Case`] made owned.
struct OwnedCase {
    what: String,
    files: Vec<(String, String)>,
    args: Vec<String>,
    expect: Vec<String>,
}

const ENV_OK: &str = "name = 'x'\n[arena]\nwidth_mm = 500.0\nheight_mm = 500.0\n";
const SAM_HEADER: &str = "8 2 1 5 2\nTURN 0\n";

fn sam_with(body: &str) -> String {
    format!("{SAM_HEADER}{body}END\n")
}

#[test]
fn every_bad_input_gets_a_clear_error_and_exit_code_2() {
    let good_rows = "1 2 3 4 5 6 7 8\n1 2 3 4 5 6 7 8\n";
    let sams: Vec<(&str, String)> = vec![
        ("sam-header", "8 2 1 5\nTURN 0\n".to_string() + good_rows + "END\n"),
        ("sam-no-turn", format!("8 2 1 5 2\n{good_rows}END\n")),
        ("sam-value", sam_with("1 2 3 4 5 6 7 1024\n1 2 3 4 5 6 7 8\n")),
        ("sam-short-row", sam_with("1 2 3 4 5 6 7\n1 2 3 4 5 6 7 8\n")),
        ("sam-no-end", format!("{SAM_HEADER}{good_rows}")),
        ("sam-nan", sam_with("1 2 3 nan 5 6 7 8\n1 2 3 4 5 6 7 8\n")),
        ("sam-huge", "8 100000 100000 5 2\nTURN 0\n".to_string()),
        ("sam-sensors", "4 2 1 5 2\nTURN 0\n1 2 3 4\n1 2 3 4\nEND\n".to_string()),
    ];
    let mut cases: Vec<OwnedCase> = Vec::new();
    for (name, text) in &sams {
        // Each bad table as the wall table of an otherwise complete set of real-format tables.
        let mut files = vec![("tables/wall.sam".to_string(), text.clone())];
        for other in ["round", "small", "light"] {
            files.push((
                format!("tables/{other}.sam"),
                neurogen::sensors::BUILTIN_TABLES.iter().find(|(n, _)| *n == other).unwrap().1.to_string(),
            ));
        }
        let expect_line = if *name == "sam-sensors" { "expected 8" } else { "line" };
        cases.push(OwnedCase {
            what: format!("table {name}"),
            files,
            args: ["evolve", "--tables", "{dir}/tables", "--generations", "1"].map(String::from).to_vec(),
            expect: vec!["wall.sam".into(), expect_line.into()],
        });
    }
    let fixed: &[Case] = &[
        Case {
            what: "population 0",
            files: &[],
            args: &["evolve", "--population", "0"],
            expect: &["--population", "not 0"],
        },
        Case {
            what: "negative population",
            files: &[],
            args: &["evolve", "--population", "-5"],
            expect: &["--population"],
        },
        // A negative number is named with its flag, not taken for an unknown argument.
        Case {
            what: "negative seed",
            files: &[],
            args: &["evolve", "--seed", "-1"],
            expect: &["--seed", "-1"],
        },
        Case {
            what: "negative threads",
            files: &[],
            args: &["evolve", "--threads", "-2"],
            expect: &["--threads", "-2"],
        },
        Case {
            what: "negative ranks",
            files: &[],
            args: &["replay", "--run", "{dir}", "--ranks", "-1"],
            expect: &["--ranks", "-1"],
        },
        Case {
            what: "a heading of many turns",
            files: &[],
            args: &["replay", "--genome", "{dir}/none.json", "--pose", "100,200,1e30"],
            expect: &["--pose", "-360 to 360"],
        },
        Case {
            what: "pm negative",
            files: &[],
            args: &["evolve", "--pm", "-0.1"],
            expect: &["--pm", "-0.1"],
        },
        Case { what: "pc above 1", files: &[], args: &["evolve", "--pc", "1.5"], expect: &["--pc", "1.5"] },
        Case { what: "pm NaN", files: &[], args: &["evolve", "--pm", "NaN"], expect: &["--pm", "NaN"] },
        Case {
            what: "sensor 9",
            files: &[],
            args: &["evolve", "--sensors", "0,9"],
            expect: &["--sensors", "[0, 9]"],
        },
        Case {
            what: "sensor repeated",
            files: &[],
            args: &["evolve", "--sensors", "1,1"],
            expect: &["--sensors", "[1, 1]"],
        },
        Case {
            what: "life steps 0",
            files: &[],
            args: &["evolve", "--life-steps", "0"],
            expect: &["--life-steps", "not 0"],
        },
        Case {
            what: "unknown env",
            files: &[],
            args: &["evolve", "--env", "env9"],
            expect: &["env9", "env1, env2, env3"],
        },
        Case {
            what: "missing config",
            files: &[],
            args: &["evolve", "--config", "{dir}/nope.toml"],
            expect: &["nope.toml"],
        },
        Case {
            what: "config syntax",
            files: &[("c.toml", "[ga\npopulation = 3")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml"],
        },
        Case {
            what: "config unknown field",
            files: &[("c.toml", "[ga]\npopulaton = 3\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "popul"],
        },
        Case {
            what: "config tau above 1",
            files: &[("c.toml", "[ga]\ntruncation = 1.5\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "ga.truncation"],
        },
        Case {
            what: "config inf radius",
            files: &[("c.toml", "[robot]\nradius_mm = inf\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "robot.radius_mm"],
        },
        Case {
            what: "config elitism",
            files: &[("c.toml", "[ga]\nelitism = 100\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "ga.elitism"],
        },
        Case {
            what: "config wrong type",
            files: &[("c.toml", "seed = 'one'\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "seed"],
        },
        Case {
            what: "config huge population",
            files: &[("c.toml", "[ga]\npopulation = 100000000\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "ga.population"],
        },
        Case {
            what: "config kill window 0",
            files: &[("c.toml", "[kill]\nwindow_steps = 0\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "kill.window_steps"],
        },
        Case {
            what: "config battery 0",
            files: &[("c.toml", "[modular]\nbattery_steps = 0\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "modular.battery_steps"],
        },
        Case {
            what: "map-elites repeated descriptor",
            files: &[(
                "c.toml",
                "[ga]\nalgorithm = 'map_elites'\ndescriptors = ['speed', 'speed']\narchive_cells = [4, 4]\n",
            )],
            args: &["evolve", "--config", "{dir}/c.toml"],
            // Spelt as before [ga.map_elites] (read where it now goes), named as it is now.
            expect: &["c.toml", "ga.map_elites.descriptors", "distinct"],
        },
        Case {
            what: "map-elites cells per descriptor",
            files: &[("c.toml", "[ga]\nalgorithm = 'map_elites'\n[ga.map_elites]\narchive_cells = [16]\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "ga.map_elites.archive_cells", "per descriptor", "[16]"],
        },
        Case {
            what: "map-elites unknown descriptor",
            files: &[("c.toml", "[ga]\ndescriptors = ['final_z']\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "final_z"],
        },
        Case {
            what: "map-elites too many cells",
            files: &[(
                "c.toml",
                "[ga]\nalgorithm = 'map_elites'\nmap_elites = { archive_cells = [10000, 10000] }\n",
            )],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "ga.map_elites.archive_cells", "1000000"],
        },
        Case {
            what: "map-elites setting under the paper's GA",
            files: &[("c.toml", "[ga.map_elites]\ndescriptors = ['speed', 'clearance']\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &[
                "c.toml",
                "ga.map_elites.descriptors",
                "ga.algorithm = \"paper\"",
                "ga.algorithm = \"map_elites\"",
            ],
        },
        Case {
            what: "nsga2 setting under map-elites, spelt as before",
            files: &[("c.toml", "[ga]\nalgorithm = 'map_elites'\nobjectives = ['energy', 'coverage']\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "ga.nsga2.objectives", "NSGA-II", "ga.algorithm = \"nsga2\""],
        },
        Case {
            what: "a setting in both its spellings",
            files: &[(
                "c.toml",
                "[ga]\nalgorithm = 'nsga2'\nobjectives = ['energy', 'coverage']\n[ga.nsga2]\nobjectives = ['navigation', 'coverage']\n",
            )],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "field `ga.objectives`", "ga.nsga2.objectives", "not both"],
        },
        Case {
            // The default objectives (navigation, clearance): a maze robot has no IR readings.
            what: "maze under NSGA-II over an objective it does not tally",
            files: &[("c.toml", "task = 'maze'\n[ga]\nalgorithm = 'nsga2'\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "ga.nsga2.objectives", "task = \"maze\": fitness, navigation, energy"],
        },
        Case {
            what: "maze descriptor it does not keep",
            files: &[(
                "c.toml",
                "task = 'maze'\n[ga]\nalgorithm = 'map_elites'\n[ga.map_elites]\ndescriptors = ['final_x', 'clearance']\n",
            )],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "ga.map_elites.descriptors", "clearance", "no IR readings"],
        },
        Case {
            what: "maze file missing",
            files: &[(
                "c.toml",
                "task = 'maze'\n[ga]\nalgorithm = 'map_elites'\n[maze]\nmap = 'nowhere.toml'\n",
            )],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "maze.map", "nowhere.toml", "kheperax-standard"],
        },
        Case {
            what: "maze wall outside the arena",
            files: &[
                ("c.toml", "task = 'maze'\n[ga]\nalgorithm = 'map_elites'\n[maze]\nmap = 'm.toml'\n"),
                (
                    "m.toml",
                    "name = 'm'\n[arena]\nwidth_mm = 500.0\nheight_mm = 500.0\n[maze]\nunit_mm = 1000.0\nwalls_mm = [[[10.0, 10.0], [900.0, 10.0]]]\n[maze.robot]\nradius_mm = 15.0\nstart_mm = [100.0, 100.0]\nstart_heading_deg = 0.0\nwheel_step_mm = 25.0\nlaser_angles_deg = [0.0]\nlaser_range_mm = 200.0\nlaser_no_hit = -1.0\n",
                ),
            ],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["m.toml", "maze.walls_mm[0]", "inside"],
        },
        Case {
            what: "maze episode length",
            files: &[(
                "c.toml",
                "task = 'maze'\n[ga]\nalgorithm = 'map_elites'\n[maze]\nepisode_steps = 0\n",
            )],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "maze.episode_steps"],
        },
        Case {
            what: "maze with a Khepera flag",
            files: &[("c.toml", "task = 'maze'\n[ga]\nalgorithm = 'map_elites'\n")],
            args: &["evolve", "--config", "{dir}/c.toml", "--env", "env3"],
            expect: &["--env", "task = \"maze\""],
        },
        Case {
            what: "maze settings without the maze task",
            files: &[("c.toml", "[maze]\nepisode_steps = 5\n")],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "maze", "task = \"maze\""],
        },
        Case {
            what: "maze archive too many genes",
            files: &[(
                "c.toml",
                "task = 'maze'\n[maze]\nhidden_units = 1024\n[ga]\nalgorithm = 'map_elites'\n[ga.map_elites]\narchive_cells = [1000, 1000]\n",
            )],
            args: &["evolve", "--config", "{dir}/c.toml"],
            expect: &["c.toml", "ga.map_elites.archive_cells", "archive.npz"],
        },
        Case {
            what: "env syntax",
            files: &[("e.toml", "name = 'x'\n[arena\n")],
            args: &["evolve", "--env", "{dir}/e.toml"],
            expect: &["e.toml"],
        },
        Case {
            what: "env no arena",
            files: &[("e.toml", "name = 'x'\n")],
            args: &["evolve", "--env", "{dir}/e.toml"],
            expect: &["e.toml", "arena"],
        },
        Case {
            what: "env negative width",
            files: &[("e.toml", "name = 'x'\n[arena]\nwidth_mm = -5.0\nheight_mm = 500.0\n")],
            args: &["evolve", "--env", "{dir}/e.toml"],
            expect: &["e.toml", "arena.width_mm"],
        },
        Case {
            what: "env obstacle outside",
            files: &[(
                "e.toml",
                "name = 'x'\n[arena]\nwidth_mm = 500.0\nheight_mm = 500.0\n[[obstacles]]\nshape = 'circle'\ncenter_mm = [900.0, 10.0]\nradius_mm = 20.0\n",
            )],
            args: &["evolve", "--env", "{dir}/e.toml"],
            expect: &["e.toml", "obstacles[0].center_mm"],
        },
        Case {
            what: "env NaN radius",
            files: &[(
                "e.toml",
                "name = 'x'\n[arena]\nwidth_mm = 500.0\nheight_mm = 500.0\n[[obstacles]]\nshape = 'circle'\ncenter_mm = [100.0, 10.0]\nradius_mm = nan\n",
            )],
            args: &["evolve", "--env", "{dir}/e.toml"],
            expect: &["e.toml", "obstacles[0].radius_mm"],
        },
        Case {
            what: "env unknown shape",
            files: &[(
                "e.toml",
                "name = 'x'\n[arena]\nwidth_mm = 500.0\nheight_mm = 500.0\n[[obstacles]]\nshape = 'star'\n",
            )],
            args: &["evolve", "--env", "{dir}/e.toml"],
            expect: &["e.toml", "star"],
        },
        Case {
            what: "env concave polygon",
            files: &[(
                "e.toml",
                "name = 'x'\n[arena]\nwidth_mm = 500.0\nheight_mm = 500.0\n[[obstacles]]\nshape = 'polygon'\npoints_mm = [[10.0,10.0],[50.0,10.0],[30.0,20.0],[50.0,50.0],[10.0,50.0]]\n",
            )],
            args: &["evolve", "--env", "{dir}/e.toml"],
            expect: &["e.toml", "convex"],
        },
        Case {
            what: "env with no free pose",
            files: &[(
                "e.toml",
                "name = 'full'\n[arena]\nwidth_mm = 200.0\nheight_mm = 200.0\n[[obstacles]]\nshape = 'circle'\ncenter_mm = [100.0, 100.0]\nradius_mm = 100.0\n",
            )],
            args: &["evolve", "--env", "{dir}/e.toml"],
            expect: &["full", "no free start pose"],
        },
        Case {
            what: "modular without lamp",
            files: &[("e.toml", ENV_OK)],
            args: &["evolve", "--env", "{dir}/e.toml", "--mode", "modular"],
            expect: &["lamp", "charging_area"],
        },
        Case {
            what: "genome wrong length",
            files: &[("g.json", "{\"genes\": [1, 2, 3]}")],
            args: &["replay", "--genome", "{dir}/g.json"],
            expect: &["g.json", "genes", "18"],
        },
        Case {
            what: "genome not json",
            files: &[("g.json", "genes = 1")],
            args: &["replay", "--genome", "{dir}/g.json"],
            expect: &["g.json"],
        },
        Case {
            what: "genome missing",
            files: &[],
            args: &["replay", "--genome", "{dir}/none.json"],
            expect: &["none.json"],
        },
        Case {
            what: "pose outside",
            files: &[("g.json", "{\"genes\": [0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,-1,-1]}")],
            args: &["replay", "--genome", "{dir}/g.json", "--pose", "5000,10,0"],
            expect: &["--pose"],
        },
        Case {
            what: "pose two numbers",
            files: &[("g.json", "{\"genes\": [0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,-1,-1]}")],
            args: &["replay", "--genome", "{dir}/g.json", "--pose", "5,10"],
            expect: &["--pose", "three"],
        },
        Case {
            what: "replay run without population",
            files: &[("run/settings.toml", "")],
            args: &["replay", "--run", "{dir}/run"],
            expect: &["population.csv"],
        },
        Case {
            what: "save not rrd",
            files: &[],
            args: &["evolve", "--save", "{dir}/x.txt", "--generations", "1"],
            expect: &["--save", ".rrd"],
        },
        Case {
            what: "connect bad url",
            files: &[],
            args: &["evolve", "--connect", "ftp://nowhere", "--generations", "1"],
            expect: &["--connect"],
        },
        Case {
            what: "reproduce unknown experiment",
            files: &[],
            args: &["reproduce", "--experiments", "set9"],
            expect: &["--experiments", "set1-env1"],
        },
        Case {
            what: "reproduce 0 replications",
            files: &[],
            args: &["reproduce", "--replications", "0"],
            expect: &["--replications"],
        },
        Case {
            what: "replay every 0",
            files: &[],
            args: &["evolve", "--replay-every", "0", "--generations", "1"],
            expect: &["--replay-every"],
        },
    ];
    for c in fixed {
        cases.push(OwnedCase {
            what: c.what.to_string(),
            files: c.files.iter().map(|(n, t)| (n.to_string(), t.to_string())).collect(),
            args: c.args.iter().map(|a| a.to_string()).collect(),
            expect: c.expect.iter().map(|e| e.to_string()).collect(),
        });
    }
    assert!(cases.len() >= 30, "{} cases", cases.len());

    let mut failures = Vec::new();
    for (i, OwnedCase { what, files, args, expect }) in cases.iter().enumerate() {
        let dir = temp_dir(&format!("bad-input-{i}"));
        for (name, text) in files {
            let path = dir.join(name);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, text).unwrap();
        }
        let out = dir.join("out");
        let recordings = dir.join("recordings");
        let args: Vec<String> = args.iter().map(|a| a.replace("{dir}", dir.to_str().unwrap())).collect();
        let mut cmd = neurogen();
        cmd.current_dir(&dir).args(&args);
        if args[0] != "replay" {
            cmd.arg("--out").arg(&out);
        }
        let o = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        let code = o.status.code();
        if code != Some(2) {
            failures.push(format!("{what}: exit {code:?}, expected 2: {err}"));
            continue;
        }
        if let Some(missing) = expect.iter().find(|e| !err.contains(e.as_str())) {
            failures.push(format!("{what}: message lacks `{missing}`: {err}"));
        }
        if err.contains("panicked") {
            failures.push(format!("{what}: panicked: {err}"));
        }
        let written: Vec<_> = [out, recordings, dir.join("runs"), dir.join("reproduction")]
            .into_iter()
            .filter(|p| p.exists() && std::fs::read_dir(p).map(|mut d| d.next().is_some()).unwrap_or(false))
            .collect();
        if !written.is_empty() {
            failures.push(format!("{what}: wrote {written:?}"));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} bad inputs mishandled:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

#[test]
fn spawn_without_a_viewer_on_path_names_the_install() {
    let dir = temp_dir("bad-input-spawn");
    // An empty PATH: no `rerun` to be found, whatever this machine has installed.
    let o = neurogen()
        .env("PATH", "")
        .args(["evolve", "--spawn", "--generations", "1", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--spawn") && err.contains("pip install rerun-sdk==0.36.3"), "{err}");
    assert!(!dir.join("out").exists(), "nothing written");
}
