//! The simulated SDH2 in rapier: URDF hand model, motor-driven multibody fingers, objects,
//! and tactile pads that produce frames in the real DSACON layout.
//!
//! Frames: rapier runs in the paper's world frame (metres inside, mm at this API). The URDF
//! palm frame maps to it by the translation [`WORLD_FROM_PALM_MM`] (see [`palm_to_world_mm`]).

mod config;
mod geometry;
mod hand;
mod model;
mod patch;
mod skin;
mod world;

pub use config::{
    MotorOptions, ObjectShape, ObjectSpec, PatchKernel, PatchModelKind, PhysicsOptions, SimConfig,
    SimConfigError, TactileOptions,
};
pub use geometry::{
    FINGERTIP_ARC_STEP_DEG, MeshError, PAD_HALF_WIDTH_MM, PROXIMAL_PAD_START_Z_MM,
    PROXIMAL_PAD_X_MM, TriMesh, fingertip_mesh, read_stl_vertices_mm, two_curvature_points_mm,
    write_stl_m,
};
pub use hand::{LinkPose, SimError, SimHand, SolverContact, VisualShape, palm_to_world_mm};
pub use model::{
    HandModel, JointModel, LinkModel, MimicModel, ModelError, PlacedShape, Primitive, SDH2_URDF,
    WORLD_FROM_PALM_MM, axis_joint_name, link_matrix,
};
pub use patch::{PadCoordinates, pad_coordinates, pad_point_link_mm};
