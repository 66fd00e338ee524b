//! Typed, validated options of the simulated hand: physics, object, tactile pads.
//!
//! Every struct here is embedded as a TOML table in scenario files, so all of them reject
//! unknown fields and carry their unit in every field name. [`SimConfig::validate`] names the
//! offending field in its error (`object.mass_kg must be positive and finite, got -1`).

use super::shapes::mesh_object::{LoadedMesh, MeshObjectError, load_object_mesh};
use crate::tactile::ImperfectionOptions;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A configuration value the simulator refuses.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimConfigError {
    /// One field is out of its admissible range.
    #[error("{field} {requirement}, got {value}")]
    OutOfRange {
        /// Dotted path of the field, e.g. `object.mass_kg`.
        field: String,
        /// What the field must satisfy, e.g. "must be positive and finite".
        requirement: &'static str,
        /// The value found, formatted.
        value: String,
    },
}

fn bad(
    field: impl Into<String>,
    requirement: &'static str,
    value: impl ToString,
) -> SimConfigError {
    SimConfigError::OutOfRange {
        field: field.into(),
        requirement,
        value: value.to_string(),
    }
}

/// `value` must be finite and inside `[lo, hi]` (with `lo > 0` this also means positive).
fn check_range(
    field: &str,
    value: f64,
    lo: f64,
    hi: f64,
    requirement: &'static str,
) -> Result<(), SimConfigError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(bad(field, requirement, value))
    }
}

fn check_positive(field: &str, value: f64, hi: f64) -> Result<(), SimConfigError> {
    if value.is_finite() && value > 0.0 && value <= hi {
        Ok(())
    } else {
        Err(bad(
            field,
            "must be positive and finite (and not absurdly large)",
            value,
        ))
    }
}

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

/// The rubber of a fingertip (distal) tactile pad, the simulator's compliant contact
/// (`sim::pads`): an elastic-foundation layer over the sensor cells whose pressure pushes the
/// object and is the tactile image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PadOptions {
    /// Normal stiffness of the pad at the reference contact (the paper's cylinder across the
    /// pad at the desired force), N/mm: it calibrates the layer's modulus.
    pub stiffness_n_per_mm: f64,
    /// Thickness of the rubber over the rigid core: past it the layer is much stiffer, mm.
    pub thickness_mm: f64,
    /// Mass of the pad (rubber and sensor) carried by its link, g.
    pub mass_g: f64,
    /// Hunt-Crossley dissipation of the compliant pad's layer, s/m: the damping of a sample is
    /// this times its elastic force (3 s/m: about 10 N*s/m at 3.3 N).
    /// Default 3.
    #[serde(default = "default_pad_dissipation")]
    pub dissipation_s_per_m: f64,
    /// Samples of the compliant pad's layer per cell and side (1 = one per cell, at the cell's
    /// centre). Default 1: the convergence study (`tests/sim_convergence.rs`) finds 2 or 3
    /// change no outcome.
    #[serde(default = "default_pad_samples")]
    pub samples_per_cell: usize,
}

fn default_pad_dissipation() -> f64 {
    PadOptions::SDH2.dissipation_s_per_m
}
fn default_pad_samples() -> usize {
    PadOptions::SDH2.samples_per_cell
}

impl PadOptions {
    /// The SDH2 fingertip pads (see ARCHITECTURE.md, "Actuators and pads", for where the
    /// numbers come from).
    pub const SDH2: PadOptions = PadOptions {
        stiffness_n_per_mm: 3.0,
        thickness_mm: 3.0,
        mass_g: 20.0,
        dissipation_s_per_m: 3.0,
        samples_per_cell: 1,
    };

    fn validate(&self) -> Result<(), SimConfigError> {
        check_positive(
            "physics.fingertip_pad.stiffness_n_per_mm",
            self.stiffness_n_per_mm,
            1e4,
        )?;
        check_range(
            "physics.fingertip_pad.thickness_mm",
            self.thickness_mm,
            0.1,
            10.0,
            "must be finite and within 0.1..10 mm",
        )?;
        check_range(
            "physics.fingertip_pad.mass_g",
            self.mass_g,
            0.1,
            100.0,
            "must be finite and within 0.1..100 g",
        )?;
        check_range(
            "physics.fingertip_pad.dissipation_s_per_m",
            self.dissipation_s_per_m,
            0.0,
            100.0,
            "must be finite and within 0..100 s/m",
        )?;
        check_range(
            "physics.fingertip_pad.samples_per_cell",
            self.samples_per_cell as f64,
            1.0,
            6.0,
            "must be a whole number within 1..6",
        )
    }
}

