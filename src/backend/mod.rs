//! The one hand-backend trait that the simulator and the real SDH2 both implement, plus the
//! safety wrapper that works on any backend.

mod safety;

pub use safety::{SafeHand, SafetyError, SafetyLimits};

use crate::hand::{JointLimits, JointVector};
use crate::tactile::{Imperfection, Matrix, TactileFrame};
use thiserror::Error;

/// Which backend drives the hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    /// The rapier simulation of the SDH2 (default).
    Sim,
    /// A real SDH2 (or the virtual one from `sdh2 emulate`) over serial or TCP.
    Sdh2,
}

impl BackendKind {
    /// Name as written on the command line and in summaries.
    pub fn name(self) -> &'static str {
        match self {
            BackendKind::Sim => "sim",
            BackendKind::Sdh2 => "sdh2",
        }
    }
}

/// A failure of a backend: communication, device error, or a rejected request.
#[derive(Debug, Error)]
pub enum BackendError {
    /// Communication with the device failed (timeout, disconnect, corrupt data).
    #[error("communication with the {device} failed: {detail}")]
    Communication {
        /// "joint controller" or "tactile controller".
        device: &'static str,
        /// What went wrong.
        detail: String,
    },
    /// The device answered with an error.
    #[error("the {device} reported error {code} ({name}) to `{command}`")]
    Device {
        /// Which controller.
        device: &'static str,
        /// The command that failed.
        command: String,
        /// Numeric error code.
        code: u16,
        /// Its name.
        name: &'static str,
    },
    /// A command was refused by a safety check before it reached the device.
    #[error(transparent)]
    Safety(#[from] SafetyError),
    /// The backend cannot do what was asked (its name is the caller's to add).
    #[error("the backend does not support {what}")]
    Unsupported {
        /// The capability.
        what: &'static str,
    },
    /// The simulation failed (a body went non-finite, for example).
    #[error("simulation failed: {0}")]
    Simulation(String),
}

/// Ground truth about the manipulated object, where a backend knows it (the simulator).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectState {
    /// Object centre in the world frame of the paper (x0 toward f2, z0 along the stretched
    /// fingers, y0 completing a right-handed frame), mm.
    pub position_mm: [f64; 3],
    /// Orientation as a unit quaternion [x, y, z, w] in the same frame.
    pub orientation_xyzw: [f64; 4],
    /// Linear velocity, mm/s.
    pub velocity_mm_s: [f64; 3],
}

/// A contact the physics engine reports (simulator only; for plots, never for control).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundTruthContact {
    /// Tactile matrix of the pad.
    pub matrix: Matrix,
    /// Contact point, paper world frame, mm.
    pub point_mm: [f64; 3],
    /// Unit normal from the pad toward the object, paper world frame.
    pub normal: [f64; 3],
    /// Normal force, N.
    pub force_n: f64,
}

/// A push on the object, for scripted disturbances (simulator only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Disturbance {
    /// An impulse through the object's centre, N*s, in the paper's world frame.
    Impulse {
        /// The impulse vector.
        impulse_ns: [f64; 3],
    },
    /// A constant force through the centre for a duration, N.
    Force {
        /// The force vector.
        force_n: [f64; 3],
        /// How long it acts, s.
        duration_s: f64,
    },
}

/// The capabilities every hand has, real or simulated. All angles are radians, all 7 axes
/// always.
///
/// Time belongs to the caller: `advance` moves the backend forward by `dt_s` (the simulator
/// steps its physics, the hardware waits for the next control cycle). No backend type leaks
/// into this signature. What only a simulator knows or can do is [`GroundTruth`], which every
/// backend answers (a real hand with its defaults: nothing known, no disturbances), so the
/// runner and the recorders use it wherever there is one.
#[auto_impl::auto_impl(&mut, Box)]
pub trait HandBackend: GroundTruth {
    /// Short name ("sim", "sdh2").
    fn name(&self) -> &'static str;
    /// The position limits the backend enforces.
    fn joint_limits(&self) -> JointLimits;
    /// Actual joint angles of all 7 axes.
    fn read_joints(&mut self) -> Result<JointVector, BackendError>;
    /// Position targets for all 7 axes.
    fn command_targets(&mut self, targets: &JointVector) -> Result<(), BackendError>;
    /// The newest tactile frame (frames are held between sensor updates).
    fn read_tactile(&mut self) -> Result<TactileFrame, BackendError>;
    /// Let `dt_s` seconds pass (simulate them, or wait for them).
    fn advance(&mut self, dt_s: f64) -> Result<(), BackendError>;
    /// Stop all motion and power the axes off. Must be safe to call more than once.
    fn stop(&mut self) -> Result<(), BackendError>;
    /// Time elapsed on the backend's own clock since it was created, s.
    fn elapsed_s(&self) -> f64;
}

