//! Scenario files: typed, validated TOML that fully describes a run, and its expected outcome.

mod expect;
mod load;
mod schema;

#[cfg(test)]
pub(crate) use expect::unmet_examples;
pub use expect::{ExpectationCheck, QualitySeries, Unmet, check_expectation};
pub(crate) use load::locate;
pub use load::{ScenarioError, parse_scenario, scenario_from_table};
pub use schema::{
    Action, ControlOptions, Expectation, HardwareCalibration, SETTABLE_PARAMS, Scenario,
    ScriptedEvent, SettableParam, Trigger, WorldSpec, set_controller_param,
};
