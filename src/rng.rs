//! Seeded random streams: every draw comes from a generator derived from (seed, purpose, ...), so
//! results never depend on thread count or scheduling.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator every random draw comes from: ChaCha8.
pub type SimRng = ChaCha8Rng;

/// What a stream is for: part of its derivation, so two purposes never share draws.
#[repr(u64)]
#[derive(Debug, Clone, Copy)]
pub enum Stream {
    /// Generation 0's genes: `(seed, init, individual)`.
    Init = 1,
    /// A life in evolution: `(seed, evaluate, generation, individual)`.
    Evaluate = 2,
    /// A child's breeding: `(seed, breed, generation, child)`.
    Breed = 3,
    /// The check that an environment has a free start pose.
    Check = 4,
    /// A replay's start pose and life (`replay`, from `--seed`).
    Replay = 5,
    /// Tests and benchmarks.
    Test = 6,
    /// The final test lives that pick a run's final best: `(seed, final test, life)`.
    FinalTest = 7,
    /// A report's own test lives of an experiment's best.
    Report = 8,
    /// The lives of `neurogen test`: `(seed, trial, environment, life)`.
    Trial = 9,
    /// The episodes of a vector environment (Python's Gymnasium one): `(seed, episodes, env)`.
    Episodes = 10,
    /// An evolution strategy's perturbations: `(seed, search, generation, sample)`.
    Search = 11,
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A generator for `seed` and a path of tags, e.g. `[Stream::Evaluate, generation, individual]`.
pub fn stream(seed: u64, tags: &[u64]) -> SimRng {
    let mut h = splitmix64(seed);
    for t in tags {
        h = splitmix64(h ^ splitmix64(*t));
    }
    ChaCha8Rng::seed_from_u64(h)
}

/// A standard normal draw (Box-Muller, one of its pair) from `rng`.
pub fn standard_normal<R: rand::Rng>(rng: &mut R) -> f32 {
    let u1 = rng.random::<f32>().max(f32::MIN_POSITIVE);
    let u2 = rng.random::<f32>();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_by_every_tag_and_repeat_exactly() {
        let draw = |seed, tags: &[u64]| stream(seed, tags).random::<u64>();
        assert_eq!(draw(1, &[2, 3]), draw(1, &[2, 3]));
        assert_ne!(draw(1, &[2, 3]), draw(2, &[2, 3]));
        assert_ne!(draw(1, &[2, 3]), draw(1, &[3, 2]));
        assert_ne!(draw(1, &[2, 3]), draw(1, &[2, 4]));
    }
}
