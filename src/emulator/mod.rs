//! The virtual SDH2: serves the joint and tactile protocols over TCP (and pseudo-terminals)
//! backed by the rapier simulation, reproduces the device behaviours of fact-sheet section 6
//! and what the vendor's SDHLibrary-CPP relies on (`docs/vendor-protocol.md`: a reply line for
//! every line, move durations that cover the axes' arrival, angles inside the limits), injects
//! faults on request, and reports every command it received.
//!
//! Each new joint-controller connection starts from the scenario's initial world (built again
//! by a [`HandFactory`]) unless `--keep-state`; without `--scenario` the world is the built-in
//! `scenarios/cylinder.toml`'s. Tactile frames carry the emulator's clock.

mod faults;
mod firmware;
mod kinematic;
mod probe;
mod report;
mod server;
mod tactile;

pub use faults::{FaultAction, FaultChannel, FaultInjector, FaultKind, FaultPlan};
pub use firmware::{
    ALIM_DEG_S2, FIRMWARE_VERSION, POSITION_TOLERANCE_DEG, SETTLE_S, VLIM_DEG_S, VirtualSdh,
};
pub use kinematic::KinematicHand;
pub use report::{CommandRecord, EmulatorReport, MAX_LOGGED, OutOfLimit};
pub use server::{
    EmulatorConfig, EmulatorHandle, HandFactory, PtyPaths, ServedState, spawn, spawn_with_factory,
};
pub use tactile::{PRESENCE_QUERY, PUSH_PERIOD_S};

use crate::backend::HandBackend;
use crate::hand::JointVector;
use crate::hand::{Finger, PadPart};
use crate::record::TickSample;
use crate::record::mcap::McapRecorder;
use crate::tactile::{ContactExtraction, Matrix, extract_contact};
use std::net::IpAddr;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use thiserror::Error;

/// Options of the virtual hand (`sdh2 emulate`'s flags, which `cli` fills in).
#[derive(Debug, Clone, PartialEq)]
pub struct EmulateOptions {
    /// Address to listen on (use a loopback address unless you mean to expose the hand).
    pub listen: IpAddr,
    /// TCP port of the joint controller (0 = any free port).
    pub sdh_port: u16,
    /// TCP port of the tactile controller (0 = any free port).
    pub dsa_port: u16,
    /// Scenario whose simulated world backs the virtual hand (default: the world of
    /// scenarios/cylinder.toml, built into the binary).
    pub scenario: Option<PathBuf>,
    /// Serve each new joint-controller client the world the previous one left (default: every
    /// connection starts from the scenario's initial state).
    pub keep_state: bool,
    /// Also serve both protocols on pseudo-terminals (prints the device paths; unix only).
    pub pty: bool,
    /// Use the physics-free kinematic hand instead of rapier (fast link tests).
    pub kinematic: bool,
    /// Inject this fault.
    pub fault: Option<FaultKind>,
    /// Which controller the fault hits.
    pub fault_channel: FaultChannel,
    /// Replies (or tactile packets) sent normally before the fault starts.
    pub fault_after: u64,
    /// How many replies the fault affects (default: all from then on).
    pub fault_count: Option<u64>,
    /// Seed of the fault's random choices.
    pub fault_seed: u64,
    /// Seconds before the tactile controller answers (the real one needs about 8).
    pub boot_delay_s: f64,
    /// Emit `@` debug lines like firmware before 0.0.3.1.
    pub debug_lines: bool,
    /// Simulated seconds per wall-clock second.
    pub time_scale: f64,
    /// Encoder error added to reported angles (+ on even, - on odd axes), deg.
    pub encoder_error_deg: f64,
    /// Stop after this many seconds (default: run until Ctrl-C).
    pub duration_s: Option<f64>,
    /// Record what the virtual hand serves (joints, tactile frames, `/tf`) as an MCAP file
    /// with ROS 2 message types, every 10 ms of its clock, stamped on that clock.
    pub mcap: Option<PathBuf>,
}

