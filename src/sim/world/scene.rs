//! The rapier world built from the [`HandModel`]: a fixed palm, kinematic finger links posed
//! by the axis drives ([`crate::sim::actuation`]), the object, and the fingertip pads as the
//! simulator's own compliant contact ([`crate::sim::pads`]): a fingertip link has no
//! collider in rapier, its pad's layer pushes the object before each rapier step.
//!
//! rapier works in the paper's world frame in f32 and millimetres ([`Units::MILLIMETRES`]);
//! everything leaving this module is in mm, N and f64.

use super::objects::insert_object;
use crate::hand::{Axis, NUM_AXES};
use crate::model::{HandModel, Primitive};
use crate::sim::actuation::chain::Kinematics;
use crate::sim::actuation::drive::{Drive, DriveParams, Load};
use crate::sim::actuation::servo::Reference;
use crate::sim::config::{MotorOptions, SimConfig};
use crate::sim::contact::{PadCollider, RawContact, pad_contacts};
use crate::sim::error::BuildError;
use crate::sim::pads::{CompliantPads, Layer, StepInput};
use crate::sim::shapes::hulls;
use crate::sim::units::Units;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

/// Length unit handed to rapier (metres per "typical object size").
const LENGTH_UNIT_M: f64 = 0.1;
/// Natural frequency of rapier's soft contacts in the hand world, Hz (rapier's default is 30,
/// 60 against fixed bodies).
const CONTACT_HZ: f32 = 300.0;
/// Collision group of the hand links.
const HAND_GROUP: Group = Group::GROUP_1;
/// Collision group of the object.
const OBJECT_GROUP: Group = Group::GROUP_2;

/// The servo of an axis as simulated: the configured one with its torque limit (given at
/// 1 A) scaled by the motor current limit.
pub(crate) fn motor_of(config: &SimConfig, axis: Axis) -> MotorOptions {
    let mut m = match axis {
        Axis::Base => config.physics.base_motor,
        Axis::F1Proximal | Axis::ThumbProximal | Axis::F2Proximal => config.physics.proximal_motor,
        Axis::F1Distal | Axis::ThumbDistal | Axis::F2Distal => config.physics.distal_motor,
    };
    m.max_torque_nm *= config.physics.current_limit_a;
    m
}

/// A vector in rapier's f32 (no unit change).
pub(crate) fn vector(v: [f64; 3]) -> Vector {
    Vector::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

/// Rotation from roll-pitch-yaw in degrees (URDF convention: Rz(yaw) Ry(pitch) Rx(roll)).
pub(crate) fn rpy_deg(rpy: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(
        rpy[0].to_radians(),
        rpy[1].to_radians(),
        rpy[2].to_radians(),
    )
}

/// The solver settings shared by the hand and the pinch bench (which then sets its own
/// Gauss-Seidel sweeps): `dt`, substeps, `length_unit`
/// 0.1, no contact recycling (the tactile model needs fresh points), Coulomb friction, and
/// the penetration left uncorrected.
pub(crate) fn set_integration_parameters(
    ip: &mut IntegrationParameters,
    dt_s: f64,
    substeps: usize,
    allowed_penetration_mm: f64,
    units_per_m: f64,
) {
    ip.dt = dt_s as f32;
    ip.num_solver_iterations = substeps;
    ip.length_unit = (LENGTH_UNIT_M * units_per_m) as f32;
    ip.contact_recycling = false;
    ip.friction_model = FrictionModel::Coulomb;
    ip.normalized_allowed_linear_error =
        (allowed_penetration_mm / 1000.0) as f32 / LENGTH_UNIT_M as f32;
}

/// The rapier shape of a model primitive, and the extra rotation it needs (rapier cylinders
/// run along y, URDF cylinders along z). `None` for a mesh whose hull is degenerate.
fn shape_of(p: &Primitive, u: Units) -> Option<(SharedShape, UnitQuaternion<f64>)> {
    let m = |v: f64| u.length(v);
    Some(match p {
        Primitive::Box { half_extents_mm: h } => (
            SharedShape::cuboid(m(h[0]), m(h[1]), m(h[2])),
            UnitQuaternion::identity(),
        ),
        Primitive::Cylinder {
            radius_mm,
            length_mm,
        } => (
            SharedShape::cylinder(m(0.5 * length_mm), m(*radius_mm)),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
        ),
        Primitive::Sphere { radius_mm } => {
            (SharedShape::ball(m(*radius_mm)), UnitQuaternion::identity())
        }
        Primitive::ConvexMesh { vertices_mm, .. } => {
            let pts: Vec<Vector> = vertices_mm.iter().map(|v| u.point(*v)).collect();
            (hulls::convex_hull(&pts)?, UnitQuaternion::identity())
        }
    })
}

/// Where one model link lives in rapier.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkBody {
    /// The rigid body carrying the link (fixed-joint children share their parent's body).
    pub body: RigidBodyHandle,
    /// Pose of the link frame in the body frame, mm.
    pub body_from_link_mm: Isometry3<f64>,
}

