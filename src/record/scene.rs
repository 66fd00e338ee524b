//! What the run loop hands the recorder: the scene once, then one sample per control tick.

use crate::backend::{GroundTruthContact, ObjectState};
use crate::hand::JointVector;
use crate::tactile::{PadContact, TactileFrame};
use std::path::PathBuf;

/// A contact reported by the physics engine (ground truth, simulator only), paper world
/// frame: `point_mm`, unit `normal` from the pad toward the object, `force_n`.
pub type ContactSample = GroundTruthContact;

/// The object's geometry in its own body frame (the frame [`ObjectState`] poses), mm.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectVisual {
    /// A cylinder centred on the body origin.
    Cylinder {
        /// Radius, mm.
        radius_mm: f64,
        /// Length along the axis, mm.
        length_mm: f64,
        /// Axis direction in the body frame (need not be unit; zero means z).
        axis: [f64; 3],
    },
    /// An ellipsoid centred on the body origin, semi-axes along the body axes.
    Ellipsoid {
        /// Semi-axes (x, y, z), mm.
        semi_axes_mm: [f64; 3],
    },
    /// A sphere centred on the body origin.
    Sphere {
        /// Radius, mm.
        radius_mm: f64,
    },
    /// A box centred on the body origin, edges along the body axes.
    Box {
        /// Half edge lengths (x, y, z), mm.
        half_sizes_mm: [f64; 3],
    },
    /// The convex hull of these points (for example the two-curvature body's hull points).
    ConvexHull {
        /// Points in the body frame, mm.
        points_mm: Vec<[f64; 3]>,
    },
    /// A triangle mesh in the body frame.
    Mesh {
        /// Vertices, mm.
        vertices_mm: Vec<[f64; 3]>,
        /// Triangles as vertex indices (counter-clockwise seen from outside).
        triangles: Vec<[u32; 3]>,
    },
}

/// The static scene of a run, logged once.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSetup {
    /// The hand's URDF (`assets/sdh2.urdf`); its meshes are resolved relative to it.
    pub urdf_path: PathBuf,
    /// The object's geometry, if there is one.
    pub object: Option<ObjectVisual>,
    /// Coulomb friction coefficient between pads and object (friction cone half-angle
    /// `atan(mu)`).
    pub friction_coefficient: f64,
    /// Gravity in the paper's world frame, m/s^2 (drawn as an arrow; zero draws nothing).
    pub gravity_m_s2: [f64; 3],
}

/// Everything logged for one control tick, on the `sim_time` timeline.
#[derive(Debug, Clone, Copy)]
pub struct TickSample<'a> {
    /// Simulated (or hardware-clock) time since the run started, s.
    pub sim_time_s: f64,
    /// Measured joint positions, rad.
    pub joints: JointVector,
    /// Commanded joint positions, rad.
    pub targets: JointVector,
    /// The latest tactile frame.
    pub frame: &'a TactileFrame,
    /// Contacts sensed on the fingertip pads of f1 and f2 (matrices 1 and 5).
    pub pads: [PadContact; 2],
    /// The object's pose where the backend knows it.
    pub object: Option<ObjectState>,
    /// Ground-truth contacts from the physics engine (may be empty).
    pub solver_contacts: &'a [ContactSample],
}
