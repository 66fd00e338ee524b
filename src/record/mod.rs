//! rerun recordings of a run: the hand from [`crate::model`], the object, contacts with friction
//! cones, fingertip tactile images, step and physics time series, and the viewer layout.

mod blueprint;
mod draw;
mod error;
pub mod mcap;
mod paths;
mod recorder;
mod scene;
mod setup;
mod sink;
mod tick;

pub use blueprint::blueprint;
pub use draw::{
    MIN_DISPLAY_FULL_SCALE, cell_rgba, display_full_scale, friction_cone_strips, tactile_counts,
    tactile_rgba,
};
pub use error::RecordError;
pub use recorder::{
    APPLICATION_ID, DEFAULT_TICK_INTERVAL_S, Recorder, SIM_TIME_TIMELINE, STEP_TIMELINE,
    recording_id,
};
pub use scene::{ContactSample, ObjectVisual, SceneSetup, TickSample};
pub use sink::{DEFAULT_CONNECT_URL, RerunSink};