/// Why the emulator could not start.
#[derive(Debug, Error)]
pub enum EmulatorError {
    /// A port could not be bound.
    #[error("cannot listen on {addr}: {detail}")]
    Bind {
        /// The address.
        addr: String,
        /// Why.
        detail: String,
    },
    /// A pseudo-terminal could not be created.
    #[error("cannot create a pseudo-terminal: {detail}")]
    Pty {
        /// Why.
        detail: String,
    },
    /// A bad option.
    #[error("--{field} {detail}")]
    Config {
        /// The flag.
        field: &'static str,
        /// What is wrong.
        detail: String,
    },
    /// The scenario could not be loaded.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// The MCAP file could not be created (bad input) or written.
    #[error(transparent)]
    Mcap(#[from] crate::record::mcap::McapExportError),
    /// A controller did not answer the start-up probe.
    #[error("the virtual {device} on {addr} does not answer: {detail}")]
    NotAnswering {
        /// "joint controller" or "tactile controller".
        device: String,
        /// Its address.
        addr: String,
        /// Why.
        detail: String,
    },
    /// The simulation could not be built or failed.
    #[error("simulation: {detail}")]
    Simulation {
        /// Why.
        detail: String,
    },
}

impl EmulateOptions {
    /// A fault-free virtual hand in real time on 127.0.0.1 at any free ports, serving
    /// `scenario`'s world (`None`: the built-in cylinder), a fresh world per connection: the
    /// options tests and embedding programs start from.
    pub fn loopback(scenario: Option<PathBuf>) -> Self {
        EmulateOptions {
            listen: [127, 0, 0, 1].into(),
            sdh_port: 0,
            dsa_port: 0,
            scenario,
            keep_state: false,
            pty: false,
            kinematic: false,
            fault: None,
            fault_channel: FaultChannel::Sdh,
            fault_after: 0,
            fault_count: None,
            fault_seed: 1,
            boot_delay_s: 0.0,
            debug_lines: false,
            time_scale: 1.0,
            encoder_error_deg: 0.0,
            duration_s: None,
            mcap: None,
        }
    }

    /// The server configuration these options describe.
    pub fn config(&self) -> Result<EmulatorConfig, EmulatorError> {
        if let Some(d) = self.duration_s
            && !(d.is_finite() && d > 0.0)
        {
            return Err(EmulatorError::Config {
                field: "duration-s",
                detail: "must be positive".into(),
            });
        }
        Ok(EmulatorConfig {
            listen: self.listen,
            sdh_port: self.sdh_port,
            dsa_port: self.dsa_port,
            pty: self.pty,
            fault: self.fault.map(|kind| FaultPlan {
                kind,
                channel: self.fault_channel,
                after: self.fault_after,
                count: self.fault_count,
                seed: self.fault_seed,
            }),
            boot_delay_s: self.boot_delay_s,
            debug_lines: self.debug_lines,
            time_scale: self.time_scale,
            encoder_error_deg: self.encoder_error_deg,
            keep_state: self.keep_state,
            ..EmulatorConfig::default()
        })
    }

    /// The world behind the protocol: the scenario's (by default the built-in cylinder
    /// scenario's) simulator configuration and seed.
    fn sim_config(&self) -> Result<crate::sim::SimConfig, EmulatorError> {
        let s = match &self.scenario {
            Some(path) => crate::scenario::Scenario::load(path)?,
            None => crate::scenario::parse_scenario(
                DEFAULT_SCENARIO_TOML,
                std::path::Path::new(DEFAULT_SCENARIO_NAME),
            )?,
        };
        Ok(s.world.sim_config(s.seed))
    }

    /// The hand behind the protocol, in its initial state: the scenario's simulated world (or
    /// the kinematic hand at the scenario's initial joints with `--kinematic`).
    pub fn build_hand(&self) -> Result<Box<dyn HandBackend + Send>, EmulatorError> {
        let sim = self.sim_config()?;
        hand_from(&sim, self.kinematic)
    }

