//! The scenario runner: drives any backend with the controller, fires scripted events,
//! judges the outcome, and reports to observers (progress, recordings).

mod observer;
mod run_loop;
mod summary;

pub use observer::{NoObserver, ProgressObserver, RunObserver, TickInfo};
pub use run_loop::{RunError, RunOutcome, run};
pub use summary::RunSummary;
