//! The simulated SDH2 ([`SimHand`]): its construction, its physics step and tactile image,
//! and read-only inspection for recordings (link poses, object pose, ground-truth contacts).

use super::sim_error::SimError;
use crate::backend::{HandBackend, ObjectState};
use crate::hand::{Axis, JointLimits, JointVector, NUM_AXES};
use crate::model::{HandModel, WORLD_FROM_PALM_MM};
use crate::sim::actuation::servo::Reference;
use crate::sim::config::{ObjectShape, SimConfig};
use crate::sim::contact::RawContact;
use crate::sim::patch::{PatchModel, pad_coordinates, pad_point_link_mm};
use crate::sim::world::{World, motor_of};
use crate::tactile::Matrix;
use nalgebra::Point3;
use rapier3d::prelude::{RigidBodyType, Vector};

/// Pose of one hand link in the paper's world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkPose<'a> {
    /// URDF link name.
    pub name: &'a str,
    /// Link frame origin, mm.
    pub translation_mm: [f64; 3],
    /// Link frame orientation, unit quaternion [x, y, z, w].
    pub rotation_xyzw: [f64; 4],
}

/// One ground-truth contact point from the solver (for plots only, never for the controller).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverContact {
    /// Tactile matrix of the pad link.
    pub matrix: Matrix,
    /// Contact point (midpoint of the two surfaces), world, mm.
    pub point_mm: [f64; 3],
    /// Unit normal from the pad toward the object, world.
    pub normal: [f64; 3],
    /// Normal force (impulse / dt), N.
    pub force_n: f64,
}

/// The URDF palm frame -> the paper's world frame (a pure translation, see
/// [`WORLD_FROM_PALM_MM`]).
pub fn palm_to_world_mm(p_palm_mm: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| p_palm_mm[i] + WORLD_FROM_PALM_MM[i])
}

fn quat_xyzw(q: &nalgebra::UnitQuaternion<f64>) -> [f64; 4] {
    [q.i, q.j, q.k, q.w]
}

/// The simulated SDH2: servo-driven kinematic fingers, spring-loaded pads, object, tactile
/// pads, in rapier.
///
/// Time: [`HandBackend::advance`] runs as many whole physics steps as fit in the requested
/// time plus what earlier calls left over, so the physics clock never drifts from the
/// caller's. Object release: the object is a fixture until both opposed fingers press it
/// with at least `physics.object_release_force_n` (solver force), then it is dynamic for
/// good. `stop` freezes the servo targets at the measured angles (the SDH2 gears hold the
/// fingers), it does not make them limp.
pub struct SimHand {
    pub(super) config: SimConfig,
    pub(super) model: HandModel,
    pub(super) world: World,
    pub(super) patch: PatchModel,
    pub(super) limits: JointLimits,
    pub(super) commanded: JointVector,
    pub(super) servo: [Reference; NUM_AXES],
    pub(super) steps: u64,
    pub(super) owed_s: f64,
    pub(super) released: bool,
    pub(super) force_until_step: Option<u64>,
    pub(super) contacts: Vec<RawContact>,
    /// The compliant pads' contacts of the last step (one per loaded pad).
    pub(super) pad_contacts: Vec<RawContact>,
    pub(super) samples: Vec<RawContact>,
}

impl SimHand {
    /// Build the simulated hand from the shipped URDF.
    pub fn new(config: &SimConfig) -> Result<SimHand, SimError> {
        config.validate()?;
        // A mesh path not resolved by a scenario is taken as given (relative to the working
        // directory).
        let mut config = config.clone();
        config.object.shape.load_mesh(std::path::Path::new(""))?;
        let config = &config;
        let model = HandModel::sdh2()?;
        let world = World::build(&model, config)?;
        let q0 = JointVector::from_deg(config.initial_joints_deg);
        let mut hand = SimHand {
            config: config.clone(),
            model,
            world,
            patch: PatchModel::new(config.tactile, config.seed),
            limits: JointLimits::sdh2(),
            commanded: q0,
            servo: Axis::ALL.map(|a| Reference::at(q0.get(a))),
            steps: 0,
            owed_s: 0.0,
            released: config.physics.object_release_force_n <= 0.0,
            force_until_step: None,
            contacts: Vec::new(),
            pad_contacts: Vec::new(),
            samples: Vec::new(),
        };
        hand.patch.maybe_publish(0.0);
        Ok(hand)
    }