/// The rapier side of the simulated hand: a fixed palm, kinematic finger links posed from the
/// axis drives ([`Drive`]), the object, and the compliant fingertip pads.
pub(crate) struct World {
    pub pw: PhysicsWorld,
    pub links: Vec<LinkBody>,
    /// Every tactile pad: a fingertip pad is compliant (no collider, see `compliant`), a
    /// proximal pad is its link's rapier collider.
    pub pads: Vec<PadCollider>,
    pub object_body: RigidBodyHandle,
    pub object_collider: ColliderHandle,
    /// The world's length unit (mm).
    pub units: Units,
    /// The axis drives and their parameters.
    drives: [Drive; NUM_AXES],
    params: [DriveParams; NUM_AXES],
    /// Solver substeps, reused for the drives.
    substeps: usize,
    /// The fingers' kinematics.
    kin: Kinematics,
    /// The compliant fingertip pads.
    pub compliant: CompliantPads,
    /// Scratch: each link's pose at the step's start and end, mm, for the pads' step.
    link_poses_mm: Vec<Option<(Isometry3<f64>, Isometry3<f64>)>>,
}

impl World {
    pub fn build(model: &HandModel, config: &SimConfig) -> Result<World, BuildError> {
        let mut pw = PhysicsWorld::new();
        let u = Units::MILLIMETRES;
        let p = &config.physics;
        set_integration_parameters(
            &mut pw.integration_parameters,
            p.dt_s,
            p.substeps,
            p.allowed_penetration_mm,
            u.per_m(),
        );
        // The rigid contacts (object against palm and proximal links) far stiffer than the
        // pads' layer.
        let stiff = SpringCoefficients {
            natural_frequency: CONTACT_HZ,
            damping_ratio: 1.0,
        };
        pw.integration_parameters.contact_softness = stiff;
        pw.integration_parameters.static_contact_softness = stiff;
        pw.gravity = u.si(config.gravity_m_s2);

        let pad_opts = config.physics.fingertip_pad;
        let q0 = config.initial_joints_deg.map(f64::to_radians);
        let drives = q0.map(Drive::at);
        let kin = Kinematics::new(model, &drives, pad_opts.mass_g / 1000.0)?;

        // One body per link that a revolute joint moves (fixed-joint children share it).
        let palm = pw
            .bodies
            .insert(RigidBodyBuilder::fixed().pose(u.pose(&kin.world_from_link[0])));
        let mut links: Vec<Option<LinkBody>> = vec![None; model.links.len()];
        links[0] = Some(LinkBody {
            body: palm,
            body_from_link_mm: Isometry3::identity(),
        });
        for j in &model.joints {
            let Some(parent) = links[j.parent] else {
                return Err(BuildError::Joint(format!(
                    "joint `{}` has no parent body",
                    j.name
                )));
            };
            links[j.child] = Some(if j.axis.is_some() {
                let body = pw.bodies.insert(
                    RigidBodyBuilder::kinematic_position_based()
                        .pose(u.pose(&kin.world_from_link[j.child])),
                );
                LinkBody {
                    body,
                    body_from_link_mm: Isometry3::identity(),
                }
            } else {
                LinkBody {
                    body: parent.body,
                    body_from_link_mm: parent.body_from_link_mm * j.parent_from_joint_mm,
                }
            });
        }
        let links: Vec<LinkBody> = links
            .into_iter()
            .enumerate()
            .map(|(i, l)| {
                l.ok_or_else(|| {
                    BuildError::Joint(format!("link `{}` is not attached", model.links[i].name))
                })
            })
            .collect::<Result<_, _>>()?;

        // Colliders of the hand: only against the object.
        let hand_groups =
            InteractionGroups::new(HAND_GROUP, OBJECT_GROUP, InteractionTestMode::And);
        let mut pads = Vec::new();
        let mut compliant_pads = Vec::new();
        for (li, link) in model.links.iter().enumerate() {
            if link.has_fingertip_pad() {
                // The pad is the simulator's own contact: no collider in rapier.
                if let Some(matrix) = link.matrix {
                    compliant_pads.push((pads.len(), li, matrix));
                    pads.push(PadCollider {
                        collider: ColliderHandle::invalid(),
                        matrix,
                        link: li,
                    });
                }
                continue;
            }
            let lb = links[li];
            for s in &link.collisions {
                let (shape, fix) = shape_of(&s.primitive, u).ok_or_else(|| {
                    BuildError::DegenerateShape(format!("collision shape of `{}`", link.name))
                })?;
                let mut pose = lb.body_from_link_mm * s.link_from_shape_mm;
                pose.rotation *= fix;
                let c = ColliderBuilder::new(shape)
                    .position(u.pose(&pose))
                    .density(0.0)
                    .friction(config.object.friction as f32)
                    .collision_groups(hand_groups);
                let h = pw.colliders.insert_with_parent(c, lb.body, &mut pw.bodies);
                if let Some(matrix) = link.matrix {
                    pads.push(PadCollider {
                        collider: h,
                        matrix,
                        link: li,
                    });
                }
            }
        }

        let params = Axis::ALL.map(|a| {
            let m = motor_of(config, a);
            let j = &model.joints[model.axis_joints[a.index()]];
            DriveParams {
                inertia_kg_m2: kin.axis_inertia_kg_m2[a.index()],
                stiffness_nm_per_rad: m.stiffness_nm_per_rad,
                damping_nm_s_per_rad: m.damping_nm_s_per_rad,
                max_torque_nm: m.max_torque_nm,
                integral_per_s: m.integral_per_s,
                limits_rad: j.limits_rad,
            }
        });
        let object_body = insert_object(&mut pw, config, u, OBJECT_GROUP, HAND_GROUP)?;
        let object_collider = pw
            .colliders
            .iter()
            .find(|(_, c)| c.parent() == Some(object_body))
            .map(|(h, _)| h)
            .ok_or_else(|| BuildError::DegenerateShape("object".to_owned()))?;
        let layer = Layer::calibrated(
            pad_opts.stiffness_n_per_mm,
            pad_opts.dissipation_s_per_m,
            pad_opts.thickness_mm,
        );
        Ok(World {
            pw,
            links,
            pads,
            object_body,
            object_collider,
            units: u,
            drives,
            params,
            substeps: config.physics.substeps.max(1),
            kin,
            compliant: CompliantPads::new(layer, &compliant_pads, pad_opts.samples_per_cell),
            link_poses_mm: Vec::new(),
        })
    }

