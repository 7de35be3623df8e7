//! Initial genes: `random(levels) / divisor` (Table 1: integers 0..99 over 10000).

use rand::Rng;

use crate::brain::Genome;

/// A genome of `len` genes, each `random(levels) / divisor`.
pub fn random_genome<R: Rng>(len: usize, levels: u32, divisor: f32, rng: &mut R) -> Genome {
    Genome((0..len).map(|_| rng.random_range(0..levels) as f32 / divisor).collect())
}

/// A maze policy's genes as Kheperax draws them (flax's `lecun_uniform`): each layer's weights
/// uniform in `±sqrt(3 / fan_in)`, its biases 0, laid out as the policy reads them.
pub fn lecun_uniform_mlp<R: Rng>(inputs: usize, hidden: usize, rng: &mut R) -> Genome {
    let layer = |fan_in: usize, fan_out: usize, rng: &mut R| {
        let limit = (3.0 / fan_in as f32).sqrt();
        let weights = (0..fan_in * fan_out).map(|_| rng.random_range(-limit..limit));
        weights.chain(std::iter::repeat_n(0.0, fan_out)).collect::<Vec<f32>>()
    };
    let mut genes = layer(inputs, hidden, rng);
    genes.extend(layer(hidden, 2, rng));
    Genome(genes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brain::Perceptron;
    use crate::rng::{Stream, stream};
    use crate::spec::Action;
    use crate::spec::{Mode, Settings};
    use crate::task::every_initial_genome_spins;

    #[test]
    fn under_the_papers_initial_genes_every_genome_spins_and_not_otherwise() {
        let s = Settings::defaults().unwrap();
        assert!(every_initial_genome_spins(&s));
        let mut rng = stream(3, &[Stream::Test as u64]);
        let k = s.khepera().unwrap();
        for _ in 0..200 {
            let g = random_genome(k.controller.genome_len(), s.ga.init_levels, s.ga.init_divisor, &mut rng);
            let p = Perceptron::new(&g, &k.sensors.used, k.controller.threshold);
            for _ in 0..20 {
                let x: [f32; 8] = std::array::from_fn(|_| rng.random::<f32>());
                assert_eq!(p.decide(&x).action, Action::TurnRight, "{g:?} at {x:?}");
            }
        }
        let mut raised = s.clone();
        raised.khepera_mut().unwrap().controller.threshold = 0.005;
        assert!(!every_initial_genome_spins(&raised));
        let mut modular = s;
        modular.khepera_mut().unwrap().mode = Mode::Modular;
        assert!(!every_initial_genome_spins(&modular));
    }

    #[test]
    fn a_maze_policy_starts_as_kheperaxs_lecun_uniform() {
        let mut rng = stream(5, &[Stream::Test as u64]);
        let g = lecun_uniform_mlp(5, 8, &mut rng).0;
        assert_eq!(g.len(), crate::spec::maze_genome_len(5, 8));
        let (first, rest) = g.split_at(40);
        let (biases, second) = rest.split_at(8);
        assert!(first.iter().all(|w| w.abs() < (3.0f32 / 5.0).sqrt()) && first.iter().any(|w| w.abs() > 0.6));
        assert!(biases.iter().all(|b| *b == 0.0) && second[16..] == [0.0, 0.0]);
        assert!(
            second[..16].iter().all(|w| w.abs() < (3.0f32 / 8.0).sqrt()) && second.iter().any(|w| *w != 0.0)
        );
    }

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
