//! The algorithm a run's settings name, as its [`Strategy`]: the one place that chooses.

use super::map_elites::MapElites;
use super::nsga2::Nsga2;
use super::paper::PaperGa;
use super::strategy::{Breeder, Strategy};
use crate::spec::{Algorithm, GaSettings};

/// The algorithm the settings name, with their operators.
pub fn strategy(ga: &GaSettings) -> Box<dyn Strategy> {
    let breeder = Breeder::new(ga);
    match ga.algorithm {
        Algorithm::Paper => Box::new(PaperGa::new(ga, breeder)),
        Algorithm::Nsga2 => Box::new(Nsga2::new(ga, breeder)),
        Algorithm::MapElites => Box::new(MapElites::new(ga, breeder)),
    }
}
