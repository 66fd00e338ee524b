//! The rapier world built from the [`HandModel`]: a fixed palm as multibody root, dynamic
//! finger links on revolute multibody joints with force-based position motors, the base
//! mimic as a dof coupling, and the object.
//!
//! rapier works in the paper's world frame in f32, in metres or millimetres depending on the
//! object ([`Units`]); everything leaving this module is converted back to mm, N and f64.

use super::config::{MotorOptions, SimConfig};
pub(crate) use super::contact::{PadCollider, RawContact};
use super::contact::{TwistFriction, pad_contacts};
use super::model::{HandModel, Primitive, WORLD_FROM_PALM_MM};
use super::objects::insert_object;
pub(crate) use super::units::Units;
use crate::hand::{Axis, NUM_AXES};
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
fn motor_of(config: &SimConfig, axis: Axis) -> MotorOptions {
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

/// The solver settings shared by the hand and the pinch bench: `dt`, substeps, `length_unit`
/// 0.1 m (in a world of `units_per_m` length units per metre), no contact recycling (the
/// tactile model needs fresh points), Coulomb friction, and the penetration left uncorrected.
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
    // Unit-free (an error over the length unit).
    ip.contact_recycling = false;
    ip.friction_model = FrictionModel::Coulomb;
    ip.normalized_allowed_linear_error =
        (allowed_penetration_mm / 1000.0) as f32 / LENGTH_UNIT_M as f32;
}

/// A finger joint: revolute about `axis` (unit, in the joint frame) at the joint frame
/// `frame1` of the parent body (the child's frame is the joint frame), limits in rad, no
/// contacts between the two links, and optionally a force-based position servo (gains and
/// torque limit of `motor`, N*m, in a world of `units_per_m` length units per metre) with
/// its first target, rad.
pub(crate) fn finger_joint(
    frame1: Pose,
    axis: Vector,
    limits_rad: [f64; 2],
    motor: Option<(MotorOptions, f64)>,
    units_per_m: f64,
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
        let nm = units_per_m * units_per_m;
        builder = builder
            .motor_model(JointAxis::AngX, MotorModel::ForceBased)
            .motor_position(
                JointAxis::AngX,
                target_rad as f32,
                (m.stiffness_nm_per_rad * nm) as f32,
                (m.damping_nm_s_per_rad * nm) as f32,
            )
            .motor_max_force(JointAxis::AngX, (m.max_torque_nm * nm) as f32);
    }
    builder.build()
}

/// Displace multibody joints from 0 to these angles (rad), then place the bodies of the
/// multibodies rooted at `roots` by forward kinematics.
pub(crate) fn place_joints(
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
            (SharedShape::convex_hull(&pts)?, UnitQuaternion::identity())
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

/// One actuated or mimic joint in rapier.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Actuator {
    pub handle: MultibodyJointHandle,
    pub motor: MotorOptions,
}

/// The elastomer of a fingertip pad in rapier: a light body carrying the pad's colliders on
/// a spring-loaded prismatic multibody joint along the link's +x (the pad's outward normal
/// on its flat part). Its frame coincides with the link frame when uncompressed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PadSpring {
    pub body: RigidBodyHandle,
    pub handle: MultibodyJointHandle,
}

/// The rapier side of the simulated hand.
pub(crate) struct World {
    pub pw: PhysicsWorld,
    pub links: Vec<LinkBody>,
    pub pads: Vec<PadCollider>,
    /// The spring of each entry of `pads` that sits on a fingertip (distal) link.
    pub pad_springs: Vec<Option<PadSpring>>,
    pub actuators: [Actuator; NUM_AXES],
    pub object_body: RigidBodyHandle,
    pub object_collider: ColliderHandle,
    /// The world's length unit.
    pub units: Units,
    /// The pads' static twist friction state.
    pub twist: TwistFriction,
}

