//! sdh2-testbed: tactile in-hand manipulation with the Schunk Dexterous Hand 2.
//!
//! Data flow: [`hand`] (typed axes) and [`kinematics`] (pure planar math) feed the
//! [`grasp`] measures (friction, comfort) and the pure [`controller`]; [`tactile`] turns
//! frames into contacts; [`backend`] is the one trait the simulator and the real hand
//! implement.
#![warn(missing_docs)]

pub mod backend;
pub mod campaign;
pub mod cli;
pub mod controller;
pub mod emulator;
pub mod grasp;
pub mod hand;
pub mod hw;
pub mod kinematics;
pub mod mesh;
pub mod model;
pub mod plot;
pub mod record;
pub mod runner;
pub mod scenario;
pub mod sim;
pub mod tactile;
