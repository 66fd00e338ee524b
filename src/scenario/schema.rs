//! The scenario file's structure. Every table rejects unknown fields; units are in the names.

use crate::backend::BackendKind;
use crate::controller::ControllerParams;
use crate::sim::{ObjectSpec, PhysicsOptions, SimConfig, TactileOptions};
use serde::{Deserialize, Serialize};

/// A `u64` seed from a TOML integer (non-negative) or a decimal string.
fn seed_from_toml<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    struct SeedVisitor;
    impl serde::de::Visitor<'_> for SeedVisitor {
        type Value = u64;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("a non-negative integer, or a decimal string of one up to 2^64 - 1")
        }
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<u64, E> {
            Ok(v)
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<u64, E> {
            u64::try_from(v).map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(v), &self))
        }
        fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<u64, E> {
            v.trim()
                .parse()
                .map_err(|_| E::invalid_value(serde::de::Unexpected::Str(v), &self))
        }
    }
    d.deserialize_any(SeedVisitor)
}

/// One run, fully described.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, used in summaries and recordings.
    pub name: String,
    /// What this scenario reproduces or tests.
    pub description: String,
    /// Backend the scenario is written for (`--backend` overrides it).
    pub backend: BackendKind,
    /// Seed of every random process (tactile noise); `--seed` overrides it. An integer, or
    /// a decimal string for seeds above TOML's largest integer (2^63 - 1).
    #[serde(deserialize_with = "seed_from_toml")]
    pub seed: u64,
    /// Timing and safety of the control loop.
    pub control: ControlOptions,
    /// The simulated world: physics, object, tactile pads, gravity (the hand's pose).
    pub world: WorldSpec,
    /// Calibration used when the run is on the real hand.
    pub hardware: HardwareCalibration,
    /// Algorithm 1's parameters.
    pub controller: ControllerParams,
    /// What the run must achieve; CI asserts it.
    pub expect: Expectation,
    /// Scripted events on the step or sim-time timeline.
    #[serde(default)]
    pub events: Vec<ScriptedEvent>,
}

/// Control-loop timing and the safety envelope.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlOptions {
    /// One controller tick, s (the backend advances this much between ticks).
    pub period_s: f64,
    /// The run is cut off after this much backend time, s (no run can hang).
    pub max_time_s: f64,
    /// After the controller stops, keep holding this long before judging the grasp, s.
    pub hold_after_s: f64,
    /// Largest change of any axis target between two commands, deg (safety wrapper).
    pub max_target_step_deg: f64,
    /// The object counts as dropped when it falls further than this along gravity from
    /// where it was at step 0, mm (backends with ground truth), or when neither fingertip is
    /// in contact at the end.
    pub drop_distance_mm: f64,
}

/// The simulated world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// Gravity in the paper's world frame (x0 from f1 toward f2, z0 along the stretched
    /// fingers): this is how the hand's pose is given. m/s^2.
    pub gravity_m_s2: [f64; 3],
    /// Joint angles the simulated hand starts at (7 SDH axes, firmware order), deg.
    pub initial_joints_deg: [f64; 7],
    /// Solver and motors.
    pub physics: PhysicsOptions,
    /// The object.
    pub object: ObjectSpec,
    /// Tactile pads.
    pub tactile: TactileOptions,
}

impl WorldSpec {
    /// The simulator configuration for this world and seed.
    pub fn sim_config(&self, seed: u64) -> SimConfig {
        SimConfig {
            physics: self.physics.clone(),
            object: self.object.clone(),
            tactile: self.tactile,
            gravity_m_s2: self.gravity_m_s2,
            seed,
            initial_joints_deg: self.initial_joints_deg,
        }
    }
}

/// How tactile counts become newtons on the real hand (per-hand calibration).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HardwareCalibration {
    /// Newtons of normal force per count summed over the contact cells.
    pub newtons_per_count: f64,
    /// Cells at or below this value are noise, counts (factory: 300 distal).
    pub threshold_counts: u16,
    /// Motor current limit set on connect, A (0..1).
    pub current_limit_a: f64,
}

/// The outcome CI asserts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expectation {
    /// Accepted stop reasons (snake_case names, e.g. "quality_worsened", "step_limit").
    pub stop_reason: Vec<String>,
    /// Whether the object must still be held at the end (false: it must be dropped).
    pub object_held: bool,
    /// Fewest accepted manipulation steps.
    pub min_steps: Option<u32>,
    /// Most accepted manipulation steps.
    pub max_steps: Option<u32>,
    /// Smallest relative fall of Qc from step 0 to the last step, (Qc0 - QcN) / Qc0.
    pub min_qc_drop_fraction: Option<f64>,
    /// Every joint ends closer to 0 than it started (sum of |theta| over the four joints).
    pub joints_closer_to_zero: Option<bool>,
    /// Smallest relative fall of the driving quality measure (`[controller.quality]`) from
    /// step 0 to the last step, (Q0 - QN) / Q0.
    #[serde(default)]
    pub min_quality_improvement_fraction: Option<f64>,
}

