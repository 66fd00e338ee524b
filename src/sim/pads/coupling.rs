//! The pads on dynamic finger links: each loaded patch's linearised load handed to rapier's
//! solver as a soft joint between the pad's link and the object, so that the finger's
//! multibody, its servos and the pad's stiffness are solved together (implicitly). The
//! hand's links are posed by stiff axis drives, and there the implicit 6x6 step of
//! [`super::implicit`] with a kinematic pad is enough; a finger held by a soft servo moves
//! under the pad's reaction within the step, and coupling the two one step late makes the
//! finger and the object ring against the pad's stiffness (an explicit spring on masses near
//! 50 g is stable only below about 6 ms at 3 N/mm).
//!
//! The joint is rebuilt every step: its two frames coincide at the patch's stiffness centre
//! with x along the patch's mean normal, and each axis carries a force-based motor whose
//! spring and damper are the patch's (the sum of its samples' stiffness along that axis, and
//! about it for the rotations) and whose target gives the patch's force at the step's start.
//! rapier solves such a motor as an implicit spring-damper, ERP/CFM style, the discrete
//! spring of Drake's hydroelastic contact on a patch. The tangential and twist motors are
//! bounded by Coulomb's mu times the patch's normal force (and its p r integral for the
//! twist); a patch whose samples all slide carries its tangential force as a plain force.

use super::compliant::{CompliantPads, StepInput};
use crate::sim::units::Units;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

/// Below this stiffness (N/mm, N mm/rad) an axis carries no motor.
const NEGLIGIBLE: f64 = 1e-9;

/// One patch's load at the step's start, linearised about its stiffness centre: world frame,
/// mm, N, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PatchLoad {
    /// Index of the patch in the pads' list.
    pub patch: usize,
    /// The model link carrying the pad.
    pub link: usize,
    /// The joint's frame: origin at the stiffness centre, x along the patch's mean normal.
    pub frame_mm: Isometry3<f64>,
    /// Force on the object along the frame's axes, N.
    pub force_n: Vector3<f64>,
    /// Torque on the object about the frame's axes at its origin, N mm.
    pub torque_n_mm: Vector3<f64>,
    /// Stiffness along the axes, N/mm, and about them, N mm/rad.
    pub stiffness_lin: Vector3<f64>,
    pub stiffness_ang: Vector3<f64>,
    /// Damping along the axes, N s/mm, and about them, N mm s/rad.
    pub damping_lin: Vector3<f64>,
    pub damping_ang: Vector3<f64>,
    /// Coulomb's bound on the tangential force, N, and on the twist, N mm.
    pub friction_limit_n: f64,
    pub twist_limit_n_mm: f64,
}

/// A sample's stiffness (or damping) matrix: `t` across the normal `n` and `n` along it.
fn sample_matrix(n: &Vector3<f64>, along: f64, across: f64) -> Matrix3<f64> {
    Matrix3::identity() * across + n * n.transpose() * (along - across)
}

impl CompliantPads {
    /// Gather the loaded samples (as [`CompliantPads::step`] does) and return each loaded
    /// patch's linearised load, without stepping the object: the caller hands the loads to
    /// rapier. The patches' forces, points and sample forces are those at the step's start.
    pub fn loads(&mut self, pw: &PhysicsWorld, input: &StepInput<'_>) -> Vec<PatchLoad> {
        if !self.gather(pw, input) {
            return Vec::new();
        }
        let n = self.patches.len();
        // Per patch: sum of normal stiffness, stiffness-weighted point and normal.
        let mut k_sum = vec![0.0; n];
        let mut centre = vec![Vector3::zeros(); n];
        let mut normal = vec![Vector3::zeros(); n];
        for a in &self.active {
            let l = &a.loaded;
            let k = l.normal_stiffness_n_per_m;
            k_sum[a.patch] += k;
            centre[a.patch] += a.world_mm.coords * k;
            normal[a.patch] += l.normal * k;
            let fn0 = l.normal.dot(&l.force_n).max(0.0);
            let p = &mut self.patches[a.patch];
            p.sample_force_n[a.sample] = fn0;
            p.force_n += l.force_n;
        }
        let mut loads: Vec<PatchLoad> = Vec::new();
        for (pi, p) in self.patches.iter_mut().enumerate() {
            if k_sum[pi] <= 0.0 || normal[pi].norm() <= 0.0 {
                continue;
            }
            let c = Point3::from(centre[pi] / k_sum[pi]);
            p.point_mm = c;
            let e1 = normal[pi].normalize();
            let rot = UnitQuaternion::from_rotation_matrix(
                &Rotation3::rotation_between(&Vector3::x(), &e1).unwrap_or_else(|| {
                    Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
                }),
            );
            loads.push(PatchLoad {
                patch: pi,
                link: p.link,
                frame_mm: Isometry3::from_parts(c.coords.into(), rot),
                force_n: Vector3::zeros(),
                torque_n_mm: Vector3::zeros(),
                stiffness_lin: Vector3::zeros(),
                stiffness_ang: Vector3::zeros(),
                damping_lin: Vector3::zeros(),
                damping_ang: Vector3::zeros(),
                friction_limit_n: 0.0,
                twist_limit_n_mm: 0.0,
            });
        }
        for a in &self.active {
            let Some(load) = loads.iter_mut().find(|l| l.patch == a.patch) else {
                continue;
            };
            let l = &a.loaded;
            // Everything in the joint's frame, mm.
            let to_frame = load.frame_mm.rotation.inverse();
            let r = to_frame * (a.world_mm - load.frame_mm.translation.vector).coords;
            let nl = to_frame * l.normal;
            let f = to_frame * l.force_n;
            // N/m -> N/mm.
            let k = sample_matrix(
                &nl,
                l.normal_stiffness_n_per_m / 1000.0,
                l.tangent_stiffness_n_per_m / 1000.0,
            );
            let d = sample_matrix(
                &nl,
                l.normal_damping_n_s_per_m / 1000.0,
                l.tangent_damping_n_s_per_m / 1000.0,
            );
            load.force_n += f;
            load.torque_n_mm += r.cross(&f);
            for ax in 0..3 {
                let e = Vector3::ith(ax, 1.0);
                load.stiffness_lin[ax] += e.dot(&(k * e));
                load.damping_lin[ax] += e.dot(&(d * e));
                // A rotation about e moves the sample by e x r.
                let m = e.cross(&r);
                load.stiffness_ang[ax] += m.dot(&(k * m));
                load.damping_ang[ax] += m.dot(&(d * m));
            }
            let fn0 = nl.dot(&f).max(0.0);
            load.friction_limit_n += input.mu * fn0;
            load.twist_limit_n_mm += input.mu * fn0 * (r - nl * nl.dot(&r)).norm();
        }
        loads
    }
}

