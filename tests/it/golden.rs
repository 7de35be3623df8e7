//! Golden digests: fixed-seed runs whose statistics must not change when the code is made faster.
//! If a change to the model is intended, say so in its commit and update the digests here.

use crate::common::{neurogen, temp_dir};

/// FNV-1a, 64 bits: enough to notice any change in a file.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3))
}

fn digest_of(args: &[&str]) -> (u64, u64) {
    let dir = temp_dir(&format!("golden-{}", fnv1a(args.join(" ").as_bytes())));
    let status = neurogen()
        .args(["evolve", "--no-recording", "--threads", "2", "--out"])
        .arg(&dir)
        .args(args)
        .status()
        .unwrap();
    assert!(status.success());
    let stats = std::fs::read(dir.join("stats.csv")).unwrap();
    let population = std::fs::read(dir.join("population.csv")).unwrap();
    (fnv1a(&stats), fnv1a(&population))
}

#[test]
fn fixed_seed_runs_keep_their_statistics_bit_for_bit() {
    let cases: [(&[&str], (u64, u64)); 3] = [
        (&["--env", "env2", "--seed", "1", "--generations", "30"], (0xbed5e1ba1fa7ceeb, 0x0e291cc02a6fb0e9)),
        (
            &["--env", "env3", "--seed", "9", "--generations", "20", "--population", "60"],
            (0x012657732c42d748, 0xf124de1fceb9fd8e),
        ),
        (
            &["--env", "env1", "--mode", "modular", "--seed", "3", "--generations", "20"],
            (0xcc7b4bc9e578b7bf, 0xd8c5707d667d34d8),
        ),
    ];
    let mut wrong = Vec::new();
    for (args, expected) in cases {
        let got = digest_of(args);
        if got != expected {
            wrong.push(format!(
                "{args:?}: got ({:#018x}, {:#018x}), expected ({:#018x}, {:#018x})",
                got.0, got.1, expected.0, expected.1
            ));
        }
    }
    assert!(wrong.is_empty(), "statistics changed:\n{}", wrong.join("\n"));
}
