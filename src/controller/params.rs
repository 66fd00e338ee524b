//! Every constant of Algorithm 1, with the paper's values as defaults where it gives them.

use super::quality::QualityParams;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// When a commanded move counts as finished.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettleParams {
    /// Ticks to wait at least after a new command.
    pub min_ticks: u32,
    /// Ticks after which the move counts as finished regardless.
    pub max_ticks: u32,
    /// Largest joint change between two ticks that still counts as "at rest", degrees.
    pub tolerance_deg: f64,
}

impl Default for SettleParams {
    fn default() -> Self {
        SettleParams {
            min_ticks: 5,
            max_ticks: 60,
            tolerance_deg: 0.01,
        }
    }
}

/// Parameters of the controller. Forces in newtons, distances in mm, angles in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerParams {
    /// Fd: grasp force that ends the grasp phase (Eq. 15), N. The paper's "20 uN" is a typo.
    pub desired_force_n: f64,
    /// Fmin: at or below it the contact distance shrinks by lambda, N.
    pub min_force_n: f64,
    /// Fmax: at or above it the contact distance grows by lambda, N.
    pub max_force_n: f64,
    /// lambda: contact-distance adjustment per step (Eq. 18), mm. Paper: 1 mm.
    pub lambda_mm: f64,
    /// Independent-finger joint step toward 0 (Eq. 19-20), degrees. Paper: 0.5.
    pub joint_step_deg: f64,
    /// Friction coefficient for the friction-cone test. Paper: 0.4.
    pub mu: f64,
    /// Largest follower joint change accepted in one step, degrees (near-singular guard).
    pub max_follower_step_deg: f64,
    /// Largest number of accepted manipulation steps.
    pub max_steps: u32,
    /// Tolerance on "Qc worsened": Qc_k > Qc_(k-1) + this stops the run.
    pub qc_tolerance: f64,
    /// Guard against spurious worsening: when Qc_k > Qc_(k-1), wait for the hand to settle
    /// and sense again, up to this many times, and stop only if Qc is still worse. 0 is the
    /// paper's rule (stop on the first worse reading). Default 0.
    #[serde(default)]
    pub worsening_resenses: u32,
    /// Guard against a momentary empty tactile reading: when a pad reads no contact at a
    /// step, wait for the hand to settle and sense again, up to this many times, before
    /// stopping with `contact_lost`. 0 stops at once. Default 0.
    #[serde(default)]
    pub contact_loss_resenses: u32,
    /// Guard against a stop that only one role assignment causes: when the step planned
    /// with one finger independent worsens Qc, move back to the previous contacts and plan
    /// that step again with the other finger independent; stop only when both assignments
    /// worsen Qc in a row. `false` is the paper's rule (stop on the first worse step).
    /// Default false.
    #[serde(default)]
    pub swap_roles_on_worsening: bool,
    /// A pad with less force than this counts as not in contact; during the grasp each
    /// finger approaches until its pad reads this much, then both squeeze together, N.
    pub contact_min_force_n: f64,
    /// Wide-open pose [theta2, theta3, theta5, theta6] the grasp starts from, degrees.
    pub open_deg: [f64; 4],
    /// Closing increment of each joint target per tick during the grasp, degrees.
    pub close_step_deg: [f64; 4],
    /// Largest closing angle of any joint before the grasp counts as failed, degrees.
    pub close_limit_deg: f64,
    /// Base (axis 0) angle: 90 puts f1 and f2 face to face, degrees.
    pub base_deg: f64,
    /// Parked thumb [proximal, distal], degrees.
    pub thumb_park_deg: [f64; 2],
    /// Largest difference between open pose and actual joints that counts as "open", degrees.
    pub open_tolerance_deg: f64,
    /// When a move counts as finished.
    pub settle: SettleParams,
    /// The quality measure Algorithm 1 descends and where its gradient comes from
    /// (`[controller.quality]`). Default: the paper's `comfort` (Qc) with its analytic step.
    #[serde(default)]
    pub quality: QualityParams,
}

impl Default for ControllerParams {
    fn default() -> Self {
        ControllerParams {
            desired_force_n: 2.0,
            min_force_n: 1.5,
            max_force_n: 3.0,
            lambda_mm: 1.0,
            joint_step_deg: 0.5,
            mu: 0.4,
            max_follower_step_deg: 3.0,
            max_steps: 300,
            qc_tolerance: 0.0,
            worsening_resenses: 0,
            contact_loss_resenses: 0,
            swap_roles_on_worsening: false,
            contact_min_force_n: 0.05,
            open_deg: [-20.0, -20.0, -20.0, -20.0],
            close_step_deg: [0.05, 0.0, 0.05, 0.0],
            close_limit_deg: 85.0,
            base_deg: 90.0,
            thumb_park_deg: [-90.0, 0.0],
            open_tolerance_deg: 1.0,
            settle: SettleParams::default(),
            quality: QualityParams::default(),
        }
    }
}

