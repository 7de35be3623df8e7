//! How a recording gets where it goes: the messages from the evolution thread, the logging thread
//! that owns the `RecordingStream` and draws them (with `scene`), and the sinks (Rerun's file
//! sink, and a viewer sink that never holds up a run).

mod live;
mod logger;
mod messages;

pub use logger::{DEFAULT_CONNECT_URL, Logger, Sinks};
pub use messages::LogMsg;
