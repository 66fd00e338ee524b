//! Scenario files: typed, validated TOML that fully describes a run, and its expected outcome.

mod expect;
mod load;
mod schema;

pub use expect::{ExpectationCheck, check_expectation};
pub use load::{ScenarioError, parse_scenario};
pub use schema::{
    Action, ControlOptions, Expectation, HardwareCalibration, SETTABLE_PARAMS, Scenario,
    ScriptedEvent, Trigger, WorldSpec, set_controller_param,
};
