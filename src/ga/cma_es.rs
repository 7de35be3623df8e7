//! CMA-ES (Hansen and Ostermeier 2001), with the standard settings of Hansen's tutorial ("The CMA
//! Evolution Strategy: A Tutorial", 2016, Table 1, positive weights only): `ga.population`
//! samples `m + sigma B D z` a generation, the best half recombined with log-decreasing weights,
//! cumulative step-size adaptation and rank-one plus rank-mu covariance updates. docs/model.md
//! names each choice.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::archive::Archive;
use super::individual::{Evaluated, by_fitness};
use super::search::{SearchState, first_centre, fitness_by_index};
use super::strategy::Strategy;
use crate::brain::Genome;
use crate::rng::{Stream, standard_normal, stream};
use crate::spec::{Algorithm, GaSettings, MAX_GENE};

/// The state's vectors for `n` genes: the covariance, its eigenvectors (row-major) and the square
/// roots of its eigenvalues, and the two evolution paths.
fn vectors(n: usize) -> [(&'static str, usize); 5] {
    [("c", n * n), ("b", n * n), ("d", n), ("p_sigma", n), ("p_c", n)]
}

/// CMA-ES over `ga.population` samples a generation, from `ga.cma_es.sigma`.
pub struct CmaEs {
    sigma: f64,
    lambda: usize,
}

/// The tutorial's constants for `n` genes and `lambda` samples.
struct Constants {
    weights: Vec<f64>,
    mueff: f64,
    cs: f64,
    ds: f64,
    cc: f64,
    c1: f64,
    cmu: f64,
    chi_n: f64,
}

impl Constants {
    fn new(n: usize, lambda: usize) -> Constants {
        let nf = n as f64;
        let mu = (lambda / 2).max(1);
        let raw: Vec<f64> = (1..=mu).map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln()).collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let ds = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
        let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Constants { weights, mueff, cs, ds, cc, c1, cmu, chi_n }
    }
}

impl CmaEs {
    /// CMA-ES from the settings' initial sigma over `ga.population` samples.
    pub fn new(ga: &GaSettings) -> CmaEs {
        CmaEs { sigma: f64::from(ga.cma_es.sigma), lambda: ga.population }
    }

    /// Sample `k`'s standard normal `z` of `generation`, from its own stream.
    fn z(seed: u64, generation: usize, k: usize, n: usize) -> Vec<f64> {
        let mut rng = stream(seed, &[Stream::Search as u64, generation as u64, k as u64]);
        (0..n).map(|_| f64::from(standard_normal(&mut rng))).collect()
    }

    /// `B D z`: sample `k`'s step before sigma.
    fn y(search: &SearchState, z: &[f64]) -> Vec<f64> {
        let n = z.len();
        let (b, d) = (&search.vectors["b"], &search.vectors["d"]);
        (0..n).map(|i| (0..n).map(|j| b[i * n + j] * d[j] * z[j]).sum()).collect()
    }

    fn samples(&self, seed: u64, generation: usize, search: &SearchState) -> Vec<Genome> {
        let n = search.center.len();
        (0..self.lambda)
            .map(|k| {
                let y = CmaEs::y(search, &CmaEs::z(seed, generation, k, n));
                let gene = |(m, y): (&f64, &f64)| ((m + search.sigma * y) as f32).clamp(-MAX_GENE, MAX_GENE);
                Genome(search.center.iter().zip(&y).map(gene).collect())
            })
            .collect()
    }

