//! NSGA-II (Deb et al. 2002), over objectives to maximise: fast non-dominated sorting into fronts,
//! crowding distance within a front, and the order they give (front first, then the more isolated
//! first), which its survival and its binary tournament both use.

use super::archive::Archive;
use super::individual::{Evaluated, Pareto};
use super::objectives::Objectives;
use super::search::SearchState;
use super::selection::{Selection, Tournament};
use super::strategy::{Breeder, Strategy};
use crate::brain::Genome;
use crate::spec::{GaSettings, Objective};

/// NSGA-II over the settings' objectives: each generation is the last one's `population`
/// survivors and as many children, each parent the better (in NSGA-II's order) of two drawn.
pub struct Nsga2 {
    objectives: Vec<Objective>,
    fitness_range: [f32; 2],
    life_steps: usize,
    population: usize,
    breeder: Breeder,
}

impl Nsga2 {
    /// NSGA-II with the settings' objectives and population size over lives of at most
    /// `life_steps` whose fitness lies in `fitness_range`, breeding with `breeder`.
    pub fn new(ga: &GaSettings, life_steps: usize, fitness_range: [f32; 2], breeder: Breeder) -> Nsga2 {
        let objectives = ga.nsga2.objectives.clone();
        Nsga2 { objectives, fitness_range, life_steps, population: ga.population, breeder }
    }

    fn points(&self, ranked: &[Evaluated]) -> Vec<Vec<f64>> {
        ranked
            .iter()
            .map(|e| {
                let o = Objectives::of(&e.outcome, self.life_steps);
                self.objectives.iter().map(|k| o.get(*k)).collect()
            })
            .collect()
    }

    /// How many of the ranked population are its first front.
    fn first_front(&self, ranked: &[Evaluated]) -> usize {
        fronts(&self.points(ranked)).first().map_or(0, Vec::len)
    }
}

impl Strategy for Nsga2 {
    /// By front, then by crowding distance.
    fn rank(&self, pop: Vec<Evaluated>) -> Vec<Evaluated> {
        let (order, _) = order(&self.points(&pop));
        let mut slots: Vec<Option<Evaluated>> = pop.into_iter().map(Some).collect();
        order.into_iter().filter_map(|i| slots[i].take()).collect()
    }

    fn breed(
        &self,
        seed: u64,
        generation: usize,
        ranked: &[Evaluated],
        _: Option<&Archive>,
        _: Option<&mut SearchState>,
    ) -> Vec<Genome> {
        let survivors = &ranked[..self.population.min(ranked.len())];
        let mut next: Vec<Genome> = survivors.iter().map(|e| e.genome.clone()).collect();
        for child in 0..self.population {
            let z = self.breeder.child(seed, generation, child, |rng| {
                &survivors[Tournament.select(survivors.len(), rng)].genome
            });
            next.push(z);
        }
        next
    }

    /// The first front's members are all optimal: the best of them (at most `wanted`).
    fn final_candidates(&self, ranked: &[Evaluated], wanted: usize) -> usize {
        wanted.min(self.first_front(ranked).max(1))
    }

    fn pareto(&self, ranked: &[Evaluated]) -> Option<Pareto> {
        let points = self.points(ranked);
        Some(Pareto {
            names: self.objectives.iter().map(|o| o.name().to_string()).collect(),
            ranges: self
                .objectives
                .iter()
                .map(|o| if *o == Objective::Fitness { self.fitness_range } else { [0.0, 1.0] })
                .collect(),
            front: fronts(&points).first().map_or(0, Vec::len),
            points: points.into_iter().map(|p| p.into_iter().map(|v| v as f32).collect()).collect(),
        })
    }
}

/// `a` dominates `b`: at least as good in every objective, better in one.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x >= y) && a.iter().zip(b).any(|(x, y)| x > y)
}