impl Default for PadOptions {
    fn default() -> Self {
        PadOptions::SDH2
    }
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

/// Shape of the manipulated object, in its own frame (see [`ObjectSpec`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectShape {
    /// A circular cylinder with its axis along the object's local y (with zero orientation:
    /// across the pads, perpendicular to the fingers' plane).
    Cylinder {
        /// Radius, mm.
        radius_mm: f64,
        /// Length along the axis, mm.
        length_mm: f64,
    },
    /// An ellipsoid with semi-axes along local x, y, z, exact in the physics (a closed-form
    /// support map; until December 2026 a convex hull with a `facet_deg` key, which is now
    /// refused as unknown).
    Ellipsoid {
        /// Semi-axes (x, y, z), mm.
        semi_axes_mm: [f64; 3],
    },
    /// The two-curvature body: a prism along local y whose cross-section in the fingers'
    /// plane is the convex hull of two circles (radius `radius_a_mm` at the object origin,
    /// `radius_b_mm` at `center_distance_mm` along local +z). Its sides have two different
    /// curvatures joined by flat tangent strips, so rolling it along the pads changes the
    /// contact curvature as in the paper's third object. Chosen because it is convex (rapier
    /// handles it as one hull) and every dimension has a plain meaning.
    TwoCurvature {
        /// Radius of the circle at the origin, mm.
        radius_a_mm: f64,
        /// Radius of the other circle, mm.
        radius_b_mm: f64,
        /// Distance between the two circle centres along local z, mm.
        center_distance_mm: f64,
        /// Length along local y, mm.
        length_mm: f64,
        /// Angular spacing of the hull's vertices around each circle, deg.
        facet_deg: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius, mm.
        radius_mm: f64,
    },
    /// A box with its edges along the local axes.
    Box {
        /// Edge lengths (x, y, z), mm.
        size_mm: [f64; 3],
    },
    /// A closed triangle mesh from a file (`sim::shapes::mesh_object`): binary or ASCII STL, or OBJ.
    /// Its coordinates times `mm_per_unit` are the object frame; the collider is its convex
    /// hull, or a convex decomposition (VHACD) with `decompose = true`; mass and inertia are
    /// the mesh's, scaled to `mass_kg`.
    Mesh {
        /// The file, relative to the scenario file (resolved when the scenario is loaded) or
        /// absolute.
        path: PathBuf,
        /// Millimetres per unit of the file's coordinates (1 for a file in mm, 1000 in m).
        mm_per_unit: f64,
        /// Collide with a convex decomposition instead of the convex hull (for a body that
        /// is not convex). Off when absent.
        #[serde(default)]
        decompose: bool,
        /// The prepared mesh, once loaded (not part of the file).
        #[serde(skip)]
        loaded: LoadedMesh,
    },
}

impl ObjectShape {
    /// A `mesh` shape for the file at `path` (load it with [`ObjectShape::load_mesh`]).
    pub fn mesh(path: impl Into<PathBuf>, mm_per_unit: f64, decompose: bool) -> ObjectShape {
        ObjectShape::Mesh {
            path: path.into(),
            mm_per_unit,
            decompose,
            loaded: LoadedMesh::default(),
        }
    }

    /// For a `mesh` shape: resolve a relative `path` against `base_dir` (a scenario file's
    /// folder) and read and prepare the mesh, unless that was done. Other shapes: nothing.
    pub fn load_mesh(&mut self, base_dir: &Path) -> Result<(), MeshObjectError> {
        if let ObjectShape::Mesh {
            path,
            mm_per_unit,
            decompose,
            loaded,
        } = self
            && loaded.0.is_none()
        {
            if path.is_relative() {
                *path = base_dir.join(&*path);
            }
            loaded.0 = Some(load_object_mesh(path, *mm_per_unit, *decompose)?);
        }
        Ok(())
    }

