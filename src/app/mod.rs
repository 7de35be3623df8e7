//! The subcommands, each taking its arguments, validating them once, and running, with what they
//! share in `setup`.

mod bench;
mod compare;
mod evolve;
mod replay;
mod report;
mod reproduce;
mod serve;
mod setup;
mod share;
mod standin;
mod study;
mod tables;
mod trial;

pub use bench::run as bench;
pub use compare::run as compare;
pub use evolve::run as evolve;
pub use replay::run as replay;
pub use reproduce::{report_command as report, run as reproduce};

pub use serve::run as serve;
pub use share::run as share;
pub use standin::run as viewer_standin;
pub use tables::run as tables;
pub use trial::run as test;
