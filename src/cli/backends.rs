//! Opening a backend for a scenario: the one place where the command line reaches the
//! simulator or the hardware driver (`sdh2 run` and `sdh2 sweep` both come here).

use crate::backend::{HandBackend, SafeHand, SafetyLimits};
use crate::campaign::{BackendFactory, OpenFailure};
use crate::hw::{HardwareConfig, Sdh2Hand, Sdh2Settings};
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