    fn validate(&self) -> Result<(), SimConfigError> {
        const MAX_MM: f64 = 500.0;
        let facet = |deg: f64| {
            check_range(
                "object.shape.facet_deg",
                deg,
                0.5,
                30.0,
                "must be within 0.5..30 deg",
            )
        };
        match *self {
            ObjectShape::Cylinder {
                radius_mm,
                length_mm,
            } => {
                check_positive("object.shape.radius_mm", radius_mm, MAX_MM)?;
                check_positive("object.shape.length_mm", length_mm, MAX_MM)
            }
            ObjectShape::Ellipsoid { semi_axes_mm } => {
                for (i, a) in semi_axes_mm.iter().enumerate() {
                    check_positive(&format!("object.shape.semi_axes_mm[{i}]"), *a, MAX_MM)?;
                }
                Ok(())
            }
            ObjectShape::TwoCurvature {
                radius_a_mm,
                radius_b_mm,
                center_distance_mm,
                length_mm,
                facet_deg,
            } => {
                check_positive("object.shape.radius_a_mm", radius_a_mm, MAX_MM)?;
                check_positive("object.shape.radius_b_mm", radius_b_mm, MAX_MM)?;
                check_positive("object.shape.length_mm", length_mm, MAX_MM)?;
                check_range(
                    "object.shape.center_distance_mm",
                    center_distance_mm,
                    0.0,
                    MAX_MM,
                    "must be finite and within 0..500 mm",
                )?;
                facet(facet_deg)
            }
            ObjectShape::Sphere { radius_mm } => {
                check_positive("object.shape.radius_mm", radius_mm, MAX_MM)
            }
            ObjectShape::Box { size_mm } => {
                for (i, a) in size_mm.iter().enumerate() {
                    check_positive(&format!("object.shape.size_mm[{i}]"), *a, MAX_MM)?;
                }
                Ok(())
            }
            ObjectShape::Mesh { mm_per_unit, .. } => check_range(
                "object.shape.mm_per_unit",
                mm_per_unit,
                1e-3,
                1e4,
                "must be finite and within 0.001..10000",
            ),
        }
    }
}

/// The manipulated object: shape, mass, friction and initial pose in the paper's world frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Shape and dimensions.
    pub shape: ObjectShape,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Coulomb friction coefficient of the pad/object pair (used on both sides).
    pub friction: f64,
    /// Initial position of the object frame's origin in the paper's world frame, mm.
    pub position_mm: [f64; 3],
    /// Initial orientation: roll, pitch, yaw about the world x0, y0, z0 axes (applied in that
    /// order, URDF convention), deg.
    pub orientation_rpy_deg: [f64; 3],
}

impl Default for ObjectSpec {
    fn default() -> Self {
        ObjectSpec {
            shape: ObjectShape::Cylinder {
                radius_mm: 15.0,
                length_mm: 60.0,
            },
            mass_kg: 0.05,
            friction: 0.7,
            position_mm: [33.0, 0.0, 112.0],
            orientation_rpy_deg: [0.0; 3],
        }
    }
}

impl ObjectSpec {
    /// Check every field.
    pub fn validate(&self) -> Result<(), SimConfigError> {
        self.shape.validate()?;
        check_positive("object.mass_kg", self.mass_kg, 20.0)?;
        check_range(
            "object.friction",
            self.friction,
            0.0,
            5.0,
            "must be finite and within 0..5",
        )?;
        for (i, p) in self.position_mm.iter().enumerate() {
            check_range(
                &format!("object.position_mm[{i}]"),
                *p,
                -1000.0,
                1000.0,
                "must be finite and within +-1000 mm",
            )?;
        }
        for (i, a) in self.orientation_rpy_deg.iter().enumerate() {
            check_range(
                &format!("object.orientation_rpy_deg[{i}]"),
                *a,
                -360.0,
                360.0,
                "must be finite and within +-360 deg",
            )?;
        }
        Ok(())
    }
}

/// How one solver contact's force on a rigid (proximal) pad is spread over the texels around
/// it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PatchKernel {
    /// Degree-1 B-spline (tent): up to 2 x 2 texels per contact.
    Bilinear,
    /// Degree-2 B-spline: up to 3 x 3 texels per contact.
    Quadratic,
    /// Degree-3 B-spline: up to 4 x 4 texels per contact.
    Cubic,
}

