//! The one model of the SDH2 that the simulator and the recorder read: the URDF (links,
//! joints, the base-axis mimic, collisions and visuals, meshes read through [`crate::mesh`]),
//! the palm-to-world transform, forward kinematics in mm, and the vendor's visual meshes.

mod kinematics;
mod urdf;
mod vendor;

pub use kinematics::{AxisDrive, WORLD_FROM_PALM_MM, world_from_palm_mm};
pub use urdf::{
    HandModel, JointModel, LinkModel, MimicModel, ModelError, PlacedShape, Primitive,
    SDH2_FINGERTIP_STL, SDH2_URDF, Visual, axis_joint_name, link_matrix,
};
pub use vendor::{VENDOR_VISUALS, VendorMesh, VendorVisual, vendor_meshes};
