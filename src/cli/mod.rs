//! The `sdh2` command line: argument types and one module per subcommand.

pub mod backends;
pub mod bench;
pub mod check;
pub mod kin;
pub mod recording;
pub mod run;
pub mod sweep;

use clap::{Parser, Subcommand};

/// Exit status: the run met its expected outcome / the command succeeded.
pub const EXIT_OK: u8 = 0;
/// Exit status: the run did not meet its expected outcome (or IK found no answer).
pub const EXIT_FAILED: u8 = 1;
/// Exit status: bad input (usage, unreadable or invalid scenario).
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit status: backend failure (communication, simulation).
pub const EXIT_BACKEND: u8 = 3;

/// Tactile in-hand manipulation testbed for the Schunk SDH2.
#[derive(Debug, Parser)]
#[command(name = "sdh2", version, about, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario headless and judge it against its expected outcome.
    Run(Box<run::RunArgs>),
    /// Run a campaign: one scenario over randomized conditions, with a success-rate report.
    Sweep(Box<sweep::SweepArgs>),
    /// Validate scenario files without running them.
    Check(check::CheckArgs),
    /// Finger kinematics of the paper, for calibrating a real hand.
    #[command(subcommand)]
    Kin(kin::KinCommand),
    /// Serve a virtual SDH2 (joint and tactile protocols over TCP) backed by the simulator.
    Emulate(Box<crate::emulator::EmulateArgs>),
    /// Physics speed benchmarks (one JSON line).
    #[command(subcommand)]
    Bench(bench::BenchCommand),
}

/// Parse a finite f64 (rejects NaN and infinities with a clear message).
pub fn finite_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{s}` is not a finite number"))
    }
}