/// The tactile-pad model: sensitivity, threshold, noise and frame rate.
///
/// A fingertip pad's image is its compliant layer's pressure integrated over each cell (the
/// force the pad applies). A proximal pad is a rigid rapier collider: each solver contact's
/// normal force is spread with the B-spline `patch_kernel`, whose weights sum to one and
/// reproduce linear functions on the texel grid, so `tactile::extract_contact` with the same
/// `newtons_per_count` reads the force back, and an isolated contact away from the edges its
/// position (before threshold, noise and rounding).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TactileOptions {
    /// Calibration: newtons per count (use the same value in `ContactExtraction`).
    pub newtons_per_count: f64,
    /// Cells at or below this many counts read 0.
    pub threshold_counts: u16,
    /// Standard deviation of the Gaussian noise added to every active cell, counts.
    pub noise_std_counts: f64,
    /// Rate at which new frames appear; frames are held in between, Hz.
    pub frame_rate_hz: f64,
    /// Spread of one solver contact over the texels of a rigid (proximal) pad. Default
    /// quadratic.
    #[serde(default = "default_patch_kernel")]
    pub patch_kernel: PatchKernel,
    /// Solver contacts on a rigid pad further than this from its surface (inside or outside)
    /// are not sensed (contacts on the back or the sides of a link), mm. Default 6.
    #[serde(default = "default_max_surface_distance_mm")]
    pub max_surface_distance_mm: f64,
    /// How the pads differ from their load image (`[world.tactile.imperfections]`, see
    /// `tactile::ImperfectionOptions`); absent = none.
    #[serde(default, skip_serializing_if = "ImperfectionOptions::is_none")]
    pub imperfections: ImperfectionOptions,
}

fn default_patch_kernel() -> PatchKernel {
    PatchKernel::Quadratic
}
fn default_max_surface_distance_mm() -> f64 {
    6.0
}

impl Default for TactileOptions {
    fn default() -> Self {
        TactileOptions {
            newtons_per_count: 0.001,
            threshold_counts: 10,
            noise_std_counts: 2.0,
            frame_rate_hz: 30.0,
            patch_kernel: default_patch_kernel(),
            max_surface_distance_mm: default_max_surface_distance_mm(),
            imperfections: ImperfectionOptions::default(),
        }
    }
}

impl TactileOptions {
    /// Check every field.
    pub fn validate(&self) -> Result<(), SimConfigError> {
        check_positive("tactile.newtons_per_count", self.newtons_per_count, 1.0)?;
        if self.threshold_counts > crate::tactile::MAX_VALUE {
            return Err(bad(
                "tactile.threshold_counts",
                "must be at most 4095",
                self.threshold_counts,
            ));
        }
        check_range(
            "tactile.noise_std_counts",
            self.noise_std_counts,
            0.0,
            1000.0,
            "must be finite and within 0..1000",
        )?;
        check_positive("tactile.frame_rate_hz", self.frame_rate_hz, 1e5)?;
        check_positive(
            "tactile.max_surface_distance_mm",
            self.max_surface_distance_mm,
            50.0,
        )?;
        self.imperfections.validate().map_err(|e| {
            bad(
                format!("tactile.imperfections.{}", e.key),
                e.requirement,
                e.value,
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips_through_toml() {
        let c = SimConfig::default();
        assert_eq!(c.validate(), Ok(()));
        let text = toml::to_string(&c).unwrap_or_else(|e| panic!("{e}"));
        let back: SimConfig = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back, c);
    }

    /// The removed pad mechanisms' keys are refused with their names, not ignored.
    #[test]
    fn the_sprung_pads_keys_are_refused() {
        let pad = "stiffness_n_per_mm = 3.0\nthickness_mm = 3.0\nmass_g = 20.0\n";
        assert_eq!(
            toml::from_str::<PadOptions>(pad).ok(),
            Some(PadOptions::SDH2)
        );
        for old in ["strips = 3\n", "damping_n_s_per_m = 10.0\n"] {
            let e = toml::from_str::<PadOptions>(&format!("{pad}{old}"))
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            assert!(
                e.contains(old.split(' ').next().unwrap_or("?")),
                "{old}: {e}"
            );
        }
        let tactile = "newtons_per_count = 0.001\nthreshold_counts = 10\nnoise_std_counts = 0.0\nframe_rate_hz = 30.0\n";
        let t: TactileOptions = toml::from_str(tactile).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(t.patch_kernel, PatchKernel::Quadratic);
        let e = toml::from_str::<TactileOptions>(&format!("{tactile}patch_model = \"skin\"\n"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("patch_model"), "{e}");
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