    /// One update of `search` by generation `generation`'s fitness (`fitness[k]` sample k's).
    fn update(&self, seed: u64, generation: usize, fitness: &[f64], search: &mut SearchState) {
        let n = search.center.len();
        let k = Constants::new(n, self.lambda);
        let mut order: Vec<usize> = (0..fitness.len()).collect();
        order.sort_by(|&a, &b| fitness[b].total_cmp(&fitness[a]).then(a.cmp(&b)));
        let ys: Vec<DVector<f64>> = order
            .iter()
            .take(k.weights.len())
            .map(|&i| DVector::from_vec(CmaEs::y(search, &CmaEs::z(seed, generation, i, n))))
            .collect();
        let mut yw = DVector::zeros(n);
        for (w, y) in k.weights.iter().zip(&ys) {
            yw += y * *w;
        }
        let b = DMatrix::from_row_slice(n, n, &search.vectors["b"]);
        let d = DVector::from_column_slice(&search.vectors["d"]);
        let inv_sqrt_c_yw = &b * (b.transpose() * &yw).component_div(&d);
        let ps = DVector::from_column_slice(&search.vectors["p_sigma"]) * (1.0 - k.cs)
            + inv_sqrt_c_yw * (k.cs * (2.0 - k.cs) * k.mueff).sqrt();
        let t = (search.updates + 1) as i32;
        let ps_norm = ps.norm();
        let hsig =
            ps_norm / (1.0 - (1.0 - k.cs).powi(2 * t)).sqrt() < (1.4 + 2.0 / (n as f64 + 1.0)) * k.chi_n;
        let hsig = f64::from(u8::from(hsig));
        let pc = DVector::from_column_slice(&search.vectors["p_c"]) * (1.0 - k.cc)
            + &yw * (hsig * (k.cc * (2.0 - k.cc) * k.mueff).sqrt());
        let c = DMatrix::from_row_slice(n, n, &search.vectors["c"]);
        let mut rank_mu = DMatrix::zeros(n, n);
        for (w, y) in k.weights.iter().zip(&ys) {
            rank_mu += y * y.transpose() * *w;
        }
        let c = &c * (1.0 - k.c1 - k.cmu)
            + (&pc * pc.transpose() + &c * ((1.0 - hsig) * k.cc * (2.0 - k.cc))) * k.c1
            + rank_mu * k.cmu;
        let c = (&c + c.transpose()) * 0.5;
        let centre: Vec<f64> =
            search.center.iter().zip(yw.iter()).map(|(m, y)| m + search.sigma * y).collect();
        search.sigma *= ((k.cs / k.ds) * (ps_norm / k.chi_n - 1.0)).exp();
        search.sigma = search.sigma.clamp(1e-300, f64::from(MAX_GENE));
        store_decomposition(search, &c);
        *search.vector_mut("p_sigma") = ps.iter().copied().collect();
        *search.vector_mut("p_c") = pc.iter().copied().collect();
        search.updates += 1;
        search.move_centre(
            centre.into_iter().map(|m| m.clamp(-f64::from(MAX_GENE), f64::from(MAX_GENE))).collect(),
        );
    }
}

/// `c` and its eigendecomposition (eigenvalues below a tiny positive floor raised to it, as
/// rounding can leave them) into `search`.
fn store_decomposition(search: &mut SearchState, c: &DMatrix<f64>) {
    let n = c.nrows();
    let eigen = SymmetricEigen::new(c.clone());
    let d: Vec<f64> = eigen.eigenvalues.iter().map(|e| e.max(1e-300).sqrt()).collect();
    let mut b = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            b[i * n + j] = eigen.eigenvectors[(i, j)];
        }
    }
    *search.vector_mut("c") = (0..n * n).map(|k| c[(k / n, k % n)]).collect();
    *search.vector_mut("b") = b;
    *search.vector_mut("d") = d;
}

impl Strategy for CmaEs {
    fn rank(&self, evaluated: Vec<Evaluated>) -> Vec<Evaluated> {
        by_fitness(evaluated)
    }

    /// The mean starts at the task's own first genome, the covariance at the identity.
    fn start(&self, seed: u64, drawn: Vec<Genome>) -> (Vec<Genome>, Option<SearchState>) {
        let center = first_centre(&drawn);
        let n = center.len();
        let mut search = SearchState::new(Algorithm::CmaEs.name(), center, self.sigma, &vectors(n));
        store_decomposition(&mut search, &DMatrix::identity(n, n));
        (self.samples(seed, 0, &search), Some(search))
    }

