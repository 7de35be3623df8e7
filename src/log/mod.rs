//! Rerun recordings: messages from the evolution thread, the logging thread that owns the stream,
//! the drawing of the world and the robot, and the default blueprints.

mod blueprint;
mod draw;
mod live;
mod logger;
mod messages;

pub use blueprint::{evolution_blueprint, replay_blueprint};
pub use logger::{DEFAULT_CONNECT_URL, Logger, Sinks};
pub use messages::{LogMsg, Replay};
