//! `neurogen reproduce`, reduced: every output exists and agrees with the runs' own statistics.

use std::path::Path;

use crate::common::rrd::{Rrd, keep_for_ci};
use crate::common::{column, neurogen, temp_dir};

fn num(s: &str) -> f64 {
    s.parse().unwrap()
}

fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{} is a PNG", path.display());
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    (be(16), be(20))
}

#[test]
fn a_reduced_reproduction_leaves_consistent_outputs() {
    let dir = temp_dir("reproduce");
    let (out, recordings) = (dir.join("out"), dir.join("recordings"));
    let experiments = ["set1-env2", "set2-env1-modular"];
    let o = neurogen()
        .args([
            "reproduce",
            "--experiments",
            &experiments.join(","),
            "--replications",
            "2",
            "--generations",
            "25",
        ])
        .args(["--population", "24", "--seed", "11", "--out"])
        .arg(&out)
        .arg("--recordings")
        .arg(&recordings)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report_md = std::fs::read_to_string(out.join("report.md")).unwrap();
    // Why panel (b) spins, said once, for the experiment where it must (not the modular one).
    assert_eq!(
        report_md.matches("every generation-0 individual turns right on the spot").count(),
        1,
        "{report_md}"
    );
    assert!(report_md.contains("Panel (b) of set1-env2 shows"), "{report_md}");
    let report = std::fs::read_to_string(out.join("report.csv")).unwrap();
    assert_eq!(column(&report, "experiment"), experiments);

    for (row, name) in experiments.iter().enumerate() {
        // Per-run outputs, as `evolve` writes them.
        let runs: Vec<String> = (1..=2)
            .map(|r| {
                let run = out.join(name).join(format!("run_{r}"));
                for f in ["settings.toml", "stats.csv", "population.csv", "best.json"] {
                    assert!(run.join(f).is_file(), "{}/{f}", run.display());
                }
                std::fs::read_to_string(run.join("stats.csv")).unwrap()
            })
            .collect();
        // The report's numbers are the runs' numbers: mean and sample sd over the 2 runs.
        for g in [0usize, 25] {
            for (what, col) in [("best", "best"), ("average", "mean")] {
                let v: Vec<f64> = runs.iter().map(|csv| num(&column(csv, col)[g])).collect();
                let mean = (v[0] + v[1]) / 2.0;
                let sd = ((v[0] - mean).powi(2) + (v[1] - mean).powi(2)).sqrt();
                let reported = num(&column(&report, &format!("{what}_mean_g{g}"))[row]);
                let reported_sd = num(&column(&report, &format!("{what}_sd_g{g}"))[row]);
                assert!((reported - mean).abs() < 1e-12, "{name} {what} at {g}: {reported} vs {mean}");
                assert!((reported_sd - sd).abs() < 1e-12, "{name} {what} sd at {g}");
                assert!(
                    report_md.contains(&format!("{mean:.3} ± {sd:.3}")),
                    "report.md shows {mean:.3} ± {sd:.3}"
                );
            }
        }
        assert_eq!(column(&report, "test_lives")[row], "200");
        assert!(num(&column(&report, "wall_secs")[row]) > 0.0);

        // Figures: SVG and PNG of (a), (b), (c).
        for part in ["a-fitness", "b-before", "c-after"] {
            let base = out.join("figures").join(format!("{name}-{part}"));
            let svg = std::fs::read_to_string(base.with_extension("svg")).unwrap();
            assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{part}.svg");
            let (w, h) = png_size(&base.with_extension("png"));
            assert!(w >= 600 && h >= 400, "{part}.png is {w}x{h}");
            if part == "a-fitness" {
                // Best and average of each of the 2 runs, their means and spread bands, with a
                // legend that names every kind of line.
                assert!(svg.matches("<polyline").count() >= 6, "{name}: series in (a)");
                assert!(svg.matches("<polygon").count() >= 2, "{name}: the ±1 sd bands in (a)");
                for label in [
                    "best: mean of 2 runs, band ±1 sd",
                    "average: mean of 2 runs, band ±1 sd",
                    "one run (thin lines)",
                ] {
                    assert!(svg.contains(label), "{name}: the legend names `{label}`");
                }
            } else {
                assert!(
                    svg.contains("path, ") && svg.contains("start"),
                    "{name} {part}: the path and its start"
                );
            }
        }

        // One recording per experiment: every run's curves, their mean, before and after.
        let rrd_path = recordings.join(format!("{name}.rrd"));
        keep_for_ci(&rrd_path, &format!("reproduce-{name}"));
        let rrd = Rrd::read(&rrd_path);
        for r in 1..=2 {
            let logged = rrd.series(&format!("/fitness/run_{r}"), "generation", 0);
            let csv: Vec<f64> = column(&runs[r - 1], "best").iter().map(|s| num(s)).collect();
            assert_eq!(logged.iter().map(|x| x.1).collect::<Vec<_>>(), csv, "{name} run {r}");
        }
        let mean = rrd.series("/fitness/mean_of_runs", "generation", 0);
        assert_eq!(mean.len(), 26);
        let average = rrd.series("/fitness/mean_of_runs", "generation", 1);
        for ((g, m), (_, a)) in mean.iter().zip(&average) {
            let of_runs = |col: &str| {
                runs.iter().map(|csv| num(&column(csv, col)[*g as usize])).sum::<f64>() / runs.len() as f64
            };
            assert!(
                (m - of_runs("best")).abs() < 1e-12 && (a - of_runs("mean")).abs() < 1e-12,
                "{name} at {g}"
            );
        }
        let paths = rrd.entity_paths();
        assert!(paths.contains("/before/robot") && paths.contains("/after/robot"));
        // Figure (c) marks the recharges of the life it draws, as many as the recording has.
        let level = rrd.scalars("/after/battery/level", "step");
        let recharges = level.windows(2).filter(|w| w[1].1 > w[0].1).count();
        let after = std::fs::read_to_string(out.join("figures").join(format!("{name}-c-after.svg"))).unwrap();
        assert_eq!(
            after.contains(&format!("recharged ({recharges})")),
            recharges > 0,
            "{name}: figure (c) and the recording agree on {recharges} recharges"
        );
    }

    // The experiments side by side: a row per experiment, a dot per run in each of the two
    // panels (best and average at the last generation), explained under the figure.
    let comparison = std::fs::read_to_string(out.join("figures/comparison.svg")).unwrap();
    for name in experiments {
        assert!(comparison.contains(name), "{name} is a row of the comparison");
    }
    assert!(comparison.contains("generation 25") && comparison.contains("one run each"));
    assert_eq!(comparison.matches("<circle").count(), experiments.len() * 2 * 2, "a dot per run and panel");
    assert!(report_md.contains("figures/comparison.png"), "{report_md}");
    assert!(out.join("figures/comparison.png").is_file());
}

#[test]
fn a_reproduction_file_is_checked_before_anything_runs() {
    let dir = temp_dir("reproduce-bad");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "seed = 1\nreplications = 0\ntest_lives = 10\nreport_generations = [0]\n[[experiments]]\nname = \"x\"\n").unwrap();
    let o = neurogen()
        .args(["reproduce", "--config"])
        .arg(&bad)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.toml") && err.contains("replications"), "{err}");
    assert!(!dir.join("out").exists(), "nothing written");
}