    fn breed(
        &self,
        seed: u64,
        generation: usize,
        ranked: &[Evaluated],
        _: Option<&Archive>,
        search: Option<&mut SearchState>,
    ) -> Vec<Genome> {
        let Some(search) = search else { return ranked.iter().map(|e| e.genome.clone()).collect() };
        self.update(seed, generation, &fitness_by_index(ranked), search);
        self.samples(seed, generation + 1, search)
    }

    fn check_search(
        &self,
        search: Option<&SearchState>,
        ga: &GaSettings,
        genes: usize,
    ) -> Result<(), String> {
        match search {
            Some(s) => s.check(ga, genes, &vectors(genes)),
            None => Err("CMA-ES's search state (its mean, step size, covariance and paths), which its checkpoint keeps".into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{LifeOutcome, Pose};
    use crate::spec::Settings;

    /// CMA-ES with `lambda` samples from `sigma` minimising `f` from `start`: the evaluations it
    /// took to bring `f` below `target` (None within `budget`).
    fn minimise(
        f: fn(&[f64]) -> f64,
        start: Vec<f32>,
        lambda: usize,
        sigma: f32,
        target: f64,
        budget: usize,
    ) -> Option<usize> {
        let mut ga = Settings::defaults().unwrap().ga;
        (ga.algorithm, ga.population, ga.cma_es.sigma) = (Algorithm::CmaEs, lambda, sigma);
        let cma = CmaEs::new(&ga);
        let (mut samples, search) = cma.start(3, vec![Genome(start)]);
        let mut search = search.unwrap();
        let origin = Pose { x_mm: 0.0, y_mm: 0.0, heading_rad: 0.0 };
        for generation in 0..budget / lambda {
            let values: Vec<f64> =
                samples.iter().map(|g| f(&g.0.iter().map(|&x| f64::from(x)).collect::<Vec<_>>())).collect();
            if values.iter().any(|v| *v < target) {
                return Some((generation + 1) * lambda);
            }
            let pop = samples.iter().zip(&values).enumerate().map(|(index, (g, v))| Evaluated {
                genome: g.clone(),
                start: origin,
                outcome: LifeOutcome { fitness: -v, ..LifeOutcome::default() },
                index,
            });
            let ranked = cma.rank(pop.collect());
            samples = cma.breed(3, generation, &ranked, None, Some(&mut search));
        }
        None
    }

    fn sphere(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum()
    }

    fn rosenbrock(x: &[f64]) -> f64 {
        x.windows(2).map(|w| 100.0 * (w[0] * w[0] - w[1]).powi(2) + (1.0 - w[0]).powi(2)).sum()
    }

    #[test]
    fn the_tutorials_constants_for_ten_genes() {
        // n = 10, lambda = 10 (4 + floor(3 ln 10)): mu = 5, mu_eff about 3.17.
        let k = Constants::new(10, 10);
        assert_eq!(k.weights.len(), 5);
        assert!((k.weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!((k.mueff - 3.1672).abs() < 1e-3, "{}", k.mueff);
        assert!((k.cs - (k.mueff + 2.0) / (10.0 + k.mueff + 5.0)).abs() < 1e-15);
        assert!((k.chi_n - 3.0847).abs() < 1e-3, "{}", k.chi_n);
    }

    #[test]
    fn it_solves_the_sphere_and_rosenbrock_in_ten_dimensions() {
        let sphere_evals = minimise(sphere, vec![1.0; 10], 10, 0.5, 1e-8, 5_000).expect("the sphere");
        let rosen_evals = minimise(rosenbrock, vec![0.0; 10], 10, 0.5, 1e-6, 40_000).expect("Rosenbrock");
        println!("sphere: {sphere_evals} evaluations; rosenbrock: {rosen_evals}");
        assert!(sphere_evals < 2_500, "{sphere_evals}");
        assert!(rosen_evals < 15_000, "{rosen_evals}");
    }
}
