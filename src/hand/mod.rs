//! The typed hand: SDH2 axes, joint vectors, limits, and the finger/pad naming table.

mod axes;

pub use axes::{
    Axis, Finger, JointLimits, JointVector, NUM_AXES, PadPart, PlanarJoint, PlanarJoints,
};
