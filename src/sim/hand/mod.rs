//! [`SimHand`]: the simulated SDH2 behind [`crate::backend::HandBackend`], plus read-only
//! inspection for recordings (link poses, object pose, ground-truth contacts).
//!
//! - `sim_hand`: the hand, its physics step and its tactile image, and the inspection.
//! - `backend_impl`: `HandBackend` and `GroundTruth` for it.
//! - `sim_error`: [`SimError`].

mod backend_impl;
mod sim_error;
mod sim_hand;

pub use sim_error::SimError;
pub use sim_hand::{LinkPose, SimHand, SolverContact, palm_to_world_mm};
