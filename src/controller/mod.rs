//! The manipulation controller (the paper's Algorithm 1) as a pure state machine.
//!
//! `Controller::update(&Observation) -> Command` is called once per control tick by whatever
//! loop drives the hand; it never does I/O, never sleeps and never reads a clock.

mod gradient;
mod machine;
mod params;
mod plan;
mod quality;
mod types;

pub use gradient::{INITIAL_COVARIANCE, OnlineGradient};
pub use machine::{Controller, Phase};
pub use params::{ControllerParams, ParamError, SettleParams};
pub use plan::{
    ForceAction, StepInput, StepPlan, alternating_independent, plan_step, plan_step_along,
};
pub use quality::{GradientSource, MeasureKind, NoiseParams, OnlineParams, QualityParams};
pub use types::{Command, Event, Observation, QualityRecord, StepRecord, StopKind, StopReason};
