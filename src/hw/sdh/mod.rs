//! The SDH joint controller (fact sheet 2): pure ASCII and binary codecs, its enumerations,
//! and the typed link over any transport.

pub mod ascii;
pub mod binary;
pub mod link;
pub mod types;

pub use link::SdhLink;
pub use types::{AxisState, ControllerKind, VelocityProfile};