/// When a scripted event fires.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Trigger {
    /// When this many manipulation steps have been accepted.
    Step(u32),
    /// At this backend time, s.
    TimeS(f64),
}

/// What a scripted event does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Action {
    /// The paper's stop signal.
    Stop,
    /// An impulse through the object's centre, N*s, paper world frame.
    Impulse {
        /// The impulse.
        impulse_ns: [f64; 3],
    },
    /// A force through the object's centre for a while, N.
    Force {
        /// The force.
        force_n: [f64; 3],
        /// How long, s.
        duration_s: f64,
    },
    /// Change one numeric controller parameter.
    SetParam {
        /// The parameter's name as in the `[controller]` table.
        name: String,
        /// Its new value.
        value: f64,
    },
}

/// One scripted event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptedEvent {
    /// When: `at = { step = 30 }` or `at = { time_s = 2.5 }`.
    pub at: Trigger,
    /// What.
    pub action: Action,
}

/// A numeric controller parameter that a `set_param` event may change; its snake_case name
/// is the field's name in the `[controller]` table.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Serialize,
    Deserialize,
    strum::EnumIter,
    strum::EnumString,
    strum::IntoStaticStr,
    strum::VariantNames,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum SettableParam {
    /// `desired_force_n`.
    DesiredForceN,
    /// `min_force_n`.
    MinForceN,
    /// `max_force_n`.
    MaxForceN,
    /// `lambda_mm`.
    LambdaMm,
    /// `joint_step_deg`.
    JointStepDeg,
    /// `mu`.
    Mu,
    /// `max_follower_step_deg`.
    MaxFollowerStepDeg,
    /// `qc_tolerance`.
    QcTolerance,
    /// `contact_min_force_n`.
    ContactMinForceN,
}

impl SettableParam {
    /// The field of `p` this parameter names.
    pub fn slot(self, p: &mut ControllerParams) -> &mut f64 {
        match self {
            SettableParam::DesiredForceN => &mut p.desired_force_n,
            SettableParam::MinForceN => &mut p.min_force_n,
            SettableParam::MaxForceN => &mut p.max_force_n,
            SettableParam::LambdaMm => &mut p.lambda_mm,
            SettableParam::JointStepDeg => &mut p.joint_step_deg,
            SettableParam::Mu => &mut p.mu,
            SettableParam::MaxFollowerStepDeg => &mut p.max_follower_step_deg,
            SettableParam::QcTolerance => &mut p.qc_tolerance,
            SettableParam::ContactMinForceN => &mut p.contact_min_force_n,
        }
    }
}

/// Set the parameter called `name` (a [`SettableParam`]) of `p` to `value`; false when no
/// settable parameter has that name.
pub fn set_controller_param(p: &mut ControllerParams, name: &str, value: f64) -> bool {
    let Ok(param) = name.parse::<SettableParam>() else {
        return false;
    };
    *param.slot(p) = value;
    true
}

/// The names `set_param` accepts (those of [`SettableParam`], in variant order).
pub const SETTABLE_PARAMS: &[&str] = <SettableParam as strum::VariantNames>::VARIANTS;

#[cfg(test)]
mod tests {
    use super::*;
    use strum::IntoEnumIterator;

    #[test]
    fn settable_names_round_trip_and_each_sets_its_own_field() {
        let params: Vec<SettableParam> = SettableParam::iter().collect();
        assert_eq!(params.len(), SETTABLE_PARAMS.len());
        for (k, name) in params.iter().zip(SETTABLE_PARAMS) {
            assert_eq!(<&str>::from(*k), *name);
            assert_eq!(name.parse::<SettableParam>().ok(), Some(*k));
            let json = serde_json::to_string(k).unwrap_or_default();
            assert_eq!(json, format!("\"{name}\""));
            let mut p = ControllerParams::default();
            assert!(set_controller_param(&mut p, name, 1234.5));
            for other in &params {
                let before = *other.slot(&mut ControllerParams::default());
                let v = *other.slot(&mut p);
                if other == k {
                    assert_eq!(v, 1234.5, "{name}");
                } else {
                    assert_eq!(v, before, "{name} changed {other:?}");
                }
            }
        }
        assert!(!set_controller_param(
            &mut ControllerParams::default(),
            "seed",
            1.0
        ));
    }

    #[test]
    fn settable_names_are_the_controller_table_fields() {
        assert_eq!(
            SETTABLE_PARAMS,
            [
                "desired_force_n",
                "min_force_n",
                "max_force_n",
                "lambda_mm",
                "joint_step_deg",
                "mu",
                "max_follower_step_deg",
                "qc_tolerance",
                "contact_min_force_n",
            ]
        );
        let table = toml::Value::try_from(ControllerParams::default()).ok();
        for name in SETTABLE_PARAMS {
            assert!(
                table.as_ref().and_then(|t| t.get(name)).is_some(),
                "`{name}` is not a [controller] field"
            );
        }
    }
}
