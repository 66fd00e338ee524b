//! The SDH as it looks: Schunk's visual meshes from ipa320/schunk_modular_robotics
//! (`schunk_description/meshes/sdh/`, Apache-2.0; see `assets/meshes/sdh/PROVENANCE.md`),
//! placed on our links. Visual only: collisions and the tactile pads stay the URDF's.
//!
//! Frames: the vendor's finger link frames are ours (origin on the joint axis, z along the
//! link, y the joint axis, x toward the pad; proximal joint 16.5 mm above the knuckle, distal
//! 86.5 mm above the proximal), and so are its knuckle frames once its palm is mapped to ours.
//! Only the palm differs: the vendor's palm origin is 57.5 mm below ours (its knuckle joints
//! sit at z = 74.5 mm, ours at 17 mm) and turned by 90 deg about z (its x is our -y: its
//! thumb sits at x = -38.11 mm, ours at y = +38.1 mm).

use super::urdf::{HandModel, ModelError};
use crate::mesh::parse_stl;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use std::path::Path;

/// One vendor mesh on one of our links.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VendorVisual {
    /// Our URDF link.
    pub link: &'static str,
    /// The mesh file, relative to `assets/`.
    pub file: &'static str,
    /// Pose of the mesh in the link frame: translation, mm.
    pub xyz_mm: [f64; 3],
    /// Pose of the mesh in the link frame: roll, pitch, yaw (URDF convention), rad.
    pub rpy_rad: [f64; 3],
}

const PALM: &str = "meshes/sdh/palm.stl";
const KNUCKLE: &str = "meshes/sdh/knuckle.stl";
const FINGER: &str = "meshes/sdh/finger.stl";
const FINGER_TIP: &str = "meshes/sdh/finger_tip.stl";

/// The embedded bytes of each vendor mesh file.
const FILES: [(&str, &[u8]); 4] = [
    (PALM, include_bytes!("../../assets/meshes/sdh/palm.stl")),
    (
        KNUCKLE,
        include_bytes!("../../assets/meshes/sdh/knuckle.stl"),
    ),
    (FINGER, include_bytes!("../../assets/meshes/sdh/finger.stl")),
    (
        FINGER_TIP,
        include_bytes!("../../assets/meshes/sdh/finger_tip.stl"),
    ),
];

const fn on(link: &'static str, file: &'static str) -> VendorVisual {
    VendorVisual {
        link,
        file,
        xyz_mm: [0.0; 3],
        rpy_rad: [0.0; 3],
    }
}

/// Every link's vendor mesh and its visual origin (see the module doc for the frames).
pub const VENDOR_VISUALS: [VendorVisual; 10] = [
    VendorVisual {
        link: "sdh_palm_link",
        file: PALM,
        xyz_mm: [0.0, 0.0, -57.5],
        rpy_rad: [0.0, 0.0, -std::f64::consts::FRAC_PI_2],
    },
    on("f1_knuckle_link", KNUCKLE),
    on("f1_proximal_link", FINGER),
    on("f1_distal_link", FINGER_TIP),
    on("f2_knuckle_link", KNUCKLE),
    on("f2_proximal_link", FINGER),
    on("f2_distal_link", FINGER_TIP),
    on("thumb_base_link", KNUCKLE),
    on("thumb_proximal_link", FINGER),
    on("thumb_distal_link", FINGER_TIP),
];

/// A vendor mesh placed on a link of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct VendorMesh {
    /// Index of the link in [`HandModel::links`].
    pub link: usize,
    /// The mesh file, relative to `assets/`.
    pub file: &'static str,
    /// Pose of the mesh in the link frame, mm.
    pub link_from_mesh_mm: Isometry3<f64>,
    /// The file's triangles, three corners each, in its unit (metres).
    pub triangles_m: Vec<[[f32; 3]; 3]>,
}

