//! Test support shared by integration tests.
#![allow(dead_code)]
pub mod cli;
pub mod mcap;
pub mod poll;
pub mod rolling_circle;
pub mod svg;