    /// Measured angle of an axis, rad.
    pub fn joint_angle(&self, axis: Axis) -> f64 {
        self.drives[axis.index()].q_rad
    }

    /// Advance the axis drives by one physics step toward their references under the last
    /// step's contact forces and the links' weight, and pose the finger links for the next
    /// rapier step.
    pub fn drive(
        &mut self,
        model: &HandModel,
        references: &[Reference; NUM_AXES],
        contacts: &[RawContact],
        gravity_m_s2: [f64; 3],
    ) {
        let load = self
            .kin
            .axis_loads_nm(model, &self.pads, contacts, gravity_m_s2, self.units);
        // Each compliant patch with the stiffness of its loaded samples; rigid pads add none.
        let mut stiffness = [0.0; NUM_AXES];
        for p in &self.compliant.patches {
            let s = self.kin.axis_contact_stiffness(
                &self.pads,
                contacts,
                p.stiffness_n_per_mm * 1000.0,
                |pad| pad == p.pad,
                self.units,
            );
            stiffness.iter_mut().zip(s).for_each(|(a, b)| *a += b);
        }
        let h = f64::from(self.pw.integration_parameters.dt) / self.substeps as f64;
        for a in 0..NUM_AXES {
            let load = Load {
                torque_nm: load[a],
                stiffness_nm_per_rad: stiffness[a],
                at_rad: self.drives[a].q_rad,
            };
            for _ in 0..self.substeps {
                self.drives[a].step(&self.params[a], references[a], load, h);
            }
        }
        self.kin.update(model, &self.drives);
        for j in model.joints.iter().filter(|j| j.axis.is_some()) {
            if let Some(b) = self.pw.bodies.get_mut(self.links[j.child].body) {
                b.set_next_kinematic_position(self.units.pose(&self.kin.world_from_link[j.child]));
            }
        }
    }