/// What a simulator knows and can do beyond the hand's capabilities: the object's ground
/// truth, the physics engine's contacts, the sensor model's imperfections, and disturbances.
/// For plots, recordings and explaining failures, never for control. The defaults are a real
/// hand's answers.
#[auto_impl::auto_impl(&mut, Box)]
pub trait GroundTruth {
    /// Ground truth of the object, if the backend knows it.
    fn object_state(&self) -> Option<ObjectState> {
        None
    }
    /// Apply a disturbance to the object, if the backend can.
    fn disturb(&mut self, _d: Disturbance) -> Result<(), BackendError> {
        Err(BackendError::Unsupported {
            what: "disturbances",
        })
    }
    /// The physics engine's contacts on the pads, if the backend has them.
    fn ground_truth_contacts(&self) -> Vec<GroundTruthContact> {
        Vec::new()
    }
    /// The simulated sensor imperfection that changed tactile matrix `matrix` the most in the
    /// last frame the sensor made, with the summed absolute change in counts (simulator only; for
    /// explaining failures, never for control).
    fn strongest_imperfection(&self, _matrix: Matrix) -> Option<(Imperfection, f64)> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand that stands still, with (`truth`) or without ground truth.
    struct Still {
        truth: bool,
    }

    impl HandBackend for Still {
        fn name(&self) -> &'static str {
            "still"
        }
        fn joint_limits(&self) -> JointLimits {
            JointLimits::sdh2()
        }
        fn read_joints(&mut self) -> Result<JointVector, BackendError> {
            Ok(JointVector::ZERO)
        }
        fn command_targets(&mut self, _: &JointVector) -> Result<(), BackendError> {
            Ok(())
        }
        fn read_tactile(&mut self) -> Result<TactileFrame, BackendError> {
            Ok(TactileFrame::default())
        }
        fn advance(&mut self, _: f64) -> Result<(), BackendError> {
            Ok(())
        }
        fn stop(&mut self) -> Result<(), BackendError> {
            Ok(())
        }
        fn elapsed_s(&self) -> f64 {
            0.0
        }
    }

    impl GroundTruth for Still {
        fn object_state(&self) -> Option<ObjectState> {
            self.truth.then_some(ObjectState {
                position_mm: [1.0, 2.0, 3.0],
                orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
                velocity_mm_s: [0.0; 3],
            })
        }
    }

    #[test]
    fn a_boxed_backend_forwards_both_capabilities() {
        let mut with: Box<dyn HandBackend> = Box::new(Still { truth: true });
        assert_eq!(with.name(), "still");
        assert_eq!(
            with.object_state().map(|o| o.position_mm),
            Some([1.0, 2.0, 3.0])
        );
        let without: Box<dyn HandBackend> = Box::new(Still { truth: false });
        assert_eq!(without.object_state(), None);
        // The defaults are a real hand's answers.
        assert!(with.ground_truth_contacts().is_empty());
        assert_eq!(with.strongest_imperfection(Matrix::F1Proximal), None);
        assert!(matches!(
            with.disturb(Disturbance::Impulse {
                impulse_ns: [0.0; 3]
            }),
            Err(BackendError::Unsupported {
                what: "disturbances"
            })
        ));
        let by_ref: &mut dyn HandBackend = &mut *with;
        assert!(by_ref.object_state().is_some());
    }
}
