//! Property tests over the readers a user feeds: thousands of mutated files (fixed seeds), none of
//! which may panic; every rejection names the file.

use neurogen::rng::{Stream, stream};
use neurogen::sensors::SamTable;
use neurogen::spec::EnvironmentSpec;
use neurogen::spec::Settings;
use rand::Rng;

const TOKENS: &[&str] = &[
    "",
    " ",
    "\n",
    "0",
    "-1",
    "1023",
    "1024",
    "nan",
    "inf",
    "-inf",
    "1e309",
    "TURN",
    "END",
    "[",
    "]",
    "=",
    "'",
    "\"",
    ",",
    "18446744073709551616",
    "0.5",
    "[[obstacles]]",
    "shape = 'polygon'",
    "\u{0}",
    "é",
];

/// A copy of `text` with a few random edits: deleted, inserted, duplicated or swapped pieces.
fn mutate<R: Rng>(text: &str, rng: &mut R) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for _ in 0..rng.random_range(1..4) {
        let at = if s.is_empty() { 0 } else { rng.random_range(0..s.len()) };
        match rng.random_range(0..5) {
            0 => {
                let end = (at + rng.random_range(1..20)).min(s.len());
                s.drain(at..end);
            }
            1 => {
                let t = TOKENS[rng.random_range(0..TOKENS.len())];
                for (k, c) in t.chars().enumerate() {
                    s.insert(at + k, c);
                }
            }
            2 => {
                let end = (at + rng.random_range(1..60)).min(s.len());
                let piece: Vec<char> = s[at..end].to_vec();
                for (k, c) in piece.into_iter().enumerate() {
                    s.insert(end + k, c);
                }
            }
            3 => s.truncate(at),
            _ => {
                if !s.is_empty() {
                    let b = rng.random_range(0..s.len());
                    s.swap(at, b);
                }
            }
        }
    }
    s.into_iter().collect()
}

fn small_sam() -> String {
    let mut t = String::from("8 3 2 5 2\n");
    for k in 0..2 {
        t.push_str(&format!("TURN {k}\n"));
        for a in 0..3 {
            t.push_str(&format!("{} 2 3 4 5 6 7 {}\n", a * 100, k * 500));
        }
    }
    t + "END\n"
}

#[test]
fn the_sam_reader_never_panics_and_names_the_file() {
    let base = small_sam();
    assert!(SamTable::parse(&base, "p.sam").is_ok());
    let mut rng = stream(1, &[Stream::Test as u64, 100]);
    let (mut ok, mut rejected) = (0, 0);
    for _ in 0..4000 {
        let text = mutate(&base, &mut rng);
        match SamTable::parse(&text, "p.sam") {
            Ok(t) => {
                ok += 1;
                assert_eq!(t.raw.len(), t.nsensors * t.nangles * t.ndistances);
                assert!(t.raw.iter().all(|v| *v <= 1023));
            }
            Err(e) => {
                rejected += 1;
                assert!(e.to_string().starts_with("p.sam"), "{e}");
            }
        }
    }
    assert!(rejected > 1000 && ok > 0, "{ok} read, {rejected} rejected");
}

#[test]
fn the_environment_reader_never_panics_and_names_the_file() {
    let base = neurogen::spec::BUILTIN_ENVIRONMENTS[2].1;
    let mut rng = stream(2, &[Stream::Test as u64, 100]);
    let mut rejected = 0;
    for _ in 0..3000 {
        let text = mutate(base, &mut rng);
        match EnvironmentSpec::parse(&text, "p.toml") {
            Ok(env) => {
                // Whatever it accepts is a valid world to run in.
                assert!(env.validate("p.toml").is_ok());
                assert!(env.arena.width_mm.is_finite() && env.arena.width_mm > 0.0);
            }
            Err(e) => {
                rejected += 1;
                assert!(e.to_string().starts_with("p.toml"), "{e}");
            }
        }
    }
    assert!(rejected > 300, "{rejected} rejected");
}

#[test]
fn the_settings_reader_never_panics_and_names_the_file() {
    let base = neurogen::spec::DEFAULT_SETTINGS;
    let mut rng = stream(3, &[Stream::Test as u64, 100]);
    let mut rejected = 0;
    for _ in 0..3000 {
        let text = mutate(base, &mut rng);
        let result = Settings::parse_layer(&text, "p.toml")
            .and_then(|layer| Settings::from_layers(&[("p.toml".into(), layer)]));
        match result {
            Ok(s) => assert!(s.validate("p.toml").is_ok()),
            Err(e) => {
                rejected += 1;
                let msg = e.to_string();
                assert!(msg.starts_with("p.toml") || msg.contains("environment"), "{msg}");
            }
        }
    }
    assert!(rejected > 300, "{rejected} rejected");
}

#[test]
fn the_genome_reader_never_panics() {
    let base = r#"{"genes": [2.0, 2.0, 2.0, -2.0, -2.0, -2.0, 0.0, 0.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 0.0, 0.0, -0.5, -0.5]}"#;
    let mut rng = stream(4, &[Stream::Test as u64, 100]);
    for _ in 0..3000 {
        let text = mutate(base, &mut rng);
        if let Ok(file) = serde_json::from_str::<neurogen::brain::GenomeFile>(&text)
            && let Ok(g) = file.genome("g.json")
        {
            assert!(g.0.iter().all(|v| v.is_finite()));
        }
    }
}
