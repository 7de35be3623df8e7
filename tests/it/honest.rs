//! Reports a reader can take at their word: the same champion scores the same wherever it is
//! tested, the paper's claims are checked, figures cover their data, every cell is keyed.

use std::path::Path;

use crate::common::{neurogen, temp_dir};

fn column(csv: &str, name: &str) -> Vec<String> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i =
        header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    lines.map(|l| l.split(',').nth(i).unwrap().to_string()).collect()
}

fn run_ok(cmd: &mut std::process::Command) -> String {
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn study(dir: &Path, file: &str, experiments: &[(&str, &str)]) -> std::path::PathBuf {
    let mut text = String::from("seed = 3\nreplications = 1\ntest_lives = 30\nreport_generations = [0, 4]\n");
    for (name, env) in experiments {
        text.push_str(&format!(
            "[[experiments]]\nname = \"{name}\"\nsettings = {{ environment = \"{env}\" }}\n"
        ));
    }
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path
}

fn reproduce(config: &Path, out: &Path) -> String {
    run_ok(
        neurogen()
            .args(["reproduce", "--generations", "4", "--population", "12", "--config"])
            .arg(config)
            .arg("--out")
            .arg(out),
    );
    std::fs::read_to_string(out.join("report.csv")).unwrap()
}

/// A champion's test lives depend on its experiment (where its lives happen, the seed), never on
/// where it stands in the study file, and they are `neurogen test`'s: the same score in each.
#[test]
fn a_champion_scores_the_same_wherever_it_stands_and_in_test() {
    let dir = temp_dir("honest-poses");
    let first = study(&dir, "first.toml", &[("a", "env2"), ("b", "env3")]);
    let second = study(&dir, "second.toml", &[("b", "env3"), ("a", "env2")]);
    let (one, two) = (reproduce(&first, &dir.join("one")), reproduce(&second, &dir.join("two")));
    let score = |csv: &str, name: &str| {
        let row = column(csv, "experiment").iter().position(|n| n == name).unwrap();
        column(csv, "test_mean_fitness")[row].clone()
    };
    for name in ["a", "b"] {
        assert_eq!(score(&one, name), score(&two, name), "experiment {name} in either place");
    }
    // `neurogen test` of the champion's run, with the study's seed and lives, says the same.
    let run = dir.join("one/b/run_1");
    run_ok(
        neurogen()
            .args(["test", "--lives", "30", "--seed", "3", "--out"])
            .arg(dir.join("t"))
            .arg("--run")
            .arg(&run),
    );
    let tested = std::fs::read_to_string(dir.join("t/test.csv")).unwrap();
    let mean: f64 = column(&tested, "fitness_mean")[0].parse().unwrap();
    let reported: f64 = score(&one, "b").parse().unwrap();
    assert!((mean - reported).abs() < 1e-9, "test {mean} against the report's {reported}");
}
