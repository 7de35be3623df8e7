//! Recombination: one-point crossover (Table 1), extended intermediate recombination (EIR), and
//! MAP-Elites' iso-line variation.

use rand::Rng;

use crate::brain::Genome;
use crate::rng::{SimRng, standard_normal};
use crate::spec::{CrossoverKind, GaSettings};

/// Recombines two parents into a child, drawing from the child's own stream.
pub trait Crossover: Send + Sync {
    /// The child of `x` and `y`.
    fn cross(&self, x: &Genome, y: &Genome, rng: &mut SimRng) -> Genome;
}

/// The crossover the settings name.
pub fn crossover(ga: &GaSettings) -> Box<dyn Crossover> {
    let probability = ga.crossover_probability;
    match ga.crossover {
        CrossoverKind::OnePoint => Box::new(OnePoint { probability }),
        CrossoverKind::Eir => Box::new(Eir { probability, extension: ga.eir_extension }),
        CrossoverKind::IsoLine => Box::new(IsoLine { iso_sigma: ga.iso_sigma, line_sigma: ga.line_sigma }),
    }
}

/// With probability `probability`, the child takes `x`'s genes before a uniform cut point in
/// `1..len` (1..18 for the paper's perceptron) and `y`'s from it on; otherwise it is a copy of `x`.
pub struct OnePoint {
    /// The chance that a child is recombined rather than a copy of `x`
    /// (`ga.crossover_probability`).
    pub probability: f32,
}

impl Crossover for OnePoint {
    fn cross(&self, x: &Genome, y: &Genome, rng: &mut SimRng) -> Genome {
        if rng.random::<f32>() >= self.probability {
            return x.clone();
        }
        let cut = rng.random_range(1..x.0.len());
        Genome(x.0.iter().zip(&y.0).enumerate().map(|(i, (a, b))| if i < cut { *a } else { *b }).collect())
    }
}

/// Breeder GA's extended intermediate recombination: `z_i = x_i + a_i (y_i - x_i)` with each
/// `a_i` uniform in `[-extension, 1 + extension]`.
pub struct Eir {
    /// The chance that a child is recombined rather than a copy of `x`
    /// (`ga.crossover_probability`).
    pub probability: f32,
    /// How far past either parent a gene may go, as a fraction of their difference
    /// (`ga.eir_extension`).
    pub extension: f32,
}

impl Crossover for Eir {
    fn cross(&self, x: &Genome, y: &Genome, rng: &mut SimRng) -> Genome {
        if rng.random::<f32>() >= self.probability {
            return x.clone();
        }
        let d = self.extension;
        Genome(
            x.0.iter()
                .zip(&y.0)
                .map(|(x, y)| {
                    let a = -d + rng.random::<f32>() * (1.0 + 2.0 * d);
                    x + a * (y - x)
                })
                .collect(),
        )
    }
}

/// Iso-line variation (Vassiliades and Mouret 2018, "Discovering the elite hypervolume by
/// leveraging interspecies correlation"), as QDax's `isoline_variation` draws it:
/// `z = x + iso_sigma N(0, I) + line_sigma N(0, 1) (y - x)`, one line step per child.
pub struct IsoLine {
    /// The Gaussian noise of every gene (`ga.iso_sigma`).
    pub iso_sigma: f32,
    /// The Gaussian step along the line from `x` to `y` (`ga.line_sigma`).
    pub line_sigma: f32,
}

impl Crossover for IsoLine {
    fn cross(&self, x: &Genome, y: &Genome, rng: &mut SimRng) -> Genome {
        let line = self.line_sigma * standard_normal(rng);
        Genome(
            x.0.iter()
                .zip(&y.0)
                .map(|(a, b)| a + self.iso_sigma * standard_normal(rng) + line * (b - a))
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brain::GENOME_LEN;
    use crate::rng::{Stream, stream};

    fn parents() -> (Genome, Genome) {
        (
            Genome((0..GENOME_LEN).map(|i| i as f32).collect()),
            Genome((0..GENOME_LEN).map(|i| -(i as f32) - 100.0).collect()),
        )
    }

    #[test]
    fn one_point_children_are_a_prefix_of_x_and_a_suffix_of_y() {
        let (x, y) = parents();
        let mut rng = stream(11, &[Stream::Test as u64]);
        let mut cuts = [0usize; GENOME_LEN + 1];
        for _ in 0..2000 {
            let z = OnePoint { probability: 1.0 }.cross(&x, &y, &mut rng);
            let cut = (0..GENOME_LEN).find(|&i| z.0[i] != x.0[i]).unwrap_or(GENOME_LEN);
            assert!((1..GENOME_LEN).contains(&cut), "cut {cut}: both parents contribute");
            assert!((cut..GENOME_LEN).all(|i| z.0[i] == y.0[i]));
            cuts[cut] += 1;
        }
        assert!(cuts[1..GENOME_LEN].iter().all(|c| *c > 60), "every cut point is used: {cuts:?}");
        let z = OnePoint { probability: 0.0 }.cross(&x, &y, &mut rng);
        assert_eq!(z, x);
    }

    #[test]
    fn eir_children_lie_on_the_extended_segment() {
        let (x, y) = parents();
        let mut rng = stream(12, &[Stream::Test as u64]);
        let (mut below, mut above) = (false, false);
        for _ in 0..2000 {
            let z = Eir { probability: 1.0, extension: 0.25 }.cross(&x, &y, &mut rng);
            for i in 0..GENOME_LEN {
                let a = (z.0[i] - x.0[i]) / (y.0[i] - x.0[i]);
                assert!((-0.25 - 1e-4..=1.25 + 1e-4).contains(&a), "{a}");
                below |= a < 0.0;
                above |= a > 1.0;
            }
        }
        assert!(below && above, "the extension is used on both sides");
    }

    #[test]
    fn iso_line_children_lie_on_the_parents_line_moved_by_gaussian_noise() {
        let (x, y) = parents();
        let mut rng = stream(12, &[Stream::Test as u64]);
        let on_line = IsoLine { iso_sigma: 0.0, line_sigma: 0.5 };
        let mut steps = Vec::new();
        for _ in 0..2000 {
            let z = on_line.cross(&x, &y, &mut rng);
            let t = (z.0[1] - x.0[1]) / (y.0[1] - x.0[1]);
            for i in 0..GENOME_LEN {
                assert!((z.0[i] - (x.0[i] + t * (y.0[i] - x.0[i]))).abs() < 1e-3, "gene {i} off the line");
            }
            steps.push(f64::from(t));
        }
        let (mean, sd) = crate::ga::mean_sd(&steps);
        assert!(mean.abs() < 0.05 && (sd - 0.5).abs() < 0.05, "step N(0, 0.5): mean {mean}, sd {sd}");
        let gaussian = IsoLine { iso_sigma: 0.1, line_sigma: 0.0 };
        let moves: Vec<f64> = (0..2000)
            .flat_map(|_| {
                let z = gaussian.cross(&x, &y, &mut rng);
                z.0.iter().zip(&x.0).map(|(a, b)| f64::from(a - b)).collect::<Vec<_>>()
            })
            .collect();
        let (mean, sd) = crate::ga::mean_sd(&moves);
        assert!(mean.abs() < 0.005 && (sd - 0.1).abs() < 0.005, "noise N(0, 0.1): mean {mean}, sd {sd}");
    }
}
