//! What the controller reads, what it returns, and why it stops.

use crate::hand::{Finger, JointVector, PlanarJoints};
use crate::kinematics::Vec2;
use crate::tactile::PadContact;
use serde::Serialize;
use std::fmt;

/// One tick's observation: the actual joints and the two fingertip pads' contacts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Actual joint angles of all 7 axes, rad.
    pub joints: JointVector,
    /// Fingertip contacts, [f1, f2], from `tactile::extract_contact`.
    pub pads: [PadContact; 2],
}

/// One tick's answer: targets for all 7 axes and what happened on this tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    /// Position targets, rad.
    pub targets: JointVector,
    /// Events of this tick, in order.
    pub events: Vec<Event>,
}

/// Something the driving loop may want to record.
#[derive(Debug, Clone, PartialEq)]
// One event per tick at most is built and it is consumed at once (never stored in bulk), so
// the step record travels unboxed: boxing it would cost an allocation per step for nothing.
#[allow(clippy::large_enum_variant)]
pub enum Event {
    /// The fingers reached the open pose; closing starts.
    Opened,
    /// The grasp phase ended with F >= Fd.
    Grasped {
        /// F = (F1 + F2) / 2, N.
        grasp_force_n: f64,
    },
    /// A manipulation step was sensed and accepted.
    StepAccepted(StepRecord),
    /// A step of the online gradient worsened the measure: the hand moves back to accepted
    /// step `k`'s contacts and plans that step again with the updated estimate and half the
    /// step (during the warm-up, or up to `max_explore_retries` times in a row).
    ExplorationUndone {
        /// The accepted step planned from again.
        k: u32,
        /// The driving measure's value at the undone step.
        rejected: f64,
    },
    /// The role-swap guard: the step from accepted step `k` worsened Qc (to `rejected_qc`);
    /// the hand moves back and plans it again with `independent` as the independent finger.
    RolesSwapped {
        /// The accepted step planned from again.
        k: u32,
        /// Qc of the rejected step.
        rejected_qc: f64,
        /// The independent finger of the new plan.
        independent: Finger,
    },
    /// The run stopped; the controller holds its last targets from now on.
    Stopped(StopReason),
}

/// The sensed state of one accepted manipulation step, and what was planned from it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepRecord {
    /// Step index k (0 = the initial grasp).
    pub k: u32,
    /// Comfort index of the sensed joints.
    pub qc: f64,
    /// Sensed [theta2, theta3, theta5, theta6], degrees.
    pub joints_deg: [f64; 4],
    /// Commanded [theta2, theta3, theta5, theta6] when sensed, degrees.
    pub targets_deg: [f64; 4],
    /// F = (F1 + F2) / 2, N.
    pub grasp_force_n: f64,
    /// Pad forces [F1, F2], N.
    pub pad_force_n: [f64; 2],
    /// Sensed [cgx1, cgx2], mm.
    pub cgx_mm: [f64; 2],
    /// Sensed contact points [P1, P2], world (x, z), mm.
    pub contacts_mm: [[f64; 2]; 2],
    /// Outward normals at [P1, P2], world.
    pub normals: [[f64; 2]; 2],
    /// d_k (Eq. 16) between the sensed contacts, mm: what the controller regulates.
    pub distance_mm: f64,
    /// The contact distance of the commanded joints (same cgx), mm: differs from
    /// `distance_mm` by what the servos fall short of their targets.
    pub commanded_distance_mm: f64,
    /// d_k as planned at step k-1 (d_(k-1) + delta_d of Eq. 18; d_0 at k = 0), mm.
    pub planned_distance_mm: f64,
    /// The quality measures at this step and the gradient the next step was planned with.
    pub quality: QualityRecord,
}

/// Every built-in measure at one step, and the driving measure's gradient.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct QualityRecord {
    /// The driving measure's value (equals `qc` under the default `comfort`).
    pub value: f64,
    /// [comfort, friction_margin, manipulability, joint_limit_distance] (the order of
    /// `grasp::BaseMeasure::ALL`).
    pub measures: [f64; 4],
    /// d Q / d (proximal, distal) of the step's independent finger, per rad, as the online
    /// estimator had it when planning the next step (`None` with an analytic gradient).
    pub gradient_estimate: Option<[f64; 2]>,
    /// The same from the measure's closed form, where it has one.
    pub gradient_true: Option<[f64; 2]>,
    /// The next step was planned by the online estimator, with its dither (every online
    /// step is; `false` with an analytic gradient).
    pub exploratory: bool,
}

impl StepRecord {
    pub(crate) fn contact(&self, f: Finger) -> Vec2 {
        let c = self.contacts_mm[f.index()];
        Vec2::new(c[0], c[1])
    }
}