/// A parameter value that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("controller parameter `{field}` {problem}")]
pub struct ParamError {
    /// The field name as written in a scenario file.
    pub field: &'static str,
    /// What is wrong with it.
    pub problem: String,
}

fn check(field: &'static str, v: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ParamError {
            field,
            problem: format!("must be a number in [{lo}, {hi}], got {v}"),
        })
    }
}

impl ControllerParams {
    /// Check every value for range and consistency.
    pub fn validate(&self) -> Result<(), ParamError> {
        check("desired_force_n", self.desired_force_n, 1e-6, 1000.0)?;
        check("min_force_n", self.min_force_n, 0.0, 1000.0)?;
        check("max_force_n", self.max_force_n, 0.0, 1000.0)?;
        if self.min_force_n >= self.max_force_n {
            return Err(ParamError {
                field: "min_force_n",
                problem: format!(
                    "must be below max_force_n ({} >= {})",
                    self.min_force_n, self.max_force_n
                ),
            });
        }
        check("lambda_mm", self.lambda_mm, 0.0, 20.0)?;
        check("joint_step_deg", self.joint_step_deg, 1e-6, 10.0)?;
        check("mu", self.mu, 0.0, 10.0)?;
        check(
            "max_follower_step_deg",
            self.max_follower_step_deg,
            1e-6,
            90.0,
        )?;
        if self.max_steps > 1_000_000 {
            return Err(ParamError {
                field: "max_steps",
                problem: format!("must be at most 1000000, got {}", self.max_steps),
            });
        }
        check("qc_tolerance", self.qc_tolerance, 0.0, 1.0)?;
        if self.contact_loss_resenses > 100 {
            return Err(ParamError {
                field: "contact_loss_resenses",
                problem: format!("must be at most 100, got {}", self.contact_loss_resenses),
            });
        }
        if self.worsening_resenses > 100 {
            return Err(ParamError {
                field: "worsening_resenses",
                problem: format!("must be at most 100, got {}", self.worsening_resenses),
            });
        }
        check("contact_min_force_n", self.contact_min_force_n, 0.0, 1000.0)?;
        for v in self.open_deg {
            check("open_deg", v, -90.0, 90.0)?;
        }
        for v in self.close_step_deg {
            check("close_step_deg", v, 0.0, 5.0)?;
        }
        if self.close_step_deg[0] + self.close_step_deg[1] <= 0.0
            || self.close_step_deg[2] + self.close_step_deg[3] <= 0.0
        {
            return Err(ParamError {
                field: "close_step_deg",
                problem: "must close each finger with at least one joint".into(),
            });
        }
        check("close_limit_deg", self.close_limit_deg, -90.0, 90.0)?;
        check("base_deg", self.base_deg, 0.0, 90.0)?;
        for v in self.thumb_park_deg {
            check("thumb_park_deg", v, -90.0, 90.0)?;
        }
        check("open_tolerance_deg", self.open_tolerance_deg, 1e-6, 45.0)?;
        check("settle.tolerance_deg", self.settle.tolerance_deg, 0.0, 45.0)?;
        if self.settle.max_ticks < self.settle.min_ticks
            || self.settle.max_ticks == 0
            || self.settle.max_ticks > 1_000_000
        {
            return Err(ParamError {
                field: "settle.max_ticks",
                problem: format!(
                    "must be in [max(1, settle.min_ticks), 1000000], got {}",
                    self.settle.max_ticks
                ),
            });
        }
        self.quality
            .check_ranges()
            .map_err(|(field, problem)| ParamError { field, problem })?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_paper_values() {
        let p = ControllerParams::default();
        assert_eq!(p.validate(), Ok(()));
        assert_eq!((p.lambda_mm, p.joint_step_deg, p.mu), (1.0, 0.5, 0.4));
    }

    #[test]
    fn rejects_nan_and_inverted_band() {
        let p = ControllerParams {
            mu: f64::NAN,
            ..ControllerParams::default()
        };
        assert_eq!(p.validate().map_err(|e| e.field), Err("mu"));
        let p = ControllerParams {
            min_force_n: 4.0,
            max_force_n: 3.0,
            ..ControllerParams::default()
        };
        assert_eq!(p.validate().map_err(|e| e.field), Err("min_force_n"));
    }
}