/// The rapier joint carrying `load` between the pad's link body (pose `link_mm`) and the
/// object (pose `object_mm`), in a world of unit `u`; `relative` is the object's velocity at
/// the frame's origin relative to the pad's, [linear mm/s; angular rad/s] in the frame's
/// axes. Returns the joint and the part of the force (N, world) that no motor can carry
/// (the tangential force of a patch sliding whole), for the caller to apply as a force.
///
/// rapier's force-based motor on an axis is, solved implicitly over the step h,
/// `f = k (target - x1) + (k h + d) v_target - d v1` with x1 = h v1 here (the frames coincide
/// at the start). The patch's linearised force is `f0 + d v0 - (k h + d) v1`, so the target
/// is `(f0 + d v0) / k` with no target velocity. Stiffness in a world of length unit L is
/// N/m whatever L (force and length scale alike), damping N s/m, forces N per_m, torques and
/// rotational stiffness N m per_m^2.
pub(crate) fn joint_of(
    load: &PatchLoad,
    link_mm: &Isometry3<f64>,
    object_mm: &Isometry3<f64>,
    relative: &[Vector3<f64>; 2],
    u: Units,
) -> (GenericJoint, Vector3<f64>) {
    let mut joint = GenericJointBuilder::new(JointAxesMask::empty())
        .local_frame1(u.pose(&(link_mm.inverse() * load.frame_mm)))
        .local_frame2(u.pose(&(object_mm.inverse() * load.frame_mm)))
        .contacts_enabled(true)
        .build();
    let mut loose = Vector3::zeros();
    let axes = [
        (JointAxis::LinX, JointAxis::AngX),
        (JointAxis::LinY, JointAxis::AngY),
        (JointAxis::LinZ, JointAxis::AngZ),
    ];
    for (ax, (lin, ang)) in axes.into_iter().enumerate() {
        // Linear: N/mm -> N/m, N s/mm -> N s/m.
        let (f, k, d) = (
            load.force_n[ax],
            load.stiffness_lin[ax],
            load.damping_lin[ax],
        );
        if k > NEGLIGIBLE {
            let max = if ax == 0 {
                f32::MAX
            } else {
                (load.friction_limit_n * u.per_m()) as f32
            };
            let target_mm = (f + d * relative[0][ax]) / k;
            joint
                .set_motor_model(lin, MotorModel::ForceBased)
                .set_motor(
                    lin,
                    u.length(target_mm),
                    0.0,
                    (k * 1000.0) as f32,
                    (d * 1000.0) as f32,
                )
                .set_motor_max_force(lin, max);
        } else {
            loose[ax] = f;
        }
        // Angular: N mm/rad -> N m/rad.
        let (t, k, d) = (
            load.torque_n_mm[ax],
            load.stiffness_ang[ax],
            load.damping_ang[ax],
        );
        if k > NEGLIGIBLE {
            let max = if ax == 0 {
                u.torque(load.twist_limit_n_mm / 1000.0)
            } else {
                f32::MAX
            };
            joint
                .set_motor_model(ang, MotorModel::ForceBased)
                .set_motor(
                    ang,
                    ((t + d * relative[1][ax]) / k) as f32,
                    0.0,
                    u.torque(k / 1000.0),
                    u.torque(d / 1000.0),
                )
                .set_motor_max_force(ang, max);
        }
    }
    (joint, load.frame_mm.rotation * loose)
}
