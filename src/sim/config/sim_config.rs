//! The whole simulated hand's options ([`SimConfig`]): physics, object, tactile pads, gravity,
//! seed and the initial joints.

use super::object::ObjectSpec;
use super::pad::TactileOptions;
use super::physics::PhysicsOptions;
use super::validate::{SimConfigError, check_range};
use serde::{Deserialize, Serialize};

/// Everything the simulated SDH2 needs. `Default` is a 30 mm cylinder held between the two
/// opposed fingers, gravity along -z0 (fingers pointing up), thumb parked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// Solver, motors and the object-release rule.
    pub physics: PhysicsOptions,
    /// The manipulated object.
    pub object: ObjectSpec,
    /// The tactile-pad model.
    pub tactile: TactileOptions,
    /// Gravity in the paper's world frame (x0 from f1 toward f2, z0 along the stretched
    /// fingers), m/s^2. Acts from t = 0; see [`PhysicsOptions::object_release_force_n`].
    pub gravity_m_s2: [f64; 3],
    /// Seed of the tactile noise (the physics itself is deterministic).
    pub seed: u64,
    /// Initial joint angles of the 7 SDH axes in firmware order, degrees. Axis 0 should be 90
    /// (the opposed-finger configuration of the paper).
    pub initial_joints_deg: [f64; 7],
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            physics: PhysicsOptions::default(),
            object: ObjectSpec::default(),
            tactile: TactileOptions::default(),
            gravity_m_s2: [0.0, 0.0, -9.81],
            seed: 1,
            // Wide open, thumb folded back out of the way.
            initial_joints_deg: [90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0],
        }
    }
}

impl SimConfig {
    /// Check every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), SimConfigError> {
        self.physics.validate()?;
        self.object.validate()?;
        self.tactile.validate()?;
        for (i, g) in self.gravity_m_s2.iter().enumerate() {
            check_range(
                &format!("gravity_m_s2[{i}]"),
                *g,
                -100.0,
                100.0,
                "must be finite and within +-100 m/s^2",
            )?;
        }
        let lower = [0.0, -90.0, -90.0, -90.0, -90.0, -90.0, -90.0];
        for (i, q) in self.initial_joints_deg.iter().enumerate() {
            check_range(
                &format!("initial_joints_deg[{i}]"),
                *q,
                lower[i],
                90.0,
                "must be finite and inside the SDH2 joint limits (axis 0: 0..90, others -90..90 deg)",
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::config::{ObjectShape, TactileOptions};

    #[test]
    fn default_is_valid_and_round_trips_through_toml() {
        let c = SimConfig::default();
        assert_eq!(c.validate(), Ok(()));
        let text = toml::to_string(&c).unwrap_or_else(|e| panic!("{e}"));
        let back: SimConfig = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back, c);
    }

    #[test]
    fn errors_name_the_field() {
        let mut c = SimConfig::default();
        c.object.mass_kg = -1.0;
        let msg = c.validate().map_err(|e| e.to_string());
        assert_eq!(
            msg,
            Err(
                "object.mass_kg must be positive and finite (and not absurdly large), got -1"
                    .into()
            )
        );
        let mut c = SimConfig::default();
        c.physics.proximal_motor.max_torque_nm = f64::NAN;
        assert!(
            matches!(c.validate(), Err(SimConfigError::OutOfRange { field, .. }) if field == "physics.proximal_motor.max_torque_nm")
        );
        let mut c = SimConfig::default();
        c.initial_joints_deg[0] = -5.0;
        assert!(
            matches!(c.validate(), Err(SimConfigError::OutOfRange { field, .. }) if field == "initial_joints_deg[0]")
        );
    }

    #[test]
    fn unknown_fields_are_rejected() {
        let text = r#"kind = "cylinder"
radius_mm = 10.0
length_mm = 20.0
colour = "red"
"#;
        assert!(toml::from_str::<ObjectShape>(text).is_err());
        let ok = "kind = \"sphere\"\nradius_mm = 10.0\n";
        assert_eq!(
            toml::from_str::<ObjectShape>(ok).ok(),
            Some(ObjectShape::Sphere { radius_mm: 10.0 })
        );
        let text = "newtons_per_count = 0.001\nthreshold_counts = 10\nnoise_std_counts = 0.0\nframe_rate_hz = 30.0\npatch_kernel = \"cubic\"\nmax_surface_distance_mm = 3.0\nsensitivity = 0.5\n";
        assert!(toml::from_str::<TactileOptions>(text).is_err());
    }
}