/// The vendor meshes of the links of `model` that [`VENDOR_VISUALS`] names (a model without
/// those links gets none).
pub fn vendor_meshes(model: &HandModel) -> Result<Vec<VendorMesh>, ModelError> {
    let mut out = Vec::new();
    for v in &VENDOR_VISUALS {
        let Some(link) = model.link(v.link) else {
            continue;
        };
        let bytes = FILES
            .iter()
            .find(|(f, _)| *f == v.file)
            .map(|(_, b)| *b)
            .ok_or_else(|| ModelError::MissingMesh {
                link: v.link.to_owned(),
                file: v.file.to_owned(),
            })?;
        let triangles_m =
            parse_stl(bytes, Path::new(v.file)).map_err(|source| ModelError::Mesh {
                file: v.file.to_owned(),
                source,
            })?;
        let [x, y, z] = v.xyz_mm;
        let [roll, pitch, yaw] = v.rpy_rad;
        out.push(VendorMesh {
            link,
            file: v.file,
            link_from_mesh_mm: Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_euler_angles(roll, pitch, yaw),
            ),
            triangles_m,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point3, Vector3};

    fn sdh2() -> HandModel {
        HandModel::sdh2().unwrap_or_else(|e| panic!("{e}"))
    }

    fn joint<'a>(model: &'a HandModel, name: &str) -> &'a crate::model::JointModel {
        model
            .joints
            .iter()
            .find(|j| j.name == name)
            .unwrap_or_else(|| panic!("no joint {name}"))
    }

    /// The vendor's joint origins (`schunk_description/urdf/sdh/sdh.urdf.xacro`, mm, in its
    /// palm frame) land on ours through the palm's visual origin.
    #[test]
    fn the_vendor_palm_maps_onto_ours() {
        let model = sdh2();
        let palm = VENDOR_VISUALS[0];
        assert_eq!(palm.link, "sdh_palm_link");
        let [x, y, z] = palm.xyz_mm;
        let [r, p, w] = palm.rpy_rad;
        let ours_from_vendor = Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r, p, w),
        );
        // (vendor joint, its origin, its yaw; our joint at the same place)
        let pi = std::f64::consts::PI;
        for (vendor, xyz, yaw, ours) in [
            (
                "sdh_knuckle_joint",
                [19.05, 33.0, 74.5],
                pi,
                "f2_base_joint",
            ),
            (
                "sdh_finger_21_joint",
                [19.05, -33.0, 74.5],
                pi,
                "base_joint",
            ),
            (
                "sdh_thumb_1_joint",
                [-38.11, 0.0, 74.5],
                0.0,
                "thumb_base_joint",
            ),
        ] {
            let j = joint(&model, ours).parent_from_joint_mm;
            let vendor_joint = Isometry3::from_parts(
                Translation3::from(Vector3::from(xyz)),
                UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
            );
            let mapped = ours_from_vendor * vendor_joint;
            let d = mapped.translation.vector - j.translation.vector;
            assert!(d.norm() < 0.05, "{vendor} -> {ours}: {d:?} mm");
            assert!(
                mapped.rotation.angle_to(&j.rotation) < 1e-6,
                "{vendor} -> {ours}"
            );
        }
    }

    /// The finger joints sit where the vendor's do in the parent link frame (16.5 mm and
    /// 86.5 mm along z, no rotation), so the finger meshes need no visual origin.
    #[test]
    fn finger_link_frames_are_the_vendors() {
        let model = sdh2();
        for finger in ["f1", "f2", "thumb"] {
            for (joint_name, z_mm) in [("proximal_joint", 16.5), ("distal_joint", 86.5)] {
                let j = joint(&model, &format!("{finger}_{joint_name}")).parent_from_joint_mm;
                let o = j * Point3::origin();
                assert!(
                    (o - Point3::new(0.0, 0.0, z_mm)).norm() < 1e-9,
                    "{finger} {o:?}"
                );
                assert!(j.rotation.angle() < 1e-12);
            }
        }
        for v in &VENDOR_VISUALS[1..] {
            assert_eq!((v.xyz_mm, v.rpy_rad), ([0.0; 3], [0.0; 3]), "{}", v.link);
        }
    }

    /// The pads are on the same side and at the same height: the largest link x of the
    /// vendor's finger and finger tip (their pad faces) is within 0.6 mm of our collision
    /// geometry's (the proximal box, the fingertip hull), and both stretch to -x behind.
    #[test]
    fn the_vendor_pads_face_ours() {
        let model = sdh2();
        let meshes = vendor_meshes(&model).unwrap_or_else(|e| panic!("{e}"));
        for link in ["f1_proximal_link", "thumb_distal_link"] {
            let li = model.link(link).expect("an SDH2 link");
            let mesh = meshes.iter().find(|m| m.link == li).expect("its mesh");
            let xs: Vec<f64> = mesh
                .triangles_m
                .iter()
                .flatten()
                .map(|v| f64::from(v[0]) * 1000.0)
                .collect();
            let vendor_max = xs.iter().copied().fold(f64::MIN, f64::max);
            let vendor_min = xs.iter().copied().fold(f64::MAX, f64::min);
            let ours_max = model.links[li]
                .collisions
                .iter()
                .map(|c| match &c.primitive {
                    crate::model::Primitive::Box { half_extents_mm } => {
                        c.link_from_shape_mm.translation.x + half_extents_mm[0]
                    }
                    crate::model::Primitive::ConvexMesh { vertices_mm, .. } => {
                        vertices_mm.iter().map(|v| v[0]).fold(f64::MIN, f64::max)
                    }
                    other => panic!("{link}: unexpected {other:?}"),
                })
                .fold(f64::MIN, f64::max);
            assert!(
                (vendor_max - ours_max).abs() < 0.6,
                "{link}: vendor pad at x = {vendor_max} mm, ours at {ours_max} mm"
            );
            assert!(
                vendor_min < -10.0,
                "{link}: vendor back at x = {vendor_min} mm"
            );
        }
    }

    #[test]
    fn every_link_of_the_sdh2_gets_its_mesh() {
        let model = sdh2();
        let meshes = vendor_meshes(&model).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(meshes.len(), model.links.len());
        for m in &meshes {
            assert!(m.triangles_m.len() > 100, "{}", m.file);
        }
    }
}
