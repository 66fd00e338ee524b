//! The solver settings and the axis servos' gains and limits (`[world.physics]`).

use super::pad::PadOptions;
use super::validate::{SimConfigError, bad, check_positive, check_range};
use serde::{Deserialize, Serialize};

/// Gains and limits of one kind of joint servo: a stiff force-based PI position controller
/// (torque = stiffness * (error + integral_per_s * integral of the error) + damping * velocity
/// error, saturated at the current-limited torque) tracking a reference that moves toward the commanded angle with a trapezoidal
/// velocity profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorOptions {
    /// Torque per radian of position error, N*m/rad.
    pub stiffness_nm_per_rad: f64,
    /// Torque per rad/s of velocity error, N*m*s/rad.
    pub damping_nm_s_per_rad: f64,
    /// Torque at the vendor library's largest motor current (1 A), N*m; the limit in force
    /// is this times [`PhysicsOptions::current_limit_a`] (torque taken proportional to
    /// current).
    pub max_torque_nm: f64,
    /// Fastest the servo reference moves toward a commanded position, deg/s.
    pub velocity_limit_deg_s: f64,
    /// Largest acceleration of the servo reference, deg/s^2.
    pub acceleration_limit_deg_s2: f64,
    /// Integral gain of the position controller (the integral of the error, times this,
    /// offsets the target), 1/s; 0 = a plain PD servo.
    pub integral_per_s: f64,
}

impl MotorOptions {
    fn validate(&self, prefix: &str) -> Result<(), SimConfigError> {
        check_positive(
            &format!("{prefix}.stiffness_nm_per_rad"),
            self.stiffness_nm_per_rad,
            1e4,
        )?;
        check_range(
            &format!("{prefix}.damping_nm_s_per_rad"),
            self.damping_nm_s_per_rad,
            0.0,
            1e3,
            "must be finite and within 0..1000",
        )?;
        check_positive(&format!("{prefix}.max_torque_nm"), self.max_torque_nm, 1e3)?;
        check_positive(
            &format!("{prefix}.velocity_limit_deg_s"),
            self.velocity_limit_deg_s,
            1e4,
        )?;
        check_positive(
            &format!("{prefix}.acceleration_limit_deg_s2"),
            self.acceleration_limit_deg_s2,
            1e6,
        )?;
        check_range(
            &format!("{prefix}.integral_per_s"),
            self.integral_per_s,
            0.0,
            1e3,
            "must be finite and within 0..1000",
        )
    }

    /// The SDH2's base axis (axis 0).
    pub const SDH2_BASE: MotorOptions = MotorOptions {
        stiffness_nm_per_rad: 200.0,
        damping_nm_s_per_rad: 0.5,
        max_torque_nm: 2.1,
        velocity_limit_deg_s: 80.0,
        acceleration_limit_deg_s2: 5000.0,
        integral_per_s: 20.0,
    };
    /// The SDH2's proximal axes (1, 3, 5).
    pub const SDH2_PROXIMAL: MotorOptions = MotorOptions {
        stiffness_nm_per_rad: 150.0,
        damping_nm_s_per_rad: 0.8,
        max_torque_nm: 2.1,
        velocity_limit_deg_s: 100.0,
        acceleration_limit_deg_s2: 400.0,
        integral_per_s: 20.0,
    };
    /// The SDH2's distal axes (2, 4, 6).
    pub const SDH2_DISTAL: MotorOptions = MotorOptions {
        stiffness_nm_per_rad: 50.0,
        damping_nm_s_per_rad: 0.12,
        max_torque_nm: 1.4,
        velocity_limit_deg_s: 100.0,
        acceleration_limit_deg_s2: 1500.0,
        integral_per_s: 20.0,
    };
}

fn sdh2_base_motor() -> MotorOptions {
    MotorOptions::SDH2_BASE
}
fn sdh2_proximal_motor() -> MotorOptions {
    MotorOptions::SDH2_PROXIMAL
}
fn sdh2_distal_motor() -> MotorOptions {
    MotorOptions::SDH2_DISTAL
}
fn ros_current_limit_a() -> f64 {
    0.5
}

