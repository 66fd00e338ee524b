//! The rapier world built from the [`HandModel`]: a fixed palm, kinematic finger links posed
//! by the axis drives ([`super::drive`], [`super::chain`]), a dynamic pad body on a spring
//! joint under each fingertip's colliders, and the object. A pad body is simulated only while
//! the object is near it ([`PAD_AWAKE_MM`]).
//!
//! rapier works in the paper's world frame in f32, in metres or millimetres depending on the
//! object ([`Units`]); everything leaving this module is converted back to mm, N and f64.

use super::chain::{Kinematics, PAD_CENTRE_MM};
use super::config::{MotorOptions, PadModel, SimConfig};
pub(crate) use super::contact::{PadCollider, RawContact};
use super::contact::{TwistFriction, pad_contacts};
use super::drive::{Drive, DriveParams, Load};
use super::objects::insert_object;
use super::pads::{CompliantPads, Layer, StepInput};
use super::servo::Reference;
pub(crate) use super::units::Units;
use crate::hand::{Axis, NUM_AXES};
use crate::model::{HandModel, Primitive};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rapier3d::parry::bounding_volume::BoundingVolume;
use rapier3d::prelude::*;

/// How close (mm) the bounding boxes of the object and of a fingertip pad must come for the
/// pad's spring body to be simulated. Farther away (the parked thumb's pad in every shipped
/// scenario) the body and its colliders are switched off: a pad that touches nothing has
/// nothing to solve, and its joint was a third of the solver's pad work. An object cannot
/// cover this in a step (20 mm in 5 ms is 4 m/s).
pub(crate) const PAD_AWAKE_MM: f64 = 20.0;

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
            (super::hulls::convex_hull(&pts)?, UnitQuaternion::identity())
        }
    })
}

/// A fingertip hull, extruded along y (every vertex at the least or the greatest y), as a
/// compound of `n` strips of equal width across y: a contact line across the pad gets a
/// contact manifold per strip (see [`PadOptions::strips`](super::config::PadOptions)).
/// `None` if the hull is not such an extrusion or a strip's hull is degenerate.
fn strip_hull(vertices_mm: &[[f64; 3]], n: usize, u: Units) -> Option<SharedShape> {
    let (lo, hi) = vertices_mm
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v[1]), h.max(v[1]))
        });
    let at = |v: &[f64; 3], y: f64| (v[1] - y).abs() < 1e-6;
    if hi - lo < 1e-3 || !vertices_mm.iter().all(|v| at(v, lo) || at(v, hi)) {
        return None;
    }
    let profile: Vec<[f64; 2]> = vertices_mm
        .iter()
        .filter(|v| at(v, hi))
        .map(|v| [v[0], v[2]])
        .collect();
    let mut parts = Vec::with_capacity(n);
    for k in 0..n {
        let y0 = lo + (hi - lo) * k as f64 / n as f64;
        let y1 = lo + (hi - lo) * (k + 1) as f64 / n as f64;
        let pts: Vec<Vector> = profile
            .iter()
            .flat_map(|p| [u.point([p[0], y0, p[1]]), u.point([p[0], y1, p[1]])])
            .collect();
        parts.push((Pose::IDENTITY, super::hulls::convex_hull(&pts)?));
    }
    Some(SharedShape::compound(parts))
}

/// Where one model link lives in rapier.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkBody {
    /// The rigid body carrying the link (fixed-joint children share their parent's body).
    pub body: RigidBodyHandle,
    /// Pose of the link frame in the body frame, mm.
    pub body_from_link_mm: Isometry3<f64>,
}

/// The elastomer of a fingertip pad in rapier: a light dynamic body carrying the pad's
/// colliders on a spring-loaded prismatic joint along the link's +x (the pad's outward
/// normal on its flat part). Its frame coincides with the link frame when uncompressed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PadSpring {
    pub body: RigidBodyHandle,
}

