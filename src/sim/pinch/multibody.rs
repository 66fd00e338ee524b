//! The rigid-pad pinch's fingers as rapier multibodies: pinch.xml's hinges with force-based
//! position servos, placed at the keyframe's angles.

use crate::sim::config::MotorOptions;
use rapier3d::prelude::*;

/// A finger joint: revolute about `axis` (unit, in the joint frame) at the joint frame
/// `frame1` of the parent body (the child's frame is the joint frame), limits in rad, no
/// contacts between the two links, and optionally a force-based position servo (gains and
/// torque limit of `motor`) with its first target, rad.
pub(super) fn finger_joint(
    frame1: Pose,
    axis: Vector,
    limits_rad: [f64; 2],
    motor: Option<(MotorOptions, f64)>,
) -> GenericJoint {
    let arc = Rotation::from_rotation_arc(Vector::X, axis);
    let mut frame1 = frame1;
    frame1.rotation = (frame1.rotation * arc).normalize();
    let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
        .local_frame1(frame1)
        .local_frame2(Pose::from_rotation(arc))
        .limits(
            JointAxis::AngX,
            [limits_rad[0] as f32, limits_rad[1] as f32],
        )
        .contacts_enabled(false);
    if let Some((m, target_rad)) = motor {
        builder = builder
            .motor_model(JointAxis::AngX, MotorModel::ForceBased)
            .motor_position(
                JointAxis::AngX,
                target_rad as f32,
                m.stiffness_nm_per_rad as f32,
                m.damping_nm_s_per_rad as f32,
            )
            .motor_max_force(JointAxis::AngX, m.max_torque_nm as f32);
    }
    builder.build()
}

/// Displace multibody joints from 0 to these angles (rad), then place the bodies of the
/// multibodies rooted at `roots` by forward kinematics.
pub(super) fn place_joints(
    pw: &mut PhysicsWorld,
    joints: &[(MultibodyJointHandle, f64)],
    roots: &[RigidBodyHandle],
) {
    let PhysicsWorld {
        multibody_joints,
        bodies,
        ..
    } = pw;
    for &(handle, q) in joints {
        if let Some((mb, link_id)) = multibody_joints.get_mut(handle) {
            let mut disp = vec![0.0f32; mb.ndofs()];
            if let Some(l) = mb.link(link_id)
                && let Some(d) = disp.get_mut(l.assembly_id())
            {
                *d = q as f32;
            }
            mb.apply_displacements(&disp);
        }
    }
    for root in roots {
        let Some(id) = multibody_joints.rigid_body_link(*root).map(|l| l.multibody) else {
            continue;
        };
        if let Some(mb) = multibody_joints.get_multibody_mut(id) {
            mb.forward_kinematics(bodies, true);
            mb.update_rigid_bodies(bodies, true);
        }
    }
}
