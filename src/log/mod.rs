//! How a recording gets where it goes: the messages from the evolution thread, the logging thread
//! that owns the `RecordingStream` and draws them (with `scene`), and the sinks (Rerun's file
//! sink, a viewer sink that never holds up a run, the web viewer's servers, and the static server
//! of those and of `neurogen serve`).

pub mod http;
mod layout;
mod live;
mod logger;
mod messages;
mod web;
mod whole;

pub use logger::{DEFAULT_CONNECT_URL, Logger, Sinks};
pub use messages::LogMsg;
pub use web::{DEFAULT_GRPC_PORT, DEFAULT_WEB_PORT, WebServe};
pub use whole::{check_whole_recording, check_whole_recording_file};
