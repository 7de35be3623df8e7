//! Sensors: the `.sam` activation matrices, their lookup, and the analytic model behind the defaults.

mod matrix;
mod model;
mod sam;

pub use matrix::{ActivationMatrix, BUILTIN_TABLES, SensorTables};
pub use model::{KindModel, SensorModel};
pub use sam::{RAW_MAX, SamTable};
