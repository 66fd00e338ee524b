//! The one model of the SDH2 that the simulator and the recorder read: the URDF (links,
//! joints, the base-axis mimic, collisions and visuals, meshes read through [`crate::mesh`]),
//! the palm-to-world transform, and forward kinematics in mm.

mod kinematics;
mod urdf;

pub use kinematics::{AxisDrive, WORLD_FROM_PALM_MM, world_from_palm_mm};
pub use urdf::{
    HandModel, JointModel, LinkModel, MimicModel, ModelError, PlacedShape, Primitive,
    SDH2_FINGERTIP_STL, SDH2_URDF, Visual, axis_joint_name, link_matrix,
};