/// Why the controller stopped. Every stop has one. [`StopKind`] is the same list without
/// the data; its snake_case names are those of scenario files and summaries.
#[derive(Debug, Clone, Copy, PartialEq, strum::EnumDiscriminants)]
#[strum_discriminants(
    name(StopKind),
    // The generated enum's documentation is StopReason's (one line above).
    allow(missing_docs),
    derive(
        Hash,
        PartialOrd,
        Ord,
        Serialize,
        serde::Deserialize,
        strum::EnumIter,
        strum::EnumString,
        strum::IntoStaticStr,
        strum::VariantNames
    ),
    serde(rename_all = "snake_case"),
    strum(serialize_all = "snake_case")
)]
pub enum StopReason {
    /// The driving quality measure (Qc by default) rose over the previous step; the fingers
    /// were moved back to the previous contacts.
    QualityWorsened {
        /// The measure's value at the last accepted step.
        previous_qc: f64,
        /// The worse value that was sensed.
        qc: f64,
        /// The driving measure's name (`comfort` = Qc).
        measure: &'static str,
    },
    /// The expected contacts would leave a friction cone.
    FrictionLimit {
        /// beta1, degrees.
        beta1_deg: f64,
        /// beta2, degrees.
        beta2_deg: f64,
        /// atan(mu), degrees.
        alpha_deg: f64,
    },
    /// The follower's expected contact is out of its workspace or joint limits.
    UnreachableContact {
        /// The follower.
        finger: Finger,
    },
    /// The follower would have to move one joint further than allowed in one step.
    FollowerStepTooLarge {
        /// The follower.
        finger: Finger,
        /// The step it would need, degrees.
        step_deg: f64,
        /// The bound, degrees.
        max_deg: f64,
    },
    /// A fingertip lost its contact during manipulation.
    ContactLost {
        /// The finger whose pad reads no contact.
        finger: Finger,
    },
    /// The step limit was reached.
    StepLimit {
        /// Accepted steps.
        steps: u32,
    },
    /// A stop was requested from outside (the paper's stop signal).
    StopRequested,
    /// The fingers closed to their limit without both pads reaching Fd.
    GraspFailed,
}

impl StopReason {
    /// Stable snake_case name, as used in scenario files and summaries.
    pub fn name(&self) -> &'static str {
        StopKind::from(self).into()
    }

    /// All names, for validating scenario files (those of [`StopKind`], in variant order).
    pub const NAMES: &'static [&'static str] = <StopKind as strum::VariantNames>::VARIANTS;
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::QualityWorsened {
                previous_qc,
                qc,
                measure,
            } => {
                let name = if *measure == "comfort" { "Qc" } else { measure };
                write!(
                    f,
                    "quality worsened ({name} {previous_qc:.5} -> {qc:.5}); moved back to the previous contacts"
                )
            }
            StopReason::FrictionLimit {
                beta1_deg,
                beta2_deg,
                alpha_deg,
            } => write!(
                f,
                "friction limit: beta1 = {beta1_deg:.2} deg, beta2 = {beta2_deg:.2} deg, cone half-angle {alpha_deg:.2} deg"
            ),
            StopReason::UnreachableContact { finger } => {
                write!(
                    f,
                    "the expected contact of {finger} is out of its workspace"
                )
            }
            StopReason::FollowerStepTooLarge {
                finger,
                step_deg,
                max_deg,
            } => write!(
                f,
                "follower {finger} would need a {step_deg:.2} deg joint step (limit {max_deg:.2} deg)"
            ),
            StopReason::ContactLost { finger } => write!(f, "{finger} lost its contact"),
            StopReason::StepLimit { steps } => write!(f, "step limit reached after {steps} steps"),
            StopReason::StopRequested => f.write_str("stop requested"),
            StopReason::GraspFailed => {
                f.write_str("the fingers closed without reaching the grasp force")
            }
        }
    }
}

/// Degrees of a planar joint vector.
pub(crate) fn deg4(q: &PlanarJoints) -> [f64; 4] {
    q.to_deg()
}

#[cfg(test)]
mod tests {
    use super::*;
    use strum::IntoEnumIterator;

    #[test]
    fn stop_names_round_trip_through_strum_and_serde() {
        let kinds: Vec<StopKind> = StopKind::iter().collect();
        assert_eq!(kinds.len(), StopReason::NAMES.len());
        for (k, name) in kinds.iter().zip(StopReason::NAMES) {
            assert_eq!(<&str>::from(*k), *name);
            assert_eq!(name.parse::<StopKind>().ok(), Some(*k));
            let json = serde_json::to_string(k).unwrap_or_default();
            assert_eq!(json, format!("\"{name}\""));
            assert_eq!(serde_json::from_str::<StopKind>(&json).ok(), Some(*k));
        }
        assert_eq!("time_limit".parse::<StopKind>().ok(), None);
    }

    #[test]
    fn stop_names_are_those_of_scenario_files() {
        let reasons = [
            StopReason::QualityWorsened {
                previous_qc: 0.1,
                qc: 0.2,
                measure: "comfort",
            },
            StopReason::FrictionLimit {
                beta1_deg: 1.0,
                beta2_deg: 2.0,
                alpha_deg: 3.0,
            },
            StopReason::UnreachableContact { finger: Finger::F1 },
            StopReason::FollowerStepTooLarge {
                finger: Finger::F2,
                step_deg: 3.0,
                max_deg: 2.0,
            },
            StopReason::ContactLost { finger: Finger::F1 },
            StopReason::StepLimit { steps: 4 },
            StopReason::StopRequested,
            StopReason::GraspFailed,
        ];
        let names: Vec<&str> = reasons.iter().map(StopReason::name).collect();
        let expected = [
            "quality_worsened",
            "friction_limit",
            "unreachable_contact",
            "follower_step_too_large",
            "contact_lost",
            "step_limit",
            "stop_requested",
            "grasp_failed",
        ];
        assert_eq!(names, expected);
        assert_eq!(StopReason::NAMES, expected);
    }
}