/// The rapier side of the simulated hand: a fixed palm, kinematic finger links posed from the
/// axis drives ([`Drive`]), dynamic pad bodies on spring joints, and the object.
pub(crate) struct World {
    pub pw: PhysicsWorld,
    pub links: Vec<LinkBody>,
    pub pads: Vec<PadCollider>,
    /// The spring of each entry of `pads` that sits on a fingertip (distal) link.
    pub pad_springs: Vec<Option<PadSpring>>,
    pub object_body: RigidBodyHandle,
    pub object_collider: ColliderHandle,
    /// The world's length unit.
    pub units: Units,
    /// The pads' static twist friction state.
    pub twist: TwistFriction,
    /// The axis drives and their parameters.
    drives: [Drive; NUM_AXES],
    params: [DriveParams; NUM_AXES],
    /// Solver substeps, reused for the drives.
    substeps: usize,
    /// The fingers' kinematics.
    kin: Kinematics,
    /// Normal stiffness of a sprung (fingertip) pad, N/m.
    pad_stiffness_n_per_m: f64,
    /// The compliant fingertip pads, when the pad model is [`PadModel::Compliant`].
    pub compliant: Option<CompliantPads>,
}

/// Why the world could not be built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum BuildError {
    /// A convex hull could not be built (degenerate point set).
    DegenerateShape(String),
    /// The model's joints do not form a tree rooted at the palm.
    Joint(String),
}

impl World {
    pub fn build(model: &HandModel, config: &SimConfig) -> Result<World, BuildError> {
        let mut pw = PhysicsWorld::new();
        let u = Units::for_object(&config.object.shape);
        let p = &config.physics;
        set_integration_parameters(
            &mut pw.integration_parameters,
            p.dt_s,
            p.substeps,
            p.allowed_penetration_mm,
            u.per_m(),
        );
        // Contacts far stiffer than the pads' elastomer: rapier's soft contacts scale with
        // the constraint's effective mass, which the light pad bodies make small.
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

        // The fingertip pads' elastomer: each distal link with a matrix gets a spring-loaded
        // pad body that carries the link's colliders.
        let compliant = config.physics.pad_model == PadModel::Compliant;
        let mut springs: Vec<Option<PadSpring>> = vec![None; model.links.len()];
        for (li, link) in model.links.iter().enumerate() {
            if !link.has_fingertip_pad() || compliant {
                continue;
            }
            let lb = links[li];
            let mass_kg = pad_opts.mass_g / 1000.0;
            let plate = MassProperties::new(
                u.point(PAD_CENTRE_MM),
                mass_kg as f32,
                Vector::splat(u.inertia(mass_kg * 4e-4)),
            );
            let body = pw.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(u.pose(&kin.world_from_link[li]))
                    .additional_mass_properties(plate)
                    .gravity_scale(0.0)
                    .can_sleep(false),
            );
            // N/m and N*s/m are kg/s^2 and kg/s: the same numbers in any length unit.
            let k = pad_opts.stiffness_n_per_mm * 1000.0;
            // The rail's anchor in the middle of the pad face, where the loads act.
            let centre =
                Isometry3::translation(PAD_CENTRE_MM[0], PAD_CENTRE_MM[1], PAD_CENTRE_MM[2]);
            let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
                .local_frame1(u.pose(&(lb.body_from_link_mm * centre)))
                .local_frame2(u.pose(&centre))
                .limits(JointAxis::LinX, [-u.length(pad_opts.thickness_mm), 0.0])
                .contacts_enabled(false)
                .motor_model(JointAxis::LinX, MotorModel::ForceBased)
                .motor_position(
                    JointAxis::LinX,
                    0.0,
                    k as f32,
                    pad_opts.damping_n_s_per_m as f32,
                )
                .motor_max_force(JointAxis::LinX, u.si([1e4, 0.0, 0.0]).x)
                .build();
            pw.impulse_joints.insert(lb.body, body, joint, true);
            springs[li] = Some(PadSpring { body });
        }