/// Solver settings, motors and the rule that lets go of the object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsOptions {
    /// Physics step, s. `advance` runs an integer number of these.
    pub dt_s: f64,
    /// Solver substeps per step (rapier's `num_solver_iterations`).
    pub substeps: usize,
    /// Axis 0 (shared base rotation). Default: [`MotorOptions::SDH2_BASE`].
    #[serde(default = "sdh2_base_motor")]
    pub base_motor: MotorOptions,
    /// Proximal axes 1, 3, 5. Default: [`MotorOptions::SDH2_PROXIMAL`].
    #[serde(default = "sdh2_proximal_motor")]
    pub proximal_motor: MotorOptions,
    /// Distal axes 2, 4, 6. Default: [`MotorOptions::SDH2_DISTAL`].
    #[serde(default = "sdh2_distal_motor")]
    pub distal_motor: MotorOptions,
    /// Motor current limit of every axis, A (the vendor library allows 0..1; the ROS driver
    /// enables the hand with 0.5 A). Default 0.5.
    #[serde(default = "ros_current_limit_a")]
    pub current_limit_a: f64,
    /// The fingertip pads' elastomer. Default: [`PadOptions::SDH2`].
    #[serde(default)]
    pub fingertip_pad: PadOptions,
    /// The object is a fixture (kinematic, it cannot fall) until the solver normal force on
    /// f1's pads and on f2's pads both reach this value, then it becomes dynamic for good.
    /// 0 makes it dynamic from t = 0. N.
    pub object_release_force_n: f64,
    /// Penetration the contact solver leaves uncorrected (rapier's allowed linear error), mm.
    pub allowed_penetration_mm: f64,
    /// Angular velocity damping of the object, 1/s (0 = none).
    pub object_angular_damping_per_s: f64,
}

impl Default for PhysicsOptions {
    fn default() -> Self {
        PhysicsOptions {
            dt_s: 0.002,
            substeps: 4,
            base_motor: MotorOptions::SDH2_BASE,
            proximal_motor: MotorOptions::SDH2_PROXIMAL,
            distal_motor: MotorOptions::SDH2_DISTAL,
            current_limit_a: ros_current_limit_a(),
            fingertip_pad: PadOptions::SDH2,
            object_release_force_n: 0.5,
            allowed_penetration_mm: 0.1,
            object_angular_damping_per_s: 0.5,
        }
    }
}

impl PhysicsOptions {
    /// Check every field.
    pub fn validate(&self) -> Result<(), SimConfigError> {
        check_range(
            "physics.dt_s",
            self.dt_s,
            1e-5,
            0.02,
            "must be finite and within 1e-5..0.02 s",
        )?;
        if !(1..=64).contains(&self.substeps) {
            return Err(bad(
                "physics.substeps",
                "must be within 1..64",
                self.substeps,
            ));
        }
        self.base_motor.validate("physics.base_motor")?;
        self.proximal_motor.validate("physics.proximal_motor")?;
        self.distal_motor.validate("physics.distal_motor")?;
        check_range(
            "physics.current_limit_a",
            self.current_limit_a,
            0.0,
            1.0,
            "must be finite and within 0..1 A (the vendor library's range)",
        )?;
        self.fingertip_pad.validate()?;
        check_range(
            "physics.object_release_force_n",
            self.object_release_force_n,
            0.0,
            100.0,
            "must be finite and within 0..100 N",
        )?;
        check_range(
            "physics.allowed_penetration_mm",
            self.allowed_penetration_mm,
            0.0,
            5.0,
            "must be finite and within 0..5 mm",
        )?;
        check_range(
            "physics.object_angular_damping_per_s",
            self.object_angular_damping_per_s,
            0.0,
            1e3,
            "must be finite and within 0..1000",
        )
    }
}
