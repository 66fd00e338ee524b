//! The manipulation controller (the paper's Algorithm 1) as a pure state machine.
//!
//! `Controller::update(&Observation) -> Command` is called once per control tick by whatever
//! loop drives the hand; it never does I/O, never sleeps and never reads a clock.

mod machine;
mod params;
mod plan;
mod types;

pub use machine::{Controller, Phase};
pub use params::{ControllerParams, ParamError, SettleParams};
pub use plan::{ForceAction, StepInput, StepPlan, alternating_independent, plan_step};
pub use types::{Command, Event, Observation, StepRecord, StopReason};