    /// The compliant pads' step (before rapier's): their impulse on the object from the
    /// links' end-of-step poses, and their contacts (one per loaded pad) added to `out`.
    pub fn step_compliant_pads(
        &mut self,
        gravity_m_s2: [f64; 3],
        mu: f64,
        out: &mut Vec<RawContact>,
    ) {
        let cp = &mut self.compliant;
        let units = self.units;
        let bodies = &self.pw.bodies;
        self.link_poses_mm.clear();
        self.link_poses_mm.extend(self.links.iter().map(|lb| {
            let b = bodies.get(lb.body)?;
            Some((
                units.iso_mm(b.position()) * lb.body_from_link_mm,
                units.iso_mm(b.next_position()) * lb.body_from_link_mm,
            ))
        }));
        let input = StepInput {
            link_poses_mm: &self.link_poses_mm,
            object_body: self.object_body,
            object_collider: self.object_collider,
            units,
            gravity_m_s2,
            mu,
            h_s: f64::from(self.pw.integration_parameters.dt),
        };
        cp.step(&mut self.pw, &input);
        out.extend(cp.patches.iter().filter_map(|p| p.as_contact(units)));
    }

    /// Indentation of pad `pad` (an index into `pads`): its deepest sample, mm (0 for a rigid
    /// pad).
    pub fn pad_compression_mm(&self, pad: usize) -> f64 {
        self.compliant.patch_of(pad).map_or(0.0, |p| p.depth_mm)
    }

    /// Pose of the frame of pad `pad` in the world (mm): its link's frame.
    pub fn pad_pose_mm(&self, pad: usize) -> Option<Isometry3<f64>> {
        self.link_pose_mm(self.pads.get(pad)?.link)
    }

    /// Solver contacts of every pad with the object from the last step; see
    /// [`pad_contacts`].
    pub fn raw_contacts(&self, truth: &mut Vec<RawContact>, samples: &mut Vec<RawContact>) {
        pad_contacts(
            &self.pw,
            &self.pads,
            self.object_collider,
            self.units.per_m(),
            truth,
            Some(samples),
        );
    }

    /// Pose of a model link in the world frame (mm).
    pub fn link_pose_mm(&self, link: usize) -> Option<Isometry3<f64>> {
        let lb = self.links.get(link)?;
        let body = self.pw.bodies.get(lb.body)?;
        Some(self.units.iso_mm(body.position()) * lb.body_from_link_mm)
    }
}
