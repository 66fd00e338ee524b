//! One manipulation step of Algorithm 1 as a pure function: force regulation (Eq. 18),
//! independent finger toward 0 (Eq. 19-20, per joint), expected contacts (Eq. 21), follower
//! IK, and the friction, workspace and step-size checks.
//!
//! The algorithm runs on the *sensed* configuration, as the paper does: the joints the
//! encoders report and the barycentres the pads report. The SDH2's servos are stiff, so the
//! grasp force comes from the pads' compression: the sensed contacts (on the uncompressed
//! pad surfaces) sit inside the object by that compression, and the regulated distance d of
//! Eq. 18 shrinks or grows it.

use super::params::ControllerParams;
use super::types::StopReason;
use crate::grasp::{FrictionCheck, friction_check};
use crate::hand::{Finger, PlanarJoints};
use crate::kinematics::{Contact, IkError, fk, ik};

/// What the planner needs from step k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInput {
    /// Step index k.
    pub k: u32,
    /// The finger that moves toward 0 (the controller alternates it: see
    /// [`alternating_independent`]).
    pub independent: Finger,
    /// Sensed joints at step k, rad.
    pub joints: PlanarJoints,
    /// Sensed [cgx1, cgx2], mm.
    pub cgx_mm: [f64; 2],
    /// Sensed grasp force F_k, N.
    pub grasp_force_n: f64,
    /// Sensed contact distance d_k, mm.
    pub distance_mm: f64,
}

/// The force regulation decision of Eq. 18 (sign corrected).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ForceAction {
    /// F <= Fmin: d shrinks by lambda.
    Squeeze,
    /// Fmin < F < Fmax: d unchanged.
    Hold,
    /// F >= Fmax: d grows by lambda.
    Release,
}

/// The move planned for step k -> k+1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepPlan {
    /// New commanded joints, rad.
    pub targets: PlanarJoints,
    /// The finger that moved toward 0.
    pub independent: Finger,
    /// Force regulation decision.
    pub force_action: ForceAction,
    /// d_(k+1), mm.
    pub distance_mm: f64,
    /// Expected contacts [f1, f2].
    pub expected: [Contact; 2],
    /// Friction test at the expected contacts.
    pub friction: FrictionCheck,
}

/// Eq. 18 with the corrected sign.
pub fn force_action(p: &ControllerParams, force_n: f64) -> ForceAction {
    if force_n <= p.min_force_n {
        ForceAction::Squeeze
    } else if force_n >= p.max_force_n {
        ForceAction::Release
    } else {
        ForceAction::Hold
    }
}

fn toward_zero(theta: f64, step: f64) -> f64 {
    theta - theta.signum() * step.min(theta.abs())
}

/// The paper's role alternation: f1 is the independent finger on even k, f2 on odd k.
/// `shift` (0 or 1) swaps the roles from then on (the role-swap guard).
pub fn alternating_independent(k: u32, shift: u32) -> Finger {
    if (k + shift).is_multiple_of(2) {
        Finger::F1
    } else {
        Finger::F2
    }
}

/// Plan step k -> k+1 with the paper's independent step (each joint `joint_step_deg` toward
/// 0, Eq. 19-20), or say why the hand cannot move.
pub fn plan_step(p: &ControllerParams, input: &StepInput) -> Result<StepPlan, StopReason> {
    let step = p.joint_step_deg.to_radians();
    let (ip, id) = input.joints.finger(input.independent);
    plan_with_independent(
        p,
        input,
        (toward_zero(ip, step), toward_zero(id, step)),
        0.0,
    )
}

/// Plan step k -> k+1 with the independent finger stepping `step_deg` (the online
/// estimator's trust region; `joint_step_deg` otherwise) along `direction` = (proximal,
/// distal), any length (normalised here; a zero direction leaves the independent finger where
/// it is), and the contact distance of Eq. 18 shifted by `distance_offset_mm` on top of the
/// force regulation (the online estimator's squeeze dither; 0 for none). The rest is
/// Algorithm 1's, as in [`plan_step`].
pub fn plan_step_along(
    p: &ControllerParams,
    input: &StepInput,
    direction: [f64; 2],
    step_deg: f64,
    distance_offset_mm: f64,
) -> Result<StepPlan, StopReason> {
    let step = step_deg.to_radians();
    let (ip, id) = input.joints.finger(input.independent);
    let norm = direction[0].hypot(direction[1]);
    let (dp, dd) = if norm > 0.0 && norm.is_finite() {
        (step * direction[0] / norm, step * direction[1] / norm)
    } else {
        (0.0, 0.0)
    };
    let (np, nd) = (ip + dp, id + dd);
    let limit = std::f64::consts::FRAC_PI_2;
    if np.abs() > limit || nd.abs() > limit {
        // The workspace check of Algorithm 1, for the independent finger's own step.
        return Err(StopReason::UnreachableContact {
            finger: input.independent,
        });
    }
    plan_with_independent(p, input, (np, nd), distance_offset_mm)
}

