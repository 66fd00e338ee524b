//! Forward kinematics of the [`HandModel`] in mm: which SDH axis drives each joint (mimic
//! joints included), the pose of every link, and the palm-to-world transform.

use super::urdf::HandModel;
use crate::hand::{JointVector, NUM_AXES};
use nalgebra::{Isometry3, Unit, UnitQuaternion};

/// Translation from the URDF palm frame to the paper's world frame, mm: f1's proximal joint
/// axis (palm (-33, -19.05, 33.5) with the base axis at 90 deg) becomes the origin; the axes
/// are the same (x toward f2, z along the stretched fingers, thumb at +y).
pub const WORLD_FROM_PALM_MM: [f64; 3] = [33.0, 19.05, -33.5];

/// [`WORLD_FROM_PALM_MM`] as a pose.
pub fn world_from_palm_mm() -> Isometry3<f64> {
    Isometry3::translation(
        WORLD_FROM_PALM_MM[0],
        WORLD_FROM_PALM_MM[1],
        WORLD_FROM_PALM_MM[2],
    )
}

/// How an SDH axis turns a revolute joint: `q = multiplier * q_axis + offset_rad`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisDrive {
    /// The driving axis, firmware index.
    pub axis: usize,
    /// Joint radians per axis radian (1 for the axis's own joint, the mimic multiplier for a
    /// follower).
    pub multiplier: f64,
    /// Offset, rad.
    pub offset_rad: f64,
}

impl HandModel {
    /// The SDH axis that drives joint `joint`: its own axis, or for a mimic joint its leader's
    /// axis with the mimic's multiplier and offset. `None` for a fixed joint and for a
    /// revolute joint that no axis drives (it stays at 0).
    pub fn axis_drive(&self, joint: usize) -> Option<AxisDrive> {
        let j = self.joints.get(joint)?;
        j.axis?;
        match (j.mimic, j.sdh_axis) {
            (Some(m), _) => self.joints[m.leader].sdh_axis.map(|a| AxisDrive {
                axis: a.index(),
                multiplier: m.multiplier,
                offset_rad: m.offset_rad,
            }),
            (None, Some(a)) => Some(AxisDrive {
                axis: a.index(),
                multiplier: 1.0,
                offset_rad: 0.0,
            }),
            (None, None) => None,
        }
    }

    /// Forward kinematics: with the root (palm) at `root_pose`, the pose of every link
    /// (indexed like [`HandModel::links`]) and of every joint frame before its motion
    /// (indexed like [`HandModel::joints`]) at the axis angles `axes_rad`, mm. Both slices
    /// must be as long as the model's lists; extra entries are left alone.
    pub fn forward_kinematics_mm(
        &self,
        root_pose: &Isometry3<f64>,
        axes_rad: &[f64; NUM_AXES],
        world_from_link: &mut [Isometry3<f64>],
        world_from_joint: &mut [Isometry3<f64>],
    ) {
        if let Some(root) = world_from_link.first_mut() {
            *root = *root_pose;
        }
        for (ji, j) in self.joints.iter().enumerate() {
            let (Some(parent), Some(slot)) = (
                world_from_link.get(j.parent).copied(),
                world_from_joint.get_mut(ji),
            ) else {
                continue;
            };
            let frame = parent * j.parent_from_joint_mm;
            *slot = frame;
            let pose = match j.axis {
                Some(axis) => {
                    let q = self
                        .axis_drive(ji)
                        .map_or(0.0, |d| d.multiplier * axes_rad[d.axis] + d.offset_rad);
                    frame * UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), q)
                }
                None => frame,
            };
            if let Some(child) = world_from_link.get_mut(j.child) {
                *child = pose;
            }
        }
    }

    /// Pose of every link in the palm frame at the joint positions `q`, mm.
    pub fn palm_from_links_mm(&self, q: &JointVector) -> Vec<Isometry3<f64>> {
        self.link_poses_mm(&Isometry3::identity(), q)
    }

    /// Pose of every link in the paper's world frame (see [`WORLD_FROM_PALM_MM`]) at the
    /// joint positions `q`, mm.
    pub fn world_from_links_mm(&self, q: &JointVector) -> Vec<Isometry3<f64>> {
        self.link_poses_mm(&world_from_palm_mm(), q)
    }

    fn link_poses_mm(&self, root_pose: &Isometry3<f64>, q: &JointVector) -> Vec<Isometry3<f64>> {
        let mut links = vec![Isometry3::identity(); self.links.len()];
        let mut joints = vec![Isometry3::identity(); self.joints.len()];
        self.forward_kinematics_mm(root_pose, &q.0, &mut links, &mut joints);
        links
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::Axis;
    use nalgebra::Vector3;

    fn sdh2() -> HandModel {
        HandModel::sdh2().unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn world_origin_is_f1_proximal_axis_at_base_90() {
        let model = sdh2();
        let mut q = JointVector::ZERO;
        q.set(Axis::Base, 90f64.to_radians());
        q.set(Axis::F1Proximal, 0.3);
        let poses = model.world_from_links_mm(&q);
        let link = |name: &str| poses[model.link(name).expect("a link of the SDH2 URDF")];
        assert!(link("f1_proximal_link").translation.vector.norm() < 1e-9);
        let f2 = link("f2_proximal_link").translation.vector;
        assert!((f2 - Vector3::new(66.0, 0.0, 0.0)).norm() < 1e-9, "{f2:?}");
    }

    #[test]
    fn the_base_mimic_mirrors_the_two_knuckles() {
        let model = sdh2();
        let mut q = JointVector::ZERO;
        q.set(Axis::Base, 0.4);
        let poses = model.palm_from_links_mm(&q);
        let yaw = |name: &str| {
            poses[model.link(name).expect("a link of the SDH2 URDF")]
                .rotation
                .euler_angles()
                .2
        };
        // Both knuckles are mounted at 90 deg; the base axis turns them in opposite senses.
        assert!((yaw("f1_knuckle_link") - (std::f64::consts::FRAC_PI_2 - 0.4)).abs() < 1e-9);
        assert!((yaw("f2_knuckle_link") - (std::f64::consts::FRAC_PI_2 + 0.4)).abs() < 1e-9);
        let f2_base = model
            .joints
            .iter()
            .position(|j| j.name == "f2_base_joint")
            .expect("the mimic joint");
        assert_eq!(
            model.axis_drive(f2_base),
            Some(AxisDrive {
                axis: Axis::Base.index(),
                multiplier: 1.0,
                offset_rad: 0.0
            })
        );
    }

    #[test]
    fn joint_frames_sit_on_their_parents() {
        let model = sdh2();
        let mut links = vec![Isometry3::identity(); model.links.len()];
        let mut joints = vec![Isometry3::identity(); model.joints.len()];
        let q = [0.5, 0.2, -0.3, 0.1, 0.4, -0.2, 0.6];
        model.forward_kinematics_mm(&world_from_palm_mm(), &q, &mut links, &mut joints);
        for (ji, j) in model.joints.iter().enumerate() {
            // A revolute joint turns about its own axis: the child keeps the joint's origin.
            let d = links[j.child].translation.vector - joints[ji].translation.vector;
            assert!(d.norm() < 1e-9, "{}: {d:?}", j.name);
        }
    }
}