    /// One physics step.
    pub fn step(&mut self) -> Result<(), SimError> {
        let dt = self.config.physics.dt_s;
        for a in Axis::ALL {
            let m = motor_of(&self.config, a);
            self.servo[a.index()].step(
                self.commanded.get(a),
                m.velocity_limit_deg_s.to_radians(),
                m.acceleration_limit_deg_s2.to_radians(),
                dt,
            );
        }
        self.world.drive(
            &self.model,
            &self.servo,
            &self.contacts,
            self.config.gravity_m_s2,
        );
        if self.force_until_step.is_some_and(|end| self.steps >= end) {
            if let Some(b) = self.world.pw.bodies.get_mut(self.world.object_body) {
                b.reset_forces(true);
            }
            self.force_until_step = None;
        }
        self.pad_contacts.clear();
        // The compliant pads push (and hold, twist included) before rapier steps.
        self.world.step_compliant_pads(
            self.config.gravity_m_s2,
            self.config.object.friction,
            &mut self.pad_contacts,
        );
        self.world.pw.step();
        self.steps += 1;
        self.world
            .raw_contacts(&mut self.contacts, &mut self.samples);
        self.contacts.extend_from_slice(&self.pad_contacts);
        if self.patch.due(self.elapsed_s()) {
            self.update_tactile();
        }
        if !self.released {
            let f = self.finger_forces_n();
            if f[0] >= self.config.physics.object_release_force_n
                && f[1] >= self.config.physics.object_release_force_n
            {
                self.release_object();
            }
        }
        self.patch.maybe_publish(self.elapsed_s());
        self.check_finite()
    }

    fn check_finite(&self) -> Result<(), SimError> {
        let time_s = self.elapsed_s();
        if let Some(b) = self.world.pw.bodies.get(self.world.object_body)
            && !(b.translation().is_finite() && b.linvel().is_finite())
        {
            return Err(SimError::Diverged {
                time_s,
                what: "the object pose",
            });
        }
        if Axis::ALL
            .iter()
            .any(|&a| !self.world.joint_angle(a).is_finite())
        {
            return Err(SimError::Diverged {
                time_s,
                what: "a joint angle",
            });
        }
        Ok(())
    }

    /// The tactile frame from this step's forces: each compliant pad's samples' forces into
    /// the cells that read them (the pressure integrated over each cell), and each rigid
    /// (proximal) pad's solver contacts spread by the kernel (`[world.tactile] patch_kernel`).
    fn update_tactile(&mut self) {
        self.patch.clear();
        let max_d = self.config.tactile.max_surface_distance_mm;
        let npc = self.patch.newtons_per_count();
        for p in &self.world.compliant.patches {
            for (s, f) in p.samples().iter().zip(&p.sample_force_n) {
                if let Some(cell) = s.cell
                    && *f > 0.0
                {
                    self.patch.add_counts(cell, f / npc);
                }
            }
        }
        for c in &self.samples {
            if self.world.compliant.patch_of(c.pad).is_some() {
                continue;
            }
            let pad = self.world.pads[c.pad];
            let layout = pad.matrix.layout();
            let Some(pose) = self.world.pad_pose_mm(c.pad) else {
                continue;
            };
            let p = pose.inverse_transform_point(&Point3::from(self.world.units.mm(c.point)));
            let pc = pad_coordinates(layout.part, [p.x, p.y, p.z]);
            if pc.surface_distance_mm.abs() <= max_d {
                self.patch.deposit(&layout, pc.cgx_mm, pc.cgy_mm, c.force_n);
            }
        }
    }

    /// Total solver normal force on f1's pads and on f2's pads, N.
    pub fn finger_forces_n(&self) -> [f64; 2] {
        let mut f = [0.0; 2];
        for c in &self.contacts {
            if let Some(finger) = self.world.pads[c.pad].matrix.finger() {
                f[finger.index()] += c.force_n;
            }
        }
        f
    }

    pub(super) fn release_object(&mut self) {
        if let Some(b) = self.world.pw.bodies.get_mut(self.world.object_body) {
            b.set_body_type(RigidBodyType::Dynamic, true);
        }
        self.released = true;
    }

