//! The population's genes at one generation: the best individual's, each gene's mean and spread,
//! and how far apart the genomes are. What the recording shows of the genome over a run.

use super::individual::Evaluated;

/// The population's genes at one generation.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneStats {
    /// The best-ranked individual's genes.
    pub best: Vec<f32>,
    /// Each gene's mean over the population.
    pub mean: Vec<f32>,
    /// Each gene's standard deviation over the population (population form, over `n`).
    pub sd: Vec<f32>,
    /// The root mean square distance between two genomes of the population (two distinct
    /// individuals): `sqrt(2 n / (n - 1) * sum of the genes' variances)`, 0 for one individual.
    pub diversity: f64,
}

/// The gene statistics of a ranked population (best first), in one pass over its genes.
pub fn gene_stats(ranked: &[Evaluated]) -> GeneStats {
    let Some(first) = ranked.first() else {
        return GeneStats { best: Vec::new(), mean: Vec::new(), sd: Vec::new(), diversity: 0.0 };
    };
    let len = first.genome.0.len();
    let n = ranked.len() as f64;
    let (mut sum, mut sum_sq) = (vec![0.0f64; len], vec![0.0f64; len]);
    for e in ranked {
        for ((s, q), g) in sum.iter_mut().zip(&mut sum_sq).zip(e.genome.0.iter()) {
            let g = f64::from(*g);
            *s += g;
            *q += g * g;
        }
    }
    let mean: Vec<f64> = sum.iter().map(|s| s / n).collect();
    let var: Vec<f64> = sum_sq.iter().zip(&mean).map(|(q, m)| (q / n - m * m).max(0.0)).collect();
    let diversity =
        if ranked.len() > 1 { (2.0 * n / (n - 1.0) * var.iter().sum::<f64>()).sqrt() } else { 0.0 };
    GeneStats {
        best: first.genome.0.clone(),
        mean: mean.iter().map(|m| *m as f32).collect(),
        sd: var.iter().map(|v| v.sqrt() as f32).collect(),
        diversity,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brain::{GENOME_LEN, Genome};
    use crate::sim::{LifeOutcome, Pose};

    fn individual(genes: Vec<f32>, index: usize) -> Evaluated {
        let outcome = LifeOutcome::default();
        Evaluated {
            genome: Genome(genes),
            start: Pose { x_mm: 0.0, y_mm: 0.0, heading_rad: 0.0 },
            outcome,
            index,
        }
    }

    /// The mean, spread and diversity of a small population, against the pairwise definition.
    #[test]
    fn diversity_is_the_rms_distance_between_two_genomes() {
        let pop: Vec<Evaluated> = (0..5)
            .map(|i| {
                individual((0..GENOME_LEN).map(|g| ((i * 7 + g * 3) % 11) as f32 / 10.0 - 0.4).collect(), i)
            })
            .collect();
        let stats = gene_stats(&pop);
        let mut pairs = (0.0, 0);
        for a in &pop {
            for b in &pop {
                if a.index != b.index {
                    let d2: f64 =
                        a.genome.0.iter().zip(&b.genome.0).map(|(x, y)| f64::from(x - y).powi(2)).sum();
                    pairs = (pairs.0 + d2, pairs.1 + 1);
                }
            }
        }
        let rms = (pairs.0 / f64::from(pairs.1)).sqrt();
        assert!((stats.diversity - rms).abs() < 1e-6, "{} vs {rms}", stats.diversity);
        assert_eq!(stats.best, pop[0].genome.0.to_vec());
        let mean0 = pop.iter().map(|e| e.genome.0[0]).sum::<f32>() / 5.0;
        assert!((stats.mean[0] - mean0).abs() < 1e-6);
        // A population of one genome, copied: no spread, no diversity.
        let same = vec![individual(vec![0.25; GENOME_LEN], 0), individual(vec![0.25; GENOME_LEN], 1)];
        let s = gene_stats(&same);
        assert_eq!(s.diversity, 0.0);
        assert!(s.sd.iter().all(|v| *v == 0.0));
    }
}
