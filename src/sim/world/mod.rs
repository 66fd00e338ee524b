//! The rapier world of one run: the hand's palm and kinematic finger links, the fingertip
//! pads, the solver settings (`scene`), and the object inserted into it (`objects`).

mod objects;
mod scene;

pub(crate) use scene::{World, motor_of, rpy_deg, set_integration_parameters, vector};
