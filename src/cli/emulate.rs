//! `sdh2 emulate`: serve a virtual SDH2 until Ctrl-C.

use super::{CliError, EXIT_OK};
use crate::emulator::{EmulateOptions, EmulatorError, FaultChannel, FaultKind};
use crate::record::mcap::McapExportError;
use clap::Args;
use std::net::IpAddr;
use std::path::PathBuf;

/// Serve the virtual hand; a bad configuration, scenario or MCAP path is bad input, any
/// other failure the backend's.
pub fn execute(args: &EmulateArgs) -> Result<u8, CliError> {
    crate::emulator::run(&args.options()).map_err(|e| {
        let bad_input = matches!(
            e,
            EmulatorError::Config { .. }
                | EmulatorError::Scenario(_)
                | EmulatorError::Mcap(McapExportError::Create { .. })
        );
        if bad_input {
            CliError::bad_input(e)
        } else {
            CliError::backend(e)
        }
    })?;
    Ok(EXIT_OK)
}

/// Options of `sdh2 emulate`.
#[derive(Debug, Clone, PartialEq, Args)]
pub struct EmulateArgs {
    /// Address to listen on (use a loopback address unless you mean to expose the hand).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
    pub listen: IpAddr,
    /// TCP port of the joint controller (0 = any free port).
    #[arg(long, value_name = "N", default_value_t = 23)]
    pub sdh_port: u16,
    /// TCP port of the tactile controller (0 = any free port).
    #[arg(long, value_name = "N", default_value_t = 13000)]
    pub dsa_port: u16,
    /// Scenario whose simulated world backs the virtual hand (default: the world of
    /// scenarios/cylinder.toml, built into the binary).
    #[arg(long, value_name = "PATH")]
    pub scenario: Option<PathBuf>,
    /// Serve each new joint-controller client the world the previous one left (default: every
    /// connection starts from the scenario's initial state).
    #[arg(long)]
    pub keep_state: bool,
    /// Also serve both protocols on pseudo-terminals (prints the device paths; unix only).
    #[arg(long)]
    pub pty: bool,
    /// Use the physics-free kinematic hand instead of rapier (fast link tests).
    #[arg(long)]
    pub kinematic: bool,
    /// Inject this fault.
    #[arg(long, value_enum, value_name = "KIND")]
    pub fault: Option<FaultKind>,
    /// Which controller the fault hits.
    #[arg(long, value_enum, default_value = "sdh")]
    pub fault_channel: FaultChannel,
    /// Replies (or tactile packets) sent normally before the fault starts.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub fault_after: u64,
    /// How many replies the fault affects (default: all from then on).
    #[arg(long, value_name = "N")]
    pub fault_count: Option<u64>,
    /// Seed of the fault's random choices.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub fault_seed: u64,
    /// Seconds before the tactile controller answers (the real one needs about 8).
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub boot_delay_s: f64,
    /// Emit `@` debug lines like firmware before 0.0.3.1.
    #[arg(long)]
    pub debug_lines: bool,
    /// Simulated seconds per wall-clock second.
    #[arg(long, value_name = "X", default_value_t = 1.0)]
    pub time_scale: f64,
    /// Encoder error added to reported angles (+ on even, - on odd axes), deg.
    #[arg(long, value_name = "DEG", default_value_t = 0.0)]
    pub encoder_error_deg: f64,
    /// Stop after this many seconds (default: run until Ctrl-C).
    #[arg(long, value_name = "S")]
    pub duration_s: Option<f64>,
    /// Record what the virtual hand serves (joints, tactile frames, `/tf`) as an MCAP file
    /// with ROS 2 message types, every 10 ms of its clock, stamped on that clock.
    #[arg(long, value_name = "FILE.mcap")]
    pub mcap: Option<PathBuf>,
}

impl EmulateArgs {
    /// The virtual hand's options these flags give.
    pub fn options(&self) -> EmulateOptions {
        EmulateOptions {
            listen: self.listen,
            sdh_port: self.sdh_port,
            dsa_port: self.dsa_port,
            scenario: self.scenario.clone(),
            keep_state: self.keep_state,
            pty: self.pty,
            kinematic: self.kinematic,
            fault: self.fault,
            fault_channel: self.fault_channel,
            fault_after: self.fault_after,
            fault_count: self.fault_count,
            fault_seed: self.fault_seed,
            boot_delay_s: self.boot_delay_s,
            debug_lines: self.debug_lines,
            time_scale: self.time_scale,
            encoder_error_deg: self.encoder_error_deg,
            duration_s: self.duration_s,
            mcap: self.mcap.clone(),
        }
    }
}
