//! The simulated world and the life stepper: the compiled arena and its broad phase, the Khepera
//! body and its motion, the simulator shared by every life, one life stepped stage by stage, the
//! kill rule, and the modular mode's battery and light follower: the Khepera task's world
//! (`task::Khepera`).

mod kill;
mod life;
mod modular;
mod robot;
mod robot_log;
mod simulator;
mod world;

pub use kill::KillCause;
#[cfg(target_arch = "x86_64")]
pub(crate) use life::x86_64_v3;
pub use life::{Life, LifeOutcome, LifeTally, StepRecord, Trajectory};
pub use modular::{Battery, BatteryState, Behaviour, follow_light, light_contrast};
pub use robot::{Motion, Pose, wrap_angle};
pub use robot_log::{FULL_SCALE_COUNT, LogRow, MAX_LOG_STEPS, RobotLog, activation_of_count};
pub use simulator::Sim;
pub use world::{Contact, Geometry, Object, World};
