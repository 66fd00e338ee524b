//! The `sdh2` command line: argument types and one module per subcommand.

pub mod backends;
pub mod bench;
pub mod check;
pub mod emulate;
pub mod exit;
pub mod kin;
pub mod recording;
pub mod run;
pub mod sweep;
pub mod values;

pub use exit::{
    CliError, EXIT_BACKEND, EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, exit_status,
};

use clap::{Parser, Subcommand};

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
    Emulate(Box<emulate::EmulateArgs>),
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
