//! Initial genes: `random(levels) / divisor` (Table 1: integers 0..99 over 10000).

use rand::Rng;

use crate::brain::Genome;

/// A genome of `len` genes, each `random(levels) / divisor`.
pub fn random_genome<R: Rng>(len: usize, levels: u32, divisor: f32, rng: &mut R) -> Genome {
    Genome((0..len).map(|_| rng.random_range(0..levels) as f32 / divisor).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Stream, stream};

    #[test]
    fn genes_are_hundredths_of_a_percent_from_0_to_99() {
        let mut rng = stream(7, &[Stream::Test as u64]);
        let mut seen = [false; 100];
        for _ in 0..200 {
            for g in random_genome(18, 100, 10000.0, &mut rng).0 {
                let k = (g * 10000.0).round();
                assert!((0.0..100.0).contains(&k) && (g * 10000.0 - k).abs() < 1e-3, "{g}");
                seen[k as usize] = true;
            }
        }
        assert!(seen.iter().all(|s| *s), "every level 0..99 drawn in 3600 genes");
        assert_eq!(crate::brain::GENOME_LEN, 18);
    }
}