/// The rest of the plan once the independent finger's new joints are chosen: force
/// regulation, expected contacts, follower IK, and the friction, workspace and step checks.
fn plan_with_independent(
    p: &ControllerParams,
    input: &StepInput,
    (ip, id): (f64, f64),
    distance_offset_mm: f64,
) -> Result<StepPlan, StopReason> {
    let ind = input.independent;
    let fol = ind.other();
    let action = force_action(p, input.grasp_force_n);
    let delta = match action {
        ForceAction::Squeeze => -p.lambda_mm,
        ForceAction::Hold => 0.0,
        ForceAction::Release => p.lambda_mm,
    };
    // Without an offset the sum is the paper's, to the bit.
    let d_next = if distance_offset_mm == 0.0 {
        (input.distance_mm + delta).max(0.0)
    } else {
        (input.distance_mm + delta + distance_offset_mm).max(0.0)
    };
    let cgx_ind = input.cgx_mm[ind.index()];
    let cgx_fol = input.cgx_mm[fol.index()];
    let lost = |finger| StopReason::ContactLost { finger };
    let p_ind = fk(ind, ip, id, cgx_ind).map_err(|_| lost(ind))?;
    let (fp, fd) = input.joints.finger(fol);
    let p_fol_now = fk(fol, fp, fd, cgx_fol).map_err(|_| lost(fol))?;

    // Eq. 21: the segment keeps pointing at the follower's old contact.
    let dir = p_fol_now.point - p_ind.point;
    let norm = dir.norm();
    if norm.is_nan() || norm <= 1e-9 {
        return Err(StopReason::UnreachableContact { finger: fol });
    }
    let target = p_ind.point + dir * (d_next / norm);
    let sol = ik(fol, target, cgx_fol).map_err(|e| match e {
        IkError::OffSurface(_) => lost(fol),
        _ => StopReason::UnreachableContact { finger: fol },
    })?;
    let step_deg = (sol.prox_rad - fp)
        .abs()
        .max((sol.dist_rad - fd).abs())
        .to_degrees();
    if step_deg > p.max_follower_step_deg {
        return Err(StopReason::FollowerStepTooLarge {
            finger: fol,
            step_deg,
            max_deg: p.max_follower_step_deg,
        });
    }
    let p_fol = fk(fol, sol.prox_rad, sol.dist_rad, cgx_fol).map_err(|_| lost(fol))?;

    let (c1, c2) = match ind {
        Finger::F1 => (p_ind, p_fol),
        Finger::F2 => (p_fol, p_ind),
    };
    let friction = friction_check(c1.point, c1.normal, c2.point, c2.normal, p.mu);
    if !friction.holds() {
        return Err(StopReason::FrictionLimit {
            beta1_deg: friction.beta1_rad.to_degrees(),
            beta2_deg: friction.beta2_rad.to_degrees(),
            alpha_deg: friction.alpha_rad.to_degrees(),
        });
    }
    let mut targets = input.joints;
    targets.set_finger(ind, ip, id);
    targets.set_finger(fol, sol.prox_rad, sol.dist_rad);
    Ok(StepPlan {
        targets,
        independent: ind,
        force_action: action,
        distance_mm: d_next,
        expected: [c1, c2],
        friction,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joints_step_toward_zero_without_overshoot() {
        let s = 0.5f64.to_radians();
        assert!((toward_zero(0.3, s) - (0.3 - s)).abs() < 1e-15);
        assert!((toward_zero(-0.3, s) - (-0.3 + s)).abs() < 1e-15);
        assert_eq!(toward_zero(0.001, s), 0.0);
        assert_eq!(toward_zero(0.0, s), 0.0);
    }

    #[test]
    fn force_band_decisions() {
        let p = ControllerParams::default();
        assert_eq!(force_action(&p, p.min_force_n), ForceAction::Squeeze);
        assert_eq!(
            force_action(&p, 0.5 * (p.min_force_n + p.max_force_n)),
            ForceAction::Hold
        );
        assert_eq!(force_action(&p, p.max_force_n), ForceAction::Release);
    }
}
