//! Safety as a wrapper: joint limits and a per-command step bound, for any backend.

use super::{BackendError, Disturbance, GroundTruth, GroundTruthContact, HandBackend, ObjectState};
use crate::hand::{Axis, JointLimits, JointVector};
use crate::tactile::{Imperfection, Matrix, TactileFrame};
use thiserror::Error;

/// The envelope every command must stay in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyLimits {
    /// Position limits.
    pub limits: JointLimits,
    /// Largest change of any axis target from one command to the next, rad.
    pub max_step_rad: f64,
}

impl SafetyLimits {
    /// SDH2 limits with a step bound in degrees.
    pub fn sdh2(max_step_deg: f64) -> Self {
        SafetyLimits {
            limits: JointLimits::sdh2(),
            max_step_rad: max_step_deg.to_radians(),
        }
    }
}

/// A command the wrapper refused to pass on.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SafetyError {
    /// A non-finite target.
    #[error("target for {axis} is not a finite number")]
    NonFinite {
        /// The axis.
        axis: Axis,
    },
}

/// Wraps any backend so that no target outside the limits, and no target further than the
/// step bound from the previous one, ever reaches it. Out-of-envelope targets are clamped
/// (limits) and rate-limited (step bound): a caller that keeps sending the same target gets
/// there in bounded steps. Non-finite targets are refused.
pub struct SafeHand<B> {
    inner: B,
    envelope: SafetyLimits,
    last_sent: Option<JointVector>,
}

impl<B: HandBackend> SafeHand<B> {
    /// Wrap `inner`. The effective limits are the intersection of the backend's and `envelope`'s.
    pub fn new(inner: B, mut envelope: SafetyLimits) -> Self {
        let own = inner.joint_limits();
        for a in Axis::ALL {
            let lo = envelope.limits.lower.get(a).max(own.lower.get(a));
            let hi = envelope.limits.upper.get(a).min(own.upper.get(a));
            envelope.limits.lower.set(a, lo);
            envelope.limits.upper.set(a, hi.max(lo));
        }
        SafeHand {
            inner,
            envelope,
            last_sent: None,
        }
    }

    /// The wrapped backend.
    pub fn inner(&self) -> &B {
        &self.inner
    }

    /// The wrapped backend, mutably.
    pub fn inner_mut(&mut self) -> &mut B {
        &mut self.inner
    }

    /// Unwrap.
    pub fn into_inner(self) -> B {
        self.inner
    }

    /// The envelope in force.
    pub fn envelope(&self) -> &SafetyLimits {
        &self.envelope
    }

    /// What `command_targets(targets)` would send now: clamped to the limits and at most one
    /// step from the previous command (or from the actual angles on the first command).
    pub fn filter(
        &self,
        targets: &JointVector,
        reference: &JointVector,
    ) -> Result<JointVector, SafetyError> {
        if let Some(axis) = Axis::ALL.into_iter().find(|&a| !targets.get(a).is_finite()) {
            return Err(SafetyError::NonFinite { axis });
        }
        let clamped = self.envelope.limits.clamp(targets);
        let from = self.envelope.limits.clamp(reference);
        let s = self.envelope.max_step_rad;
        let mut out = clamped;
        for a in Axis::ALL {
            let delta = (clamped.get(a) - from.get(a)).clamp(-s, s);
            out.set(a, from.get(a) + delta);
        }
        Ok(self.envelope.limits.clamp(&out))
    }
}

impl<B: HandBackend> HandBackend for SafeHand<B> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn joint_limits(&self) -> JointLimits {
        self.envelope.limits
    }
    fn read_joints(&mut self) -> Result<JointVector, BackendError> {
        self.inner.read_joints()
    }
    fn command_targets(&mut self, targets: &JointVector) -> Result<(), BackendError> {
        let reference = match self.last_sent {
            Some(q) => q,
            None => self.inner.read_joints()?,
        };
        let safe = self.filter(targets, &reference)?;
        self.inner.command_targets(&safe)?;
        self.last_sent = Some(safe);
        Ok(())
    }
    fn read_tactile(&mut self) -> Result<TactileFrame, BackendError> {
        self.inner.read_tactile()
    }
    fn advance(&mut self, dt_s: f64) -> Result<(), BackendError> {
        self.inner.advance(dt_s)
    }
    fn stop(&mut self) -> Result<(), BackendError> {
        self.inner.stop()
    }
    fn elapsed_s(&self) -> f64 {
        self.inner.elapsed_s()
    }
}

impl<B: HandBackend> GroundTruth for SafeHand<B> {
    fn object_state(&self) -> Option<ObjectState> {
        self.inner.object_state()
    }
    fn disturb(&mut self, d: Disturbance) -> Result<(), BackendError> {
        self.inner.disturb(d)
    }
    fn ground_truth_contacts(&self) -> Vec<GroundTruthContact> {
        self.inner.ground_truth_contacts()
    }
    fn strongest_imperfection(&self, matrix: Matrix) -> Option<(Imperfection, f64)> {
        self.inner.strongest_imperfection(matrix)
    }
}