/// Why the world could not be built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum BuildError {
    /// A convex hull could not be built (degenerate point set).
    DegenerateShape(String),
    /// rapier refused a multibody joint (not a tree).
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
        let g = config.gravity_m_s2;
        pw.gravity = u.si(g);

        let world_from_palm = Isometry3::translation(
            WORLD_FROM_PALM_MM[0],
            WORLD_FROM_PALM_MM[1],
            WORLD_FROM_PALM_MM[2],
        );
        let palm = pw
            .bodies
            .insert(RigidBodyBuilder::fixed().pose(u.pose(&world_from_palm)));
        let mut links: Vec<Option<LinkBody>> = vec![None; model.links.len()];
        links[0] = Some(LinkBody {
            body: palm,
            body_from_link_mm: Isometry3::identity(),
        });
        let mut mounts: Vec<Option<RigidBodyHandle>> = vec![None; model.joints.len()];
        let mut joint_handles: Vec<Option<(MultibodyJointHandle, usize)>> =
            vec![None; model.joints.len()];

        for (ji, j) in model.joints.iter().enumerate() {
            let Some(parent) = links[j.parent] else {
                return Err(BuildError::Joint(format!(
                    "joint `{}` has no parent body",
                    j.name
                )));
            };
            let parent_from_joint = parent.body_from_link_mm * j.parent_from_joint_mm;
            let Some(axis) = j.axis else {
                links[j.child] = Some(LinkBody {
                    body: parent.body,
                    body_from_link_mm: parent_from_joint,
                });
                continue;
            };
            let link = &model.links[j.child];
            let mprops = MassProperties::new(
                u.point(link.com_mm),
                link.mass_kg as f32,
                vector(link.inertia_kg_m2.map(|i| f64::from(u.inertia(i)))),
            );
            let body = pw.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(u.pose(&(world_from_palm * parent_from_joint)))
                    .additional_mass_properties(mprops)
                    .can_sleep(false),
            );
            let a = Vector::new(axis.x as f32, axis.y as f32, axis.z as f32);
            let motor = j
                .sdh_axis
                .filter(|_| j.mimic.is_none())
                .map(|ax| (motor_of(config, ax), 0.0));
            let joint = finger_joint(
                u.pose(&parent_from_joint),
                a,
                j.limits_rad,
                motor,
                u.per_m(),
            );
            // Each branch leaving the palm gets its own fixed mount body, so that each is a
            // separate (smaller, cheaper) multibody; a mimic joint shares its leader's mount
            // (couplings only work inside one multibody).
            let mut parent_body = parent.body;
            if parent.body == palm {
                parent_body = match j.mimic.and_then(|mm| mounts[mm.leader]) {
                    Some(m) => m,
                    None => pw
                        .bodies
                        .insert(RigidBodyBuilder::fixed().pose(u.pose(&world_from_palm))),
                };
                mounts[ji] = Some(parent_body);
            }
            let handle = pw
                .multibody_joints
                .insert(parent_body, body, joint, true)
                .ok_or_else(|| BuildError::Joint(format!("rapier refused joint `{}`", j.name)))?;
            let link_id = pw.multibody_joints.get(handle).map_or(0, |(_, id)| id);
            joint_handles[ji] = Some((handle, link_id));
            links[j.child] = Some(LinkBody {
                body,
                body_from_link_mm: Isometry3::identity(),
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
        let pad_opts = config.physics.fingertip_pad;
        let mut springs: Vec<Option<PadSpring>> = vec![None; model.links.len()];
        for (li, link) in model.links.iter().enumerate() {
            let is_fingertip = link.matrix.is_some_and(|m| m % 2 == 1);
            if !is_fingertip || link.collisions.is_empty() {
                continue;
            }
            let lb = links[li];
            let Some(link_pose) = pw.bodies.get(lb.body).map(|b| *b.position()) else {
                continue;
            };
            let mass_kg = pad_opts.mass_g / 1000.0;
            // A thin plate on the pad face (x ~ 14.8 mm, z ~ 35 mm in the link frame).
            let plate = MassProperties::new(
                u.point([14.8, 0.0, 35.0]),
                mass_kg as f32,
                Vector::splat(u.inertia(mass_kg * 4e-4)),
            );
            let body = pw.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(link_pose * u.pose(&lb.body_from_link_mm))
                    .additional_mass_properties(plate)
                    .can_sleep(false),
            );
            // N/m and N*s/m are kg/s^2 and kg/s: the same numbers in any length unit.
            let k = pad_opts.stiffness_n_per_mm * 1000.0;
            let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
                .local_frame1(u.pose(&lb.body_from_link_mm))
                .local_frame2(Pose::IDENTITY)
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
            let handle = pw
                .multibody_joints
                .insert(lb.body, body, joint, true)
                .ok_or_else(|| {
                    BuildError::Joint(format!("rapier refused the pad of `{}`", link.name))
                })?;
            springs[li] = Some(PadSpring { body, handle });
        }

        // Colliders of the hand: only against the object.
        let hand_groups =
            InteractionGroups::new(HAND_GROUP, OBJECT_GROUP, InteractionTestMode::And);
        let mut pads = Vec::new();
        let mut pad_springs = Vec::new();
        for (li, link) in model.links.iter().enumerate() {
            let mut lb = links[li];
            if let Some(sp) = springs[li] {
                lb = LinkBody {
                    body: sp.body,
                    body_from_link_mm: Isometry3::identity(),
                };
            }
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
                    pad_springs.push(springs[li]);
                }
            }
        }

        // Coupling and initial configuration.
        let mut actuators = Vec::with_capacity(NUM_AXES);
        for a in Axis::ALL {
            let (handle, _) = joint_handles[model.axis_joints[a.index()]].ok_or_else(|| {
                BuildError::Joint(format!("axis {} has no rapier joint", a.index()))
            })?;
            actuators.push(Actuator {
                handle,
                motor: motor_of(config, a),
            });
        }
        let actuators: [Actuator; NUM_AXES] = actuators
            .try_into()
            .map_err(|_| BuildError::Joint("wrong number of actuators".to_owned()))?;
        let q0 = config.initial_joints_deg.map(f64::to_radians);
        for (ji, j) in model.joints.iter().enumerate() {
            let (Some(mm), Some((_, link_id))) = (j.mimic, joint_handles[ji]) else {
                continue;
            };
            let (lh, llink) = joint_handles[mm.leader].ok_or_else(|| {
                BuildError::Joint(format!("mimic leader of `{}` missing", j.name))
            })?;
            let tree_of = |link: usize| {
                pw.multibody_joints
                    .rigid_body_link(links[link].body)
                    .map(|l| l.multibody)
            };
            let same = tree_of(j.child).is_some()
                && tree_of(j.child) == tree_of(model.joints[mm.leader].child);
            let Some((mb, _)) = pw.multibody_joints.get_mut(lh).filter(|_| same) else {
                return Err(BuildError::Joint(format!(
                    "`{}` and its mimic leader are not in one multibody",
                    j.name
                )));
            };
            mb.add_dof_coupling(MultibodyDofCoupling {
                link1: llink,
                dof1: 0,
                axis1: 3,
                link2: link_id,
                dof2: 0,
                axis2: 3,
                coeff: mm.multiplier as f32,
                offset: mm.offset_rad as f32,
            });
        }
        let object_body = insert_object(&mut pw, config, u, OBJECT_GROUP, HAND_GROUP)?;
        let object_collider = pw
            .colliders
            .iter()
            .find(|(_, c)| c.parent() == Some(object_body))
            .map(|(h, _)| h)
            .ok_or_else(|| BuildError::DegenerateShape("object".to_owned()))?;
        let mut world = World {
            pw,
            links,
            pads,
            pad_springs,
            actuators,
            object_body,
            object_collider,
            units: u,
            twist: TwistFriction::new(u.per_m()),
        };
        // Initial joint angles: displace each joint from 0, then place the bodies.
        let PhysicsWorld {
            multibody_joints,
            bodies,
            ..
        } = &mut world.pw;
        for (ji, j) in model.joints.iter().enumerate() {
            let Some((handle, _)) = joint_handles[ji] else {
                continue;
            };
            let q = match (j.mimic, j.sdh_axis) {
                (Some(mm), _) => {
                    let leader = model.joints[mm.leader]
                        .sdh_axis
                        .map_or(0.0, |a| q0[a.index()]);
                    mm.multiplier * leader + mm.offset_rad
                }
                (None, Some(a)) => q0[a.index()],
                (None, None) => 0.0,
            };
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
        for mount in mounts.iter().flatten() {
            let Some(id) = multibody_joints
                .rigid_body_link(*mount)
                .map(|l| l.multibody)
            else {
                continue;
            };
            if let Some(mb) = multibody_joints.get_multibody_mut(id) {
                mb.forward_kinematics(bodies, true);
                mb.update_rigid_bodies(bodies, true);
            }
        }
        for a in Axis::ALL {
            world.set_motor_target(a, q0[a.index()], 0.0);
        }
        Ok(world)
    }

    /// Measured angle of an axis, rad.
    pub fn joint_angle(&self, axis: Axis) -> f64 {
        let h = self.actuators[axis.index()].handle;
        self.pw
            .multibody_joints
            .get(h)
            .and_then(|(mb, id)| mb.link(id))
            .map_or(0.0, |l| f64::from(l.joint().coords()[3]))
    }

    /// Set the servo reference of an axis: angle, rad, and velocity, rad/s (the motor gains
    /// stay as configured).
    pub fn set_motor_target(&mut self, axis: Axis, target_rad: f64, velocity_rad_s: f64) {
        let act = self.actuators[axis.index()];
        if let Some((mb, id)) = self.pw.multibody_joints.get_mut(act.handle)
            && let Some(l) = mb.link_mut(id)
        {
            l.joint.data.set_motor(
                JointAxis::AngX,
                target_rad as f32,
                velocity_rad_s as f32,
                self.units.torque(act.motor.stiffness_nm_per_rad),
                self.units.torque(act.motor.damping_nm_s_per_rad),
            );
        }
    }

    /// Compression of pad `pad` (an index into `pads`), mm: 0 for a rigid pad.
    pub fn pad_compression_mm(&self, pad: usize) -> f64 {
        let Some(Some(sp)) = self.pad_springs.get(pad) else {
            return 0.0;
        };
        self.pw
            .multibody_joints
            .get(sp.handle)
            .and_then(|(mb, id)| mb.link(id))
            .map_or(0.0, |l| -self.units.length_mm(l.joint().coords()[0]))
    }

    /// Pose of the frame of pad `pad` in the world (mm): its link's frame, moved with the
    /// elastomer's compression for a fingertip pad.
    pub fn pad_pose_mm(&self, pad: usize) -> Option<Isometry3<f64>> {
        match self.pad_springs.get(pad).copied().flatten() {
            Some(sp) => self
                .pw
                .bodies
                .get(sp.body)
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
