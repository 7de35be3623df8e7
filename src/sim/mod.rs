//! The simulated world: environments, the Khepera body and its motion, and the life stepper.

mod environment;
mod life;
mod modular;
mod robot;
mod world;

pub use environment::{
    ArenaSpec, BUILTIN_ENVIRONMENTS, ChargingAreaSpec, EnvironmentSpec, LampSpec, ObstacleSpec, TableKind,
};
pub use life::{KillCause, Life, LifeOutcome, Sim, StepRecord};
pub use modular::{Battery, BatteryState, Behaviour, follow_light, light_contrast};
pub use robot::{Action, Motion, Pose, wrap_angle};
pub use world::{Contact, Geometry, Object, World};
