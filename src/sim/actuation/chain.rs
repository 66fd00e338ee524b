//! The fingers as kinematic chains for the axis drives: the link poses at the axis angles (the
//! model's forward kinematics, mimic joints included), each axis's inertia, and the load the
//! contacts and the links' weight put on each axis. Pure math over the [`HandModel`], mm and
//! f64.

use super::drive::Drive;
use crate::hand::NUM_AXES;
use crate::model::{HandModel, world_from_palm_mm};
use crate::sim::contact::{PadCollider, RawContact};
use crate::sim::error::BuildError;
use crate::sim::units::Units;
use nalgebra::{Isometry3, Point3, Unit, Vector3};

/// A rapier (f32) vector as f64, same unit.
pub(crate) fn f64_vector(v: rapier3d::prelude::Vector) -> Vector3<f64> {
    Vector3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

/// Where a pad's mass sits on its fingertip link, mm (the middle of the pad face).
pub(crate) const PAD_CENTRE_MM: [f64; 3] = [14.8, 0.0, 35.0];

/// The fingers' kinematic state and the constant data behind it.
#[derive(Debug, Clone)]
pub(crate) struct Kinematics {
    /// World pose of each model link, mm.
    pub world_from_link: Vec<Isometry3<f64>>,
    /// World pose of each joint frame (before its motion), mm, from the last update.
    world_from_joint: Vec<Isometry3<f64>>,
    /// Each joint's world origin (mm) and unit axis, from the last update.
    joint_frames: Vec<(Point3<f64>, Vector3<f64>)>,
    /// The revolute joints from the palm to each link, palm first.
    chain: Vec<Vec<usize>>,
    /// The axis that drives each joint and the joint's angle per axis radian (mimic
    /// multiplier), with the mimic offset, rad.
    driven_by: Vec<Option<(usize, f64, f64)>>,
    /// Inertia about each axis (diagonal of the joint-space mass matrix at the start
    /// configuration), kg*m^2.
    pub axis_inertia_kg_m2: [f64; NUM_AXES],
    /// Mass of a fingertip pad (rubber and sensor), carried by its link, kg.
    pad_mass_kg: f64,
}

impl Kinematics {
    /// The chains of `model`, posed at the drives' angles.
    pub fn new(
        model: &HandModel,
        drives: &[Drive; NUM_AXES],
        pad_mass_kg: f64,
    ) -> Result<Kinematics, BuildError> {
        let n = model.links.len();
        let mut chain: Vec<Option<Vec<usize>>> = vec![None; n];
        chain[0] = Some(Vec::new());
        let mut driven_by = vec![None; model.joints.len()];
        for (ji, j) in model.joints.iter().enumerate() {
            let Some(mut c) = chain[j.parent].clone() else {
                return Err(BuildError::Joint(format!(
                    "joint `{}` comes before its parent link",
                    j.name
                )));
            };
            if j.axis.is_some() {
                c.push(ji);
                driven_by[ji] = model
                    .axis_drive(ji)
                    .map(|d| (d.axis, d.multiplier, d.offset_rad));
            }
            chain[j.child] = Some(c);
        }
        let chain = chain
            .into_iter()
            .enumerate()
            .map(|(i, c)| {
                c.ok_or_else(|| {
                    BuildError::Joint(format!("link `{}` is not attached", model.links[i].name))
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut kin = Kinematics {
            world_from_link: vec![Isometry3::identity(); n],
            world_from_joint: vec![Isometry3::identity(); model.joints.len()],
            joint_frames: vec![(Point3::origin(), Vector3::zeros()); model.joints.len()],
            chain,
            driven_by,
            axis_inertia_kg_m2: [0.0; NUM_AXES],
            pad_mass_kg,
        };
        kin.update(model, drives);
        kin.axis_inertia_kg_m2 = kin.inertia(model);
        Ok(kin)
    }

    /// Forward kinematics at the drives' angles (the model's), and the revolute joints'
    /// world origins and axes.
    pub fn update(&mut self, model: &HandModel, drives: &[Drive; NUM_AXES]) {
        let q = drives.each_ref().map(|d| d.q_rad);
        model.forward_kinematics_mm(
            &world_from_palm_mm(),
            &q,
            &mut self.world_from_link,
            &mut self.world_from_joint,
        );
        for (ji, j) in model.joints.iter().enumerate() {
            if let Some(axis) = j.axis {
                let frame = self.world_from_joint[ji];
                self.joint_frames[ji] = (
                    Point3::from(frame.translation.vector),
                    frame.rotation * axis,
                );
            }
        }
    }

    /// The diagonal of the joint-space mass matrix, per axis (a mimic joint counts with its
    /// multiplier squared), at the current pose, kg*m^2.
    fn inertia(&self, model: &HandModel) -> [f64; NUM_AXES] {
        let mut out = [0.0; NUM_AXES];
        for (li, link) in model.links.iter().enumerate() {
            let pose = self.world_from_link[li];
            let com = pose * Point3::from(link.com_mm);
            let rot = pose.rotation.to_rotation_matrix();
            let inertia = rot.matrix()
                * nalgebra::Matrix3::from_diagonal(&Vector3::from(link.inertia_kg_m2))
                * rot.matrix().transpose();
            let pad = link
                .has_fingertip_pad()
                .then(|| pose * Point3::from(PAD_CENTRE_MM));
            for &ji in &self.chain[li] {
                let (Some((axis, mult, _)), (o, a)) = (self.driven_by[ji], self.joint_frames[ji])
                else {
                    continue;
                };
                let lever_m = |p: Point3<f64>| a.cross(&(p - o)).norm() / 1000.0;
                let mut i = link.mass_kg * lever_m(com).powi(2) + a.dot(&(inertia * a));
                if let Some(p) = pad {
                    i += self.pad_mass_kg * lever_m(p).powi(2);
                }
                out[axis] += mult * mult * i;
            }
        }
        out
    }

    /// The torque a force `force_n` (N, world) at `point_mm` on link `link` puts on each axis,
    /// added to `loads`, N*m.
    fn add_force(
        &self,
        loads: &mut [f64; NUM_AXES],
        link: usize,
        point_mm: Point3<f64>,
        force_n: Vector3<f64>,
    ) {
        for &ji in &self.chain[link] {
            if let Some((axis, mult, _)) = self.driven_by[ji] {
                let (o, a) = self.joint_frames[ji];
                loads[axis] += mult * a.dot(&(point_mm - o).cross(&force_n)) / 1000.0;
            }
        }
    }

    /// The load on each axis, N*m: the normal forces of `contacts` on the pads (tangential
    /// friction is left out: at the servos' stiffness it moves a joint by thousandths of a
    /// degree) and the weight of the links and pads under `gravity_m_s2`.
    pub fn axis_loads_nm(
        &self,
        model: &HandModel,
        pads: &[PadCollider],
        contacts: &[RawContact],
        gravity_m_s2: [f64; 3],
        units: Units,
    ) -> [f64; NUM_AXES] {
        let mut loads = [0.0; NUM_AXES];
        let g = Vector3::from(gravity_m_s2);
        for (li, link) in model.links.iter().enumerate() {
            if self.chain[li].is_empty() {
                continue;
            }
            let pose = self.world_from_link[li];
            self.add_force(
                &mut loads,
                li,
                pose * Point3::from(link.com_mm),
                g * link.mass_kg,
            );
            if link.has_fingertip_pad() {
                let p = pose * Point3::from(PAD_CENTRE_MM);
                self.add_force(&mut loads, li, p, g * self.pad_mass_kg);
            }
        }
        for c in contacts {
            let Some(pad) = pads.get(c.pad) else {
                continue;
            };
            self.add_force(
                &mut loads,
                pad.link,
                Point3::from(units.mm(c.point)),
                -f64_vector(c.normal) * c.force_n,
            );
        }
        loads
    }

    /// How fast each axis's contact load grows as the axis moves into the contacts, N*m/rad:
    /// each compliant pad in contact (`compliant(pad)`) adds `k_n_per_m` times the square of
    /// its lever about the axis (the force-weighted contact point, along the mean normal).
    /// Rigid pads add nothing.
    pub fn axis_contact_stiffness(
        &self,
        pads: &[PadCollider],
        contacts: &[RawContact],
        k_n_per_m: f64,
        compliant: impl Fn(usize) -> bool,
        units: Units,
    ) -> [f64; NUM_AXES] {
        let mut stiffness = [0.0; NUM_AXES];
        for (pi, pad) in pads.iter().enumerate().filter(|(pi, _)| compliant(*pi)) {
            let (mut f, mut p, mut n) = (0.0, Vector3::zeros(), Vector3::zeros());
            for c in contacts.iter().filter(|c| c.pad == pi && c.force_n > 0.0) {
                f += c.force_n;
                p += Vector3::from(units.mm(c.point)) * c.force_n;
                n += f64_vector(c.normal) * c.force_n;
            }
            let Some(n) = Unit::try_new(n, 1e-12) else {
                continue;
            };
            let mut lever = [0.0; NUM_AXES];
            self.add_force(&mut lever, pad.link, Point3::from(p / f), n.into_inner());
            for (s, l) in stiffness.iter_mut().zip(lever) {
                *s += k_n_per_m * l * l;
            }
        }
        stiffness
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::Axis;
    use crate::tactile::Matrix;

    fn at_deg(q: [f64; NUM_AXES]) -> [Drive; NUM_AXES] {
        q.map(|d| Drive::at(d.to_radians()))
    }

    #[test]
    fn gravity_pulls_a_bent_finger_further_and_a_push_on_the_pad_opens_it() {
        let model = HandModel::sdh2().unwrap();
        let g = [0.0, 0.0, -9.81];
        let f1 = Axis::F1Proximal.index();
        // Fingers pointing up: the centres of mass sit a few mm off the joints' vertical.
        let up = Kinematics::new(
            &model,
            &at_deg([90.0, 0.0, 0.0, -90.0, 0.0, 0.0, 0.0]),
            0.02,
        )
        .unwrap()
        .axis_loads_nm(&model, &[], &[], g, Units::METRES);
        let bent = Kinematics::new(
            &model,
            &at_deg([90.0, 60.0, 0.0, -90.0, 0.0, 0.0, 0.0]),
            0.02,
        )
        .unwrap();
        let load = bent.axis_loads_nm(&model, &[], &[], g, Units::METRES);
        assert!(up[f1].abs() < 0.02, "upright load {}", up[f1]);
        // (links + pad, ~0.28 kg) * g * (centre of mass ~50 mm out) * sin 60 deg, pulling
        // the finger further the way it is bent.
        assert!(load[f1] > 0.05 && load[f1] < 0.25, "bent load {}", load[f1]);
        // A 1 N push on f1's fingertip pad along the pad's inward normal (-x of the link)
        // acts against closing, on both f1 axes, and on nothing else.
        let tip = model.link("f1_distal_link").unwrap();
        let pose = bent.world_from_link[tip];
        let pad = [PadCollider {
            collider: rapier3d::prelude::ColliderHandle::invalid(),
            matrix: Matrix::F1Distal,
            link: tip,
        }];
        let n = pose.rotation * Vector3::x();
        let p = pose * Point3::from(PAD_CENTRE_MM);
        let contact = RawContact {
            pad: 0,
            point: rapier3d::prelude::Vector::new(
                (p.x / 1000.0) as f32,
                (p.y / 1000.0) as f32,
                (p.z / 1000.0) as f32,
            ),
            normal: rapier3d::prelude::Vector::new(n.x as f32, n.y as f32, n.z as f32),
            force_n: 1.0,
        };
        let push = bent.axis_loads_nm(&model, &pad, &[contact], [0.0; 3], Units::METRES);
        for (i, l) in push.iter().enumerate() {
            match i {
                1 | 2 => assert!(*l < -0.005, "axis {i}: {l}"),
                _ => assert!(l.abs() < 1e-9, "axis {i}: {l}"),
            }
        }
        // About the distal axis the lever is the pad centre's height over the joint, 35 mm.
        assert!((push[2] + 0.035).abs() < 0.004, "distal {}", push[2]);
    }

    #[test]
    fn proximal_axes_carry_more_inertia_than_distal_ones() {
        let model = HandModel::sdh2().unwrap();
        let kin = Kinematics::new(
            &model,
            &at_deg([90.0, -25.0, 35.0, -90.0, 0.0, -25.0, 35.0]),
            0.02,
        )
        .unwrap();
        let i = kin.axis_inertia_kg_m2;
        for (p, d) in [(1, 2), (3, 4), (5, 6)] {
            assert!(i[p] > i[d] && i[d] > 0.0, "{i:?}");
        }
        // The base turns both opposed fingers.
        assert!(i[0] > 0.0);
    }
}