    /// Move the object while it is still a fixture (kinematic, before release): it moves to
    /// this pose (paper world frame, mm; roll-pitch-yaw in deg as in `ObjectSpec`) during the
    /// next physics step, pushing the fingers out of the way.
    pub fn move_fixture(
        &mut self,
        position_mm: [f64; 3],
        orientation_rpy_deg: [f64; 3],
    ) -> Result<(), SimError> {
        if self.released {
            return Err(SimError::ObjectReleased);
        }
        if position_mm
            .iter()
            .chain(&orientation_rpy_deg)
            .any(|v| !v.is_finite())
        {
            return Err(SimError::NonFinitePose);
        }
        let pose = nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(position_mm[0], position_mm[1], position_mm[2]),
            crate::sim::world::rpy_deg(orientation_rpy_deg),
        );
        let units = self.world.units;
        if let Some(b) = self.world.pw.bodies.get_mut(self.world.object_body) {
            b.set_next_kinematic_position(units.pose(&pose));
        }
        Ok(())
    }

    /// Set the object's angular velocity (rad/s, paper world frame) once it is dynamic: a
    /// spin for experiments on how a grasp resists it.
    pub fn spin_object(&mut self, angvel_rad_s: [f64; 3]) -> Result<(), SimError> {
        if !self.released {
            return Err(SimError::ObjectNotReleased);
        }
        if angvel_rad_s.iter().any(|v| !v.is_finite()) {
            return Err(SimError::NonFiniteVelocity);
        }
        if let Some(b) = self.world.pw.bodies.get_mut(self.world.object_body) {
            b.set_angvel(crate::sim::world::vector(angvel_rad_s), true);
        }
        Ok(())
    }

    /// True once the object is dynamic (no longer held by the fixture).
    pub fn object_released(&self) -> bool {
        self.released
    }

    /// The configuration the hand was built with.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The hand model (links, joints, axes).
    pub fn model(&self) -> &HandModel {
        &self.model
    }

    /// The servo references currently applied to the motors (moving toward the commanded
    /// targets with the velocity profile), rad.
    pub fn servo_targets(&self) -> JointVector {
        let mut q = JointVector::ZERO;
        for a in Axis::ALL {
            q.set(a, self.servo[a.index()].pos_rad);
        }
        q
    }

    /// Compression of each fingertip pad's elastomer, mm, by tactile matrix (0 for the
    /// rigid proximal pads).
    pub fn pad_compression_mm(&self) -> [f64; 6] {
        let mut c = [0.0; 6];
        for (i, p) in self.world.pads.iter().enumerate() {
            let slot = &mut c[p.matrix.index()];
            *slot = f64::max(*slot, self.world.pad_compression_mm(i));
        }
        c
    }

    /// Normal force each fingertip's compliant pad applied to the object over the last step,
    /// N, by tactile matrix: (the sum over the samples its cells read, the sum over the rubber
    /// no cell reads: the border rows and the masked cells). 0 for a rigid pad.
    pub fn compliant_pad_forces_n(&self) -> [(f64, f64); 6] {
        let mut f = [(0.0, 0.0); 6];
        for p in &self.world.compliant.patches {
            let slot = &mut f[self.world.pads[p.pad].matrix.index()];
            for (s, force) in p.samples().iter().zip(&p.sample_force_n) {
                match s.cell {
                    Some(_) => slot.0 += force,
                    None => slot.1 += force,
                }
            }
        }
        f
    }

    /// Physics steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// World poses of all links (fixed-joint links included), in model order.
    pub fn link_poses(&self) -> Vec<LinkPose<'_>> {
        (0..self.model.links.len())
            .filter_map(|i| {
                let p = self.world.link_pose_mm(i)?;
                Some(LinkPose {
                    name: &self.model.links[i].name,
                    translation_mm: p.translation.vector.into(),
                    rotation_xyzw: quat_xyzw(&p.rotation),
                })
            })
            .collect()
    }

    /// Ground truth of the object pose and velocity.
    pub fn object_pose(&self) -> ObjectState {
        let b = self.world.pw.bodies.get(self.world.object_body);
        let p = b.map(|b| self.world.units.iso_mm(b.position()));
        let v = b.map_or(Vector::ZERO, |b| b.linvel());
        ObjectState {
            position_mm: p.map_or([0.0; 3], |p| p.translation.vector.into()),
            orientation_xyzw: p.map_or([0.0, 0.0, 0.0, 1.0], |p| quat_xyzw(&p.rotation)),
            velocity_mm_s: self.world.units.mm(v),
        }
    }

    /// The object's shape as configured.
    pub fn object_shape(&self) -> &ObjectShape {
        &self.config.object.shape
    }

    /// Solver contacts of the last step between pads and object, in pad order.
    pub fn solver_contacts(&self) -> Vec<SolverContact> {
        self.contacts
            .iter()
            .map(|c| SolverContact {
                matrix: self.world.pads[c.pad].matrix,
                point_mm: self.world.units.mm(c.point),
                normal: [c.normal.x, c.normal.y, c.normal.z].map(f64::from),
                force_n: c.force_n,
            })
            .collect()
    }

    /// World point (mm) of pad coordinates (`cgx`, `cgy`) on matrix `matrix`, through the
    /// physics model's current link pose; `None` for a matrix the hand has no pad for or a
    /// `cgx` off the surface.
    pub fn pad_point_world_mm(&self, matrix: Matrix, cgx_mm: f64, cgy_mm: f64) -> Option<[f64; 3]> {
        let layout = matrix.layout();
        let pad = self.world.pads.iter().position(|p| p.matrix == matrix)?;
        let p = pad_point_link_mm(layout.part, cgx_mm, cgy_mm)?;
        let w = self.world.pad_pose_mm(pad)? * Point3::from(p);
        Some([w.x, w.y, w.z])
    }
}