        // Colliders of the hand: only against the object.
        let hand_groups =
            InteractionGroups::new(HAND_GROUP, OBJECT_GROUP, InteractionTestMode::And);
        let mut pads = Vec::new();
        let mut pad_springs = Vec::new();
        let mut compliant_pads = Vec::new();
        for (li, link) in model.links.iter().enumerate() {
            if compliant && link.has_fingertip_pad() {
                // The pad is the simulator's own contact: no collider in rapier.
                if let Some(matrix) = link.matrix {
                    compliant_pads.push((pads.len(), li, matrix));
                    pads.push(PadCollider {
                        collider: ColliderHandle::invalid(),
                        matrix,
                        link: li,
                    });
                    pad_springs.push(None);
                }
                continue;
            }
            let mut lb = links[li];
            if let Some(sp) = springs[li] {
                lb = LinkBody {
                    body: sp.body,
                    body_from_link_mm: Isometry3::identity(),
                };
            }
            for s in &link.collisions {
                // The fingertip pads' colliders in strips (they ride on the pad springs).
                let sliced = match &s.primitive {
                    Primitive::ConvexMesh { vertices_mm, .. }
                        if springs[li].is_some() && pad_opts.strips > 1 =>
                    {
                        strip_hull(vertices_mm, pad_opts.strips, u)
                            .map(|sh| (sh, UnitQuaternion::identity()))
                    }
                    _ => None,
                };
                let (shape, fix) =
                    sliced
                        .or_else(|| shape_of(&s.primitive, u))
                        .ok_or_else(|| {
                            BuildError::DegenerateShape(format!(
                                "collision shape of `{}`",
                                link.name
                            ))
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
                    pad_springs.push(springs[li]);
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
        Ok(World {
            pw,
            links,
            pads,
            pad_springs,
            object_body,
            object_collider,
            units: u,
            twist: TwistFriction::new(u.per_m()),
            drives,
            params,
            substeps: config.physics.substeps.max(1),
            kin,
            pad_stiffness_n_per_m: pad_opts.stiffness_n_per_mm * 1000.0,
            compliant: compliant.then(|| {
                CompliantPads::new(
                    Layer::calibrated(
                        pad_opts.stiffness_n_per_mm,
                        pad_opts.dissipation_s_per_m,
                        pad_opts.thickness_mm,
                    ),
                    &compliant_pads,
                    pad_opts.samples_per_cell,
                )
            }),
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
        let springs = &self.pad_springs;
        let mut stiffness = self.kin.axis_contact_stiffness(
            &self.pads,
            contacts,
            self.pad_stiffness_n_per_m,
            |pad| springs.get(pad).is_some_and(Option::is_some),
            self.units,
        );
        if let Some(cp) = &self.compliant {
            // Each compliant patch with the stiffness of its loaded samples.
            for p in &cp.patches {
                let s = self.kin.axis_contact_stiffness(
                    &self.pads,
                    contacts,
                    p.stiffness_n_per_mm * 1000.0,
                    |pad| pad == p.pad,
                    self.units,
                );
                stiffness.iter_mut().zip(s).for_each(|(a, b)| *a += b);
            }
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
        self.gate_pad_springs();
    }

    /// Switch each fingertip pad's spring body on when the object's bounding box comes within
    /// [`PAD_AWAKE_MM`] of the pad's colliders, placed at rest on its link, and off when it
    /// is farther.
    fn gate_pad_springs(&mut self) {
        let Some(object) = self.pw.colliders.get(self.object_collider) else {
            return;
        };
        let reach = object
            .compute_aabb()
            .loosened(self.units.length(PAD_AWAKE_MM));
        for (pad, spring) in self.pads.iter().zip(&self.pad_springs) {
            let (Some(spring), Some(link)) =
                (spring, self.pw.bodies.get(self.links[pad.link].body))
            else {
                continue;
            };
            // At rest the pad body sits where its link is; its colliders are placed from there.
            let rest = *link.next_position();
            let near = self.pw.bodies.get(spring.body).is_some_and(|b| {
                b.colliders().iter().any(|&h| {
                    self.pw.colliders.get(h).is_some_and(|c| {
                        let at = rest * c.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
                        c.shape().compute_aabb(&at).intersects(&reach)
                    })
                })
            });
            let Some(body) = self.pw.bodies.get_mut(spring.body) else {
                continue;
            };
            if near && !body.is_enabled() {
                body.set_position(rest, true);
                body.set_linvel(Vector::ZERO, true);
                body.set_angvel(Vector::ZERO, true);
                body.set_enabled(true);
            } else if !near && body.is_enabled() {
                body.set_enabled(false);
            }
        }
    }

    /// The spring body of pad `pad`, if it has one and it is simulated now.
    fn pad_spring_on(&self, pad: usize) -> Option<RigidBodyHandle> {
        let sp = self.pad_springs.get(pad).copied().flatten()?;
        self.pw
            .bodies
            .get(sp.body)
            .is_some_and(|b| b.is_enabled())
            .then_some(sp.body)
    }

    /// The compliant pads' step (before rapier's): their impulse on the object from the
    /// links' end-of-step poses, and their contacts (one per loaded pad) added to `out`.
    pub fn step_compliant_pads(
        &mut self,
        gravity_m_s2: [f64; 3],
        mu: f64,
        out: &mut Vec<RawContact>,
    ) {
        let Some(cp) = self.compliant.as_mut() else {
            return;
        };
        let units = self.units;
        let poses: Vec<Option<(Isometry3<f64>, Isometry3<f64>)>> = self
            .links
            .iter()
            .map(|lb| {
                let b = self.pw.bodies.get(lb.body)?;
                Some((
                    units.iso_mm(b.position()) * lb.body_from_link_mm,
                    units.iso_mm(b.next_position()) * lb.body_from_link_mm,
                ))
            })
            .collect();
        let input = StepInput {
            link_poses_mm: &poses,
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

    /// Compression of pad `pad` (an index into `pads`), mm: 0 for a rigid pad.
    pub fn pad_compression_mm(&self, pad: usize) -> f64 {
        if let Some(p) = self.compliant.as_ref().and_then(|c| c.patch_of(pad)) {
            return p.depth_mm;
        }
        let (Some(sp), Some(pc)) = (self.pad_spring_on(pad), self.pads.get(pad)) else {
            return 0.0;
        };
        let (Some(link), Some(body)) = (self.link_pose_mm(pc.link), self.pw.bodies.get(sp)) else {
            return 0.0;
        };
        // Measured at the middle of the pad face (the rail's anchor).
        let centre = nalgebra::Point3::from(PAD_CENTRE_MM);
        let pad = self.units.iso_mm(body.position()) * centre;
        -(link.inverse_transform_point(&pad) - centre).x
    }

    /// Pose of the frame of pad `pad` in the world (mm): its link's frame, moved with the
    /// elastomer's compression for a fingertip pad.
    pub fn pad_pose_mm(&self, pad: usize) -> Option<Isometry3<f64>> {
        match self.pad_spring_on(pad) {
            Some(sp) => self
                .pw
                .bodies
                .get(sp)
                .map(|b| self.units.iso_mm(b.position())),
            None => self.link_pose_mm(self.pads.get(pad)?.link),
        }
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

    /// Soft-finger twist friction on the object; see [`TwistFriction`].
    pub fn apply_twist_friction(&mut self, contacts: &[RawContact], mu: f64, radius_mm: f64) {
        self.twist.apply(
            &mut self.pw,
            self.object_body,
            self.pads.len(),
            contacts,
            mu,
            radius_mm,
        );
    }

    /// Pose of a model link in the world frame (mm).
    pub fn link_pose_mm(&self, link: usize) -> Option<Isometry3<f64>> {
        let lb = self.links.get(link)?;
        let body = self.pw.bodies.get(lb.body)?;
        Some(self.units.iso_mm(body.position()) * lb.body_from_link_mm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geometry::fingertip_mesh;

    #[test]
    fn fingertip_strips_tile_the_hull_across_its_width() {
        let u = Units::MILLIMETRES;
        let v = fingertip_mesh().vertices_mm;
        let pts: Vec<Vector> = v.iter().map(|p| u.point(*p)).collect();
        let whole = SharedShape::convex_hull(&pts).unwrap_or_else(|| unreachable!());
        let strips = strip_hull(&v, 3, u).unwrap_or_else(|| panic!("the fingertip is extruded"));
        let parts = strips
            .as_compound()
            .unwrap_or_else(|| panic!("a compound"))
            .shapes();
        assert_eq!(parts.len(), 3);
        let volume = |s: &SharedShape| s.mass_properties(1.0).mass();
        let sum: f32 = parts.iter().map(|(_, s)| volume(s)).sum();
        assert!(
            (sum / volume(&whole) - 1.0).abs() < 1e-4,
            "{sum} vs {}",
            volume(&whole)
        );
        let w = whole.compute_local_aabb();
        let width = w.maxs.y - w.mins.y;
        for (k, (pose, s)) in parts.iter().enumerate() {
            assert_eq!(*pose, Pose::IDENTITY);
            let a = s.compute_local_aabb();
            // The profile's full extent, a third of the width each, side by side.
            assert!((a.mins.x - w.mins.x).abs() < 1e-4 && (a.maxs.x - w.maxs.x).abs() < 1e-4);
            assert!((a.mins.z - w.mins.z).abs() < 1e-4 && (a.maxs.z - w.maxs.z).abs() < 1e-4);
            let y0 = w.mins.y + width * k as f32 / 3.0;
            assert!(
                (a.mins.y - y0).abs() < 1e-4,
                "strip {k} starts at {}",
                a.mins.y
            );
            assert!((a.maxs.y - a.mins.y - width / 3.0).abs() < 1e-4);
        }
    }

    /// Put the object at one fingertip pad after the other: only that pad's spring body (the
    /// pads are 50 mm and more apart) is simulated; a pad that is off reads no compression and
    /// sits on its link.
    #[test]
    fn only_the_pads_near_the_object_are_simulated() {
        let model = HandModel::sdh2().unwrap_or_else(|e| panic!("{e}"));
        let config = SimConfig::default();
        let mut w = World::build(&model, &config).unwrap_or_else(|e| panic!("{e:?}"));
        let refs = config
            .initial_joints_deg
            .map(|q| Reference::at(q.to_radians()));
        let sprung: Vec<usize> = (0..w.pads.len())
            .filter(|&i| w.pad_springs[i].is_some())
            .collect();
        assert_eq!(sprung.len(), 3, "f1, f2 and the thumb: {sprung:?}");
        for &near in &sprung {
            let at = w
                .link_pose_mm(w.pads[near].link)
                .unwrap_or_else(|| panic!("pad {near} pose"));
            // 30 mm in front of the pad face's middle: the default 30 mm cylinder's surface is
            // 15 mm from the face, inside the 20 mm reach.
            let face = at * nalgebra::Point3::new(PAD_CENTRE_MM[0] + 30.0, 0.0, PAD_CENTRE_MM[2]);
            if let Some(b) = w.pw.bodies.get_mut(w.object_body) {
                b.set_translation(w.units.point(face.coords.into()), true);
            }
            // A step moves the object's collider there (the gate reads colliders).
            w.pw.step();
            w.drive(&model, &refs, &[], config.gravity_m_s2);
            for &i in &sprung {
                assert_eq!(
                    w.pad_spring_on(i).is_some(),
                    i == near,
                    "pad {i}, object at {near}"
                );
                if i != near {
                    assert_eq!(w.pad_compression_mm(i), 0.0);
                    let link = w.link_pose_mm(w.pads[i].link);
                    assert_eq!(w.pad_pose_mm(i), link, "pad {i} sits on its link");
                }
            }
        }
    }

    #[test]
    fn only_an_extruded_hull_is_cut_into_strips() {
        let tetrahedron = [
            [0.0, 0.0, 0.0],
            [10.0, 0.0, 0.0],
            [0.0, 10.0, 0.0],
            [0.0, 5.0, 10.0],
        ];
        assert!(strip_hull(&tetrahedron, 3, Units::MILLIMETRES).is_none());
        let flat = [[0.0, 1.0, 0.0], [10.0, 1.0, 0.0], [0.0, 1.0, 10.0]];
        assert!(strip_hull(&flat, 3, Units::MILLIMETRES).is_none());
    }
}
