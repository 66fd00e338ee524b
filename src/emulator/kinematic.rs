//! A physics-free stand-in hand for fast link tests: joints follow their targets with a
//! first-order lag, and each finger's distal pad reports a blob once the finger closes.

use crate::backend::{BackendError, GroundTruth, HandBackend};
use crate::hand::{Axis, Finger, JointLimits, JointVector, PadPart};
use crate::tactile::{Matrix, TactileFrame};

/// Time constant of the joint lag, s.
const LAG_S: f64 = 0.02;
/// Proximal angle beyond which a finger "touches", deg.
const TOUCH_DEG: f64 = 10.0;

/// The kinematic hand.
#[derive(Debug, Clone)]
pub struct KinematicHand {
    q: JointVector,
    target: JointVector,
    time_s: f64,
}

impl KinematicHand {
    /// Start at `q0` (clamped to the SDH2 limits).
    pub fn new(q0: JointVector) -> Self {
        let q = JointLimits::sdh2().clamp(&q0);
        KinematicHand {
            q,
            target: q,
            time_s: 0.0,
        }
    }
}

/// No ground truth: a real hand's answers.
impl GroundTruth for KinematicHand {}

impl HandBackend for KinematicHand {
    fn name(&self) -> &'static str {
        "kinematic"
    }
    fn joint_limits(&self) -> JointLimits {
        JointLimits::sdh2()
    }
    fn read_joints(&mut self) -> Result<JointVector, BackendError> {
        Ok(self.q)
    }
    fn command_targets(&mut self, targets: &JointVector) -> Result<(), BackendError> {
        if !targets.is_finite() {
            return Err(BackendError::Simulation("non-finite target".into()));
        }
        self.target = JointLimits::sdh2().clamp(targets);
        Ok(())
    }
    fn read_tactile(&mut self) -> Result<TactileFrame, BackendError> {
        let mut f = TactileFrame {
            timestamp_ms: (self.time_s * 1000.0) as u32,
            ..TactileFrame::default()
        };
        for finger in Finger::BOTH {
            let closing = self.q.get(finger.axes().0).to_degrees() - TOUCH_DEG;
            let m = Matrix::of(finger, PadPart::Distal).layout();
            if closing > 0.0 {
                let v = (closing * 100.0).min(4095.0) as u16;
                for row in 6..9 {
                    for col in 2..4 {
                        f.matrix_mut(&m)[row * 6 + col] = v;
                    }
                }
            }
        }
        Ok(f)
    }
    fn advance(&mut self, dt_s: f64) -> Result<(), BackendError> {
        if !(dt_s.is_finite() && dt_s >= 0.0) {
            return Err(BackendError::Simulation("bad time step".into()));
        }
        let k = (dt_s / LAG_S).min(1.0);
        for a in Axis::ALL {
            let q = self.q.get(a);
            self.q.set(a, q + (self.target.get(a) - q) * k);
        }
        self.time_s += dt_s;
        Ok(())
    }
    fn stop(&mut self) -> Result<(), BackendError> {
        self.target = self.q;
        Ok(())
    }
    fn elapsed_s(&self) -> f64 {
        self.time_s
    }
}
