//! Opening a backend for a scenario: the one place where the command line reaches the
//! simulator or the hardware driver (`sdh2 run` and `sdh2 sweep` both come here).

use super::CliError;
use crate::backend::{HandBackend, SafeHand, SafetyLimits};
use crate::campaign::{BackendFactory, OpenFailure};
use crate::hw::{
    HardwareConfig, HardwareOption, HardwareOptions, HardwareOptionsError, Sdh2Hand, Sdh2Settings,
};
use crate::scenario::Scenario;
use crate::sim::SimHand;
use crate::tactile::ContactExtraction;

/// A backend, wrapped in the safety envelope, and the contact extraction that suits it.
pub type OpenedBackend = (Box<dyn HandBackend>, ContactExtraction);

/// Open the simulator (`hw` = None) or the real hand for `scenario` with `seed`. Errors are
/// prefixed with the backend's name.
pub fn open_backend(
    scenario: &Scenario,
    seed: u64,
    hw: Option<&HardwareConfig>,
) -> Result<OpenedBackend, String> {
    let safety = SafetyLimits::sdh2(scenario.control.max_target_step_deg);
    match hw {
        None => {
            let config = scenario.world.sim_config(seed);
            let hand = SimHand::new(&config).map_err(|e| format!("simulator: {e}"))?;
            let t = &config.tactile;
            let extraction = ContactExtraction {
                threshold: t.threshold_counts,
                newtons_per_count: t.newtons_per_count,
                min_cells: 1,
            };
            Ok((Box::new(SafeHand::new(hand, safety)), extraction))
        }
        Some(cfg) => {
            let h = &scenario.hardware;
            let settings = Sdh2Settings {
                move_current_a: h.current_limit_a,
                ..Sdh2Settings::default()
            };
            let hand =
                Sdh2Hand::connect_config(cfg, &settings).map_err(|e| format!("sdh2: {e}"))?;
            let extraction = ContactExtraction {
                threshold: h.threshold_counts,
                newtons_per_count: h.newtons_per_count,
                min_cells: 1,
            };
            Ok((Box::new(SafeHand::new(hand, safety)), extraction))
        }
    }
}

/// A fresh simulated hand for every campaign run (runs in parallel).
pub struct SimFactory;

impl BackendFactory for SimFactory {
    fn name(&self) -> &'static str {
        "sim"
    }
    fn parallel(&self) -> bool {
        true
    }
    fn open(&self, scenario: &Scenario) -> Result<OpenedBackend, OpenFailure> {
        open_backend(scenario, scenario.seed, None).map_err(|message| OpenFailure {
            message,
            fatal: false,
        })
    }
}

/// A new connection to one real (or virtual) SDH2 for every campaign run, one run at a
/// time. A hand that cannot be reached stops the campaign.
pub struct Sdh2Factory {
    /// How to reach it.
    pub config: HardwareConfig,
}

impl BackendFactory for Sdh2Factory {
    fn name(&self) -> &'static str {
        "sdh2"
    }
    fn parallel(&self) -> bool {
        false
    }
    fn open(&self, scenario: &Scenario) -> Result<OpenedBackend, OpenFailure> {
        open_backend(scenario, scenario.seed, Some(&self.config)).map_err(|message| OpenFailure {
            message,
            fatal: true,
        })
    }
}

/// How to reach the real SDH2 (flattened into `sdh2 run` and `sdh2 sweep`).
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct HardwareArgs {
    /// Serial device of the joint controller (RS232, 115200 8N1), e.g. /dev/ttyUSB0.
    #[arg(long, value_name = "DEV")]
    pub port: Option<String>,
    /// Serial device of the tactile controller (RS232 channel 2), e.g. /dev/ttyUSB1.
    #[arg(long, value_name = "DEV")]
    pub tactile_port: Option<String>,
    /// Host of an SDH2 on Ethernet: joint and tactile controller over TCP.
    #[arg(long, value_name = "HOST")]
    pub tcp: Option<String>,
    /// TCP port of the joint controller.
    #[arg(long, value_name = "N", default_value_t = 23)]
    pub sdh_port: u16,
    /// TCP port of the tactile controller.
    #[arg(long, value_name = "N", default_value_t = 13000)]
    pub dsa_port: u16,
    /// Timeout of every read from either controller, ms.
    #[arg(long, value_name = "MS", default_value_t = 1000)]
    pub read_timeout_ms: u64,
    /// How long to wait for the tactile controller to boot (about 8 s after power-up), s.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub tactile_boot_wait_s: f64,
}

