//! Typed, validated options of the simulated hand: physics, object, tactile pads.
//!
//! Every struct here is embedded as a TOML table in scenario files, so all of them reject
//! unknown fields and carry their unit in every field name. [`SimConfig::validate`] names the
//! offending field in its error (`object.mass_kg must be positive and finite, got -1`).
//!
//! - `sim_config`: [`SimConfig`], the whole.
//! - `physics`: [`PhysicsOptions`] and the servos' [`MotorOptions`].
//! - `pad`: the fingertip rubber ([`PadOptions`]) and the tactile image ([`TactileOptions`]).
//! - `object`: [`ObjectSpec`] and its [`ObjectShape`].
//! - `validate`: [`SimConfigError`] and the range checks.

mod object;
mod pad;
mod physics;
mod sim_config;
mod validate;

pub use object::{ObjectShape, ObjectSpec};
pub use pad::{PadOptions, PatchKernel, TactileOptions};
pub use physics::{MotorOptions, PhysicsOptions};
pub use sim_config::SimConfig;
pub use validate::SimConfigError;
