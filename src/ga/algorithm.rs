//! The algorithm a run's settings name, as its [`Strategy`]: the one place that chooses.

use super::map_elites::MapElites;
use super::nsga2::Nsga2;
use super::paper::PaperGa;
use super::strategy::{Breeder, Strategy};
use crate::spec::Algorithm;
use crate::task::Task;

/// The algorithm `task`'s settings name, with their operators, over its lives (their length is
/// what NSGA-II's objectives and MAP-Elites' descriptors are means over).
pub fn strategy(task: &dyn Task) -> Box<dyn Strategy> {
    let (ga, life_steps) = (&task.settings().ga, task.life_steps());
    let breeder = Breeder::new(ga);
    match ga.algorithm {
        Algorithm::Paper => Box::new(PaperGa::new(ga, breeder)),
        Algorithm::Nsga2 => Box::new(Nsga2::new(ga, life_steps, task.fitness_range(), breeder)),
        Algorithm::MapElites => Box::new(MapElites::new(ga, life_steps, breeder)),
    }
}