impl HardwareArgs {
    /// The hardware backend's options these flags give.
    pub fn options(&self) -> HardwareOptions {
        HardwareOptions {
            port: self.port.clone(),
            tactile_port: self.tactile_port.clone(),
            tcp: self.tcp.clone(),
            sdh_port: self.sdh_port,
            dsa_port: self.dsa_port,
            read_timeout_ms: self.read_timeout_ms,
            tactile_boot_wait_s: self.tactile_boot_wait_s,
        }
    }

    /// The validated hardware configuration these flags give, or the usage error in the
    /// flags' words.
    pub fn config(&self) -> Result<HardwareConfig, CliError> {
        self.options()
            .validate()
            .map_err(|e| CliError::BadInput(flag_message(&e)))
    }
}

/// The flag of `sdh2 run` and `sdh2 sweep` that sets a hardware option.
pub const fn flag(option: HardwareOption) -> &'static str {
    match option {
        HardwareOption::Port => "--port",
        HardwareOption::TactilePort => "--tactile-port",
        HardwareOption::Tcp => "--tcp",
        HardwareOption::ReadTimeoutMs => "--read-timeout-ms",
        HardwareOption::TactileBootWaitS => "--tactile-boot-wait-s",
    }
}

/// A hardware-options error as the command line says it: by its flags.
fn flag_message(e: &HardwareOptionsError) -> String {
    let [port, tactile, tcp] = [
        HardwareOption::Port,
        HardwareOption::TactilePort,
        HardwareOption::Tcp,
    ]
    .map(flag);
    match e {
        HardwareOptionsError::NoConnection => {
            format!("the sdh2 backend needs {port} DEV and {tactile} DEV, or {tcp} HOST")
        }
        HardwareOptionsError::SerialAndTcp => {
            format!("{tcp} cannot be combined with {port} or {tactile}")
        }
        HardwareOptionsError::MissingSerialPort { missing } => format!(
            "serial connection needs both {port} (joint controller) and {tactile} (tactile \
             controller); missing {}",
            flag(*missing)
        ),
        HardwareOptionsError::SamePort { device } => format!(
            "{port} and {tactile} both name {device}; the SDH2 has two separate serial links"
        ),
        HardwareOptionsError::OutOfRange {
            option,
            min,
            max,
            got,
        } => format!(
            "{} must be between {min} and {max}, got {got}",
            flag(*option)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The messages name the flags, as they did when `hw` wrote them.
    #[test]
    fn hardware_errors_name_the_flags() {
        let args = |port: Option<&str>, tactile: Option<&str>, tcp: Option<&str>| HardwareArgs {
            port: port.map(str::to_owned),
            tactile_port: tactile.map(str::to_owned),
            tcp: tcp.map(str::to_owned),
            sdh_port: 23,
            dsa_port: 13000,
            read_timeout_ms: 1000,
            tactile_boot_wait_s: 10.0,
        };
        let message = |a: HardwareArgs| match a.config() {
            Err(CliError::BadInput(m)) => m,
            other => panic!("not bad input: {other:?}"),
        };
        assert_eq!(
            message(args(None, None, None)),
            "the sdh2 backend needs --port DEV and --tactile-port DEV, or --tcp HOST"
        );
        assert_eq!(
            message(args(Some("a"), None, Some("h"))),
            "--tcp cannot be combined with --port or --tactile-port"
        );
        assert_eq!(
            message(args(Some("a"), None, None)),
            "serial connection needs both --port (joint controller) and --tactile-port (tactile \
             controller); missing --tactile-port"
        );
        assert_eq!(
            message(args(Some("a"), Some("a"), None)),
            "--port and --tactile-port both name a; the SDH2 has two separate serial links"
        );
        let slow = HardwareArgs {
            read_timeout_ms: 0,
            ..args(None, None, Some("h"))
        };
        assert_eq!(
            message(slow),
            "--read-timeout-ms must be between 10 and 60000, got 0"
        );
        let boot = HardwareArgs {
            tactile_boot_wait_s: -1.0,
            ..args(None, None, Some("h"))
        };
        assert_eq!(
            message(boot),
            "--tactile-boot-wait-s must be between 0 and 120, got -1"
        );
        assert!(args(None, None, Some("h")).config().is_ok());
    }
}