    /// A factory of fresh hands in the initial state (the scenario is read once).
    pub fn hand_factory(&self) -> Result<HandFactory, EmulatorError> {
        let sim = self.sim_config()?;
        let kinematic = self.kinematic;
        Ok(Box::new(move || hand_from(&sim, kinematic)))
    }
}

/// The scenario whose world `sdh2 emulate` serves without `--scenario` (the README's run).
const DEFAULT_SCENARIO_TOML: &str = include_str!("../../scenarios/cylinder.toml");
/// Its name in messages.
const DEFAULT_SCENARIO_NAME: &str = "scenarios/cylinder.toml (built in)";

fn hand_from(
    sim: &crate::sim::SimConfig,
    kinematic: bool,
) -> Result<Box<dyn HandBackend + Send>, EmulatorError> {
    if kinematic {
        return Ok(Box::new(KinematicHand::new(JointVector::from_deg(
            sim.initial_joints_deg,
        ))));
    }
    let hand = crate::sim::SimHand::new(sim).map_err(|e| EmulatorError::Simulation {
        detail: e.to_string(),
    })?;
    Ok(Box::new(hand))
}

/// `sdh2 emulate`: serve until Ctrl-C (or `--duration-s`), then print the report summary.
pub fn run(args: &EmulateOptions) -> Result<(), EmulatorError> {
    let config = args.config()?;
    // Created before anything is served, so that a bad path costs nothing.
    let mut mcap = match &args.mcap {
        Some(p) => Some(McapRecorder::create(p, &crate::model::urdf_path())?),
        None => None,
    };
    let handle = spawn_with_factory(config, args.hand_factory()?)?;
    if args.boot_delay_s > 0.0 {
        println!(
            "virtual SDH2: waiting {:.1} s for the tactile controller to boot",
            args.boot_delay_s
        );
    }
    // Printed once both controllers answer, so a client started on that line can connect.
    handle.wait_until_answering(Duration::from_secs_f64(args.boot_delay_s + 30.0))?;
    println!(
        "virtual SDH2: joint controller on {}, tactile controller on {}",
        handle.sdh_addr, handle.dsa_addr
    );
    if let Some(p) = &handle.pty {
        println!(
            "pseudo-terminals: --port {} --tactile-port {}",
            p.sdh, p.dsa
        );
    }
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = stop.clone();
    // If another handler is installed already, the emulator still ends on --duration-s.
    let _ = ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::Relaxed));
    let start = Instant::now();
    let limit = args.duration_s.map(Duration::from_secs_f64);
    let mut last_slot = None;
    let mut mcap_error = None;
    let mut result = Ok(());
    while !stop.load(std::sync::atomic::Ordering::Relaxed)
        && limit.is_none_or(|l| start.elapsed() < l)
    {
        if let Some(e) = handle.sim_error() {
            result = Err(EmulatorError::Simulation { detail: e });
            break;
        }
        match mcap.as_mut() {
            Some(m) if mcap_error.is_none() => {
                if let Err(e) = record_served(&handle, m, &mut last_slot) {
                    mcap_error = Some(e);
                }
                std::thread::sleep(Duration::from_millis(2));
            }
            _ => std::thread::sleep(Duration::from_millis(50)),
        }
    }
    let report = handle.shutdown();
    print_summary(&report);
    // The recording is closed (or its failure reported) after the report is printed.
    if let Some(e) = mcap_error {
        return Err(e);
    }
    if let Some(m) = mcap {
        let counts = m.finish()?;
        if let Some(p) = &args.mcap {
            let n: u64 = counts.values().sum();
            println!("mcap: {} ({n} messages)", p.display());
        }
    }
    result
}

/// MCAP sampling period of `sdh2 emulate --mcap`, s of the emulator's clock.
const MCAP_PERIOD_S: f64 = 0.01;

/// Log the served state once per `MCAP_PERIOD_S` slot of the emulator's clock (the first
/// poll in a slot not logged yet).
fn record_served(
    handle: &EmulatorHandle,
    m: &mut McapRecorder,
    last_slot: &mut Option<u64>,
) -> Result<(), EmulatorError> {
    let slot = |t: f64| (t / MCAP_PERIOD_S + 1e-6).floor() as u64;
    if last_slot.is_some_and(|l| slot(handle.time_s()) <= l) {
        return Ok(());
    }
    let s = handle.served().map_err(|e| EmulatorError::Simulation {
        detail: e.to_string(),
    })?;
    *last_slot = Some(slot(s.time_s));
    let extraction = ContactExtraction::default();
    let pads = Finger::BOTH.map(|f| {
        extract_contact(
            &s.frame,
            &Matrix::of(f, PadPart::Distal).layout(),
            &extraction,
        )
    });
    m.log_tick(&TickSample {
        sim_time_s: s.time_s,
        joints: s.joints,
        targets: s.targets,
        frame: &s.frame,
        pads,
        object: s.object,
        solver_contacts: &s.contacts,
    })?;
    Ok(())
}

fn print_summary(r: &EmulatorReport) {
    println!(
        "received {} joint commands, {} tactile packets; sent {} frames; {} faults injected",
        r.command_count, r.dsa_packets, r.frames_sent, r.faults_injected
    );
    println!(
        "connections: {} joint, {} tactile; {} started from a fresh world",
        r.connections[0], r.connections[1], r.resets
    );
    println!("out-of-limit targets received: {}", r.out_of_limit.len());
    println!(
        "largest target step: {:.3} deg; largest simulation lag: {:.3} s",
        r.max_target_step_deg, r.max_sim_lag_s
    );
    let last: Vec<&str> = r.last_commands(2).iter().map(|c| c.name.as_str()).collect();
    println!(
        "last commands: {} (stop and power-off: {})",
        last.join(", "),
        if r.ended_with_stop_and_power_off() {
            "yes"
        } else {
            "no"
        }
    );
}
