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

/// Where the shipped hand model's URDF lives (`assets/sdh2.urdf` in the crate's tree; the
/// recorders load it with its meshes beside it).
pub fn urdf_path() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join("sdh2.urdf")
}