/// The fronts, best first: indices of `points`, each front in index order.
pub fn fronts(points: &[Vec<f64>]) -> Vec<Vec<usize>> {
    let n = points.len();
    let mut dominated_by: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut count = vec![0usize; n];
    for i in 0..n {
        for j in 0..n {
            if dominates(&points[i], &points[j]) {
                dominated_by[i].push(j);
            } else if dominates(&points[j], &points[i]) {
                count[i] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|i| count[*i] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominated_by[i] {
                count[j] -= 1;
                if count[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    fronts
}

/// The crowding distance of each member of `front` (in its order): the sum over objectives of the
/// normalised gap between its neighbours; the extremes of each objective get infinity.
pub fn crowding(points: &[Vec<f64>], front: &[usize]) -> Vec<f64> {
    let mut distance = vec![0.0; front.len()];
    let objectives = front.first().map_or(0, |&i| points[i].len());
    #[expect(clippy::needless_range_loop, reason = "m picks one objective of every point")]
    for m in 0..objectives {
        let mut order: Vec<usize> = (0..front.len()).collect();
        order.sort_by(|&a, &b| points[front[a]][m].total_cmp(&points[front[b]][m]).then(a.cmp(&b)));
        let (Some(&lo), Some(&hi)) = (order.first(), order.last()) else { continue };
        let span = points[front[hi]][m] - points[front[lo]][m];
        distance[lo] = f64::INFINITY;
        distance[hi] = f64::INFINITY;
        if span > 0.0 {
            for w in order.windows(3) {
                distance[w[1]] += (points[front[w[2]]][m] - points[front[w[0]]][m]) / span;
            }
        }
    }
    distance
}

/// Every point's place, best first: by front, then by crowding distance (larger first), then by
/// index. With it, each point's front number.
pub fn order(points: &[Vec<f64>]) -> (Vec<usize>, Vec<usize>) {
    let mut front_of = vec![0; points.len()];
    let mut order = Vec::with_capacity(points.len());
    for (k, front) in fronts(points).into_iter().enumerate() {
        let d = crowding(points, &front);
        let mut members: Vec<(usize, f64)> = front.into_iter().zip(d).collect();
        members.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        for (i, _) in members {
            front_of[i] = k;
            order.push(i);
        }
    }
    (order, front_of)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(p: &[[f64; 2]]) -> Vec<Vec<f64>> {
        p.iter().map(|x| x.to_vec()).collect()
    }

    /// A hand-made set of seven points in two objectives, with its fronts worked out on paper.
    #[test]
    fn fronts_of_a_small_hand_made_set() {
        let p = pts(&[
            [1.0, 5.0], // 0: front 0
            [2.0, 4.0], // 1: front 0
            [4.0, 1.0], // 2: front 0
            [1.0, 3.0], // 3: dominated by 1 -> front 1
            [3.0, 1.0], // 4: dominated by 2 -> front 1
            [0.5, 0.5], // 5: dominated by everything but 6 -> front 2
            [2.0, 4.0], // 6: equal to 1: neither dominates -> front 0
        ]);
        assert_eq!(fronts(&p), vec![vec![0, 1, 2, 6], vec![3, 4], vec![5]]);
        assert!(dominates(&p[1], &p[3]) && !dominates(&p[1], &p[6]) && !dominates(&p[0], &p[2]));
    }

    /// Crowding: the extremes infinite; inside, the normalised gap between the neighbours.
    #[test]
    fn crowding_distances_of_a_front() {
        let p = pts(&[[0.0, 4.0], [1.0, 3.0], [3.0, 1.0], [4.0, 0.0]]);
        let d = crowding(&p, &[0, 1, 2, 3]);
        assert_eq!(d[0], f64::INFINITY);
        assert_eq!(d[3], f64::INFINITY);
        // Point 1: (3 - 0) / 4 in each objective; point 2: (4 - 1) / 4 in each.
        assert!((d[1] - 1.5).abs() < 1e-12 && (d[2] - 1.5).abs() < 1e-12, "{d:?}");
        let (order, front_of) = order(&pts(&[[1.0, 1.0], [0.0, 4.0], [2.0, 2.0], [4.0, 0.0], [1.0, 3.0]]));
        // Front 0: 1, 2, 3, 4 (the extremes 1 and 3 first); front 1: 0.
        assert_eq!(front_of, vec![1, 0, 0, 0, 0]);
        assert_eq!(&order[..2], &[1, 3]);
        assert_eq!(order[4], 0);
    }
}
