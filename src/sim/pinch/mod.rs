//! The physics speed anchor: two opposed SDH2 fingers pinching a cylinder, rebuilt value for
//! value from the MuJoCo scene `bench/mujoco/pinch.xml` (geometry, masses, inertias, servo
//! gains and torque limits, friction, start pose, dt), simulated with the hand's rapier
//! settings (see [`super::world`]) except the solver iterations ([`PinchOptions`]). Unlike the
//! hand of [`SimHand`](super::SimHand) (kinematic links posed by stiff
//! axis drives, see `super::drive`), the pinch keeps MuJoCo's formulation: dynamic links on a
//! reduced-coordinate multibody with force-based position motors. Its servos are soft
//! (kp 3 N m/rad), so the fingers' compliance is the servo.
//!
//! The fingertip pads are the hand's compliant pads by default ([`PinchPads::Compliant`]):
//! the same elastic-foundation layer on the DSACON32m cells (the pinch's pad profile is the
//! SDH2 fingertip's, in the same link frame). The fingers then have nothing to touch but the
//! object, so they are not rapier bodies: the pads' coupled step (`super::pads::coupling`)
//! integrates their two joints (pinch.xml's masses, inertias and servos) together with the
//! object's 6 dof, linearly implicit, and rapier steps the object (and its contact with the
//! palm). A finger coupled to the pad one step late would ring against it. The other
//! choice is pinch.xml's rigid convex pads with rapier's point contacts and the soft-finger
//! twist friction ([`PinchPads::Rigid`]; MuJoCo's condim 4 torsional friction, 0.002 m, is
//! the twist radius r = 0.002 / 0.4 m = 5 mm).
//!
//! Frames (pinch.xml): f1's base hinge at the origin, f2's at x = 66 mm turned 180 deg about
//! z, z along the stretched fingers, hinge axes along y, so positive angles flex toward the
//! other finger. Only the fingertip pads and a palm box (which catches a dropped object)
//! collide with the object.

mod finger;
mod multibody;

use super::config::MotorOptions;
use super::contact::{PadCollider, RawContact, TwistFriction, pad_contacts};
use super::pads::{CompliantPads, Layer, StepInput};
use super::units::Units;
use crate::tactile::Matrix;
use finger::FingerState;
use multibody::{finger_joint, place_joints};
use nalgebra::{Isometry3, Vector2};
use rapier3d::prelude::*;

/// Pad profile in the distal link's x-z plane (m), pinch.xml's 20 vertices per side: back
/// face x = 3 mm, 16 mm flat at x = 15 mm (z 17.5..33.5 mm), then the 60 mm arc centred at
/// (-45, 33.5) mm up to z = 66.4 mm. The pad is 20.4 mm wide along y.
const PAD_PROFILE_XZ_M: [[f64; 2]; 20] = [
    [0.003, 0.0175],
    [0.015, 0.0175],
    [0.015, 0.0335],
    [0.0149605321, 0.03567591],
    [0.0148421805, 0.0378489574],
    [0.0146451008, 0.0400162833],
    [0.0143695523, 0.0421750365],
    [0.0140158975, 0.0443223768],
    [0.0135846017, 0.0464554792],
    [0.0130762323, 0.0485715375],
    [0.0124914581, 0.0506677678],
    [0.0118310484, 0.0527414122],
    [0.011095872, 0.0547897427],
    [0.0102868962, 0.0568100645],
    [0.00940518526, 0.0587997197],
    [0.0084518991, 0.0607560907],
    [0.0074282919, 0.0626766038],
    [0.00633571029, 0.0645587323],
    [0.00517559168, 0.0664],
    [0.003, 0.0664],
];
/// Half width of the pad along y, m.
const PAD_HALF_WIDTH_M: f32 = 0.0102;
/// x of f2's base hinge, m.
const F2_BASE_X_M: f32 = 0.066;
/// Proximal link length (distal hinge above the proximal one), m.
const PROXIMAL_LENGTH_M: f32 = 0.0865;
/// Proximal link: mass (kg), centre of mass on z (m), principal inertia (kg m^2).
const PROXIMAL: (f64, f64, [f64; 3]) = (
    0.167,
    0.04325,
    [1.128_258_96e-4, 1.128_258_96e-4, 1.739_583_33e-5],
);
/// Distal link: mass (kg), centre of mass on z (m), principal inertia (kg m^2).
const DISTAL: (f64, f64, [f64; 3]) = (0.093, 0.03, [4.011_593_75e-5, 4.011_593_75e-5, 7.502e-6]);
/// Joint range of both hinges, rad.
const JOINT_RANGE_RAD: f64 = std::f64::consts::FRAC_PI_2;
/// Servo: kp (N m/rad), kv proximal and distal (N m s/rad), torque clamp (N m).
const KP: f64 = 3.0;
const KV_PROXIMAL: f64 = 0.1439;
const KV_DISTAL: f64 = 0.03855;
const MAX_TORQUE_NM: f64 = 1.5;
/// Keyframe `pinch`: joint angles (prox, dist) of both fingers and the servo targets, rad.
const START_Q_RAD: [f64; 2] = [-0.085_477_635_2, 0.081_013_444];
const TARGET_Q_RAD: [f64; 2] = [0.015_201_814_3, 0.100_770_581];
/// Object: cylinder radius, half length (m), mass (kg), start position (m), friction.
const OBJECT_RADIUS_M: f32 = 0.025;
const OBJECT_HALF_LENGTH_M: f32 = 0.02;
const OBJECT_MASS_KG: f32 = 0.06;
const OBJECT_START_M: [f64; 3] = [0.033, 0.0, 0.111_716_298];
const FRICTION: f64 = 0.4;
/// MuJoCo's torsional friction coefficient (m) over the sliding one: the twist radius, mm.
const TWIST_RADIUS_MM: f64 = 0.002 / FRICTION * 1000.0;
/// Palm box: centre and half extents, m.
const PALM_CENTRE_M: [f32; 3] = [0.033, 0.0, -0.027];
const PALM_HALF_M: [f32; 3] = [0.06, 0.04, 0.01];

/// The fingertip pads of the pinch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PinchPads {
    /// The hand's compliant pads (`sim::pads`): the SDH2 layer sampled on the DSACON32m
    /// cells, stepped with the fingers and the object (`sim::pads::coupling`).
    #[default]
    Compliant,
    /// pinch.xml's rigid convex pads, rapier's point contacts and the twist friction.
    Rigid,
}

/// Solver settings of the pinch (the rest is the hand's, see `sim::world`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinchOptions {
    /// Physics step, s (pinch.xml: 0.001).
    pub dt_s: f64,
    /// Solver substeps per step (rapier's `num_solver_iterations`).
    pub substeps: usize,
    /// Projected Gauss-Seidel sweeps per substep (rapier's `num_internal_pgs_iterations`).
    pub pgs_iterations: usize,
    /// The fingertip pads.
    pub pads: PinchPads,
}

impl Default for PinchOptions {
    /// The compliant pads at 1 ms (they hold at every step up to 20 ms; the sweeps only
    /// solve the object's contact with the palm). For the rigid pads, 1 substep with 2
    /// sweeps: over `mujoco_bench.py`'s 101 s the object stays within
    /// 0.016 mm of its settled height and comes to rest (0.01 mm/s), as MuJoCo's does (0.007 mm)
    /// and as rapier's 8- and 16-substep solutions do (0.01-0.04 mm). A single sweep ends
    /// 1.3 mm low and still moving; 2-4 substeps with one sweep each creep upward by 3-8 mm
    /// (rapier's penetration correction is solved without friction and walks the object up
    /// the pads: with `friction_in_bias_pass` the creep shrinks about 5x).
    fn default() -> Self {
        PinchOptions {
            dt_s: 0.001,
            substeps: 1,
            pgs_iterations: 2,
            pads: PinchPads::default(),
        }
    }
}

/// How the object sits after some time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinchState {
    /// Simulated time, s.
    pub time_s: f64,
    /// Object centre height, mm.
    pub object_z_mm: f64,
    /// Object linear speed, mm/s.
    pub object_speed_mm_s: f64,
    /// Object angular speed, rad/s.
    pub object_spin_rad_s: f64,
    /// Normal force of each pad on the object (f1, f2), mean over the last 100 steps, N: the
    /// solver's contact force on the rigid pads, the pressure field's on the compliant ones.
    pub pad_forces_n: [f64; 2],
}

/// The pinch scene in rapier.
pub struct Pinch {
    pw: PhysicsWorld,
    /// The rigid pads' colliders (empty with the compliant pads).
    pads: Vec<PadCollider>,
    /// The compliant pads and the fingers they load (`None` for the rigid pads).
    compliant: Option<Compliant>,
    object_body: RigidBodyHandle,
    object_collider: ColliderHandle,
    contacts: Vec<RawContact>,
    twist: TwistFriction,
    steps: u64,
    dt_s: f64,
    /// Pad forces of the last [`FORCE_WINDOW`] steps (ring), N.
    recent_forces_n: Vec<[f64; 2]>,
}

/// The pinch's compliant pads and its fingers, which the pads' coupled step integrates
/// (`sim::pads::coupling`): with nothing else touching them, the fingers need no rapier
/// bodies.
struct Compliant {
    pads: CompliantPads,
    fingers: [FingerState; 2],
    /// Scratch: the pad links' poses a step back and now, mm.
    poses_mm: Vec<Option<(Isometry3<f64>, Isometry3<f64>)>>,
}

/// Steps over which [`PinchState::pad_forces_n`] is averaged (a single step's impulses
/// jitter between the contact points).
const FORCE_WINDOW: usize = 100;

fn vec3(v: [f32; 3]) -> Vector {
    Vector::new(v[0], v[1], v[2])
}

impl Pinch {
    /// Build the scene at the keyframe `pinch` (pads 0.5 mm from the object, squeeze targets
    /// set). `None` when the options are out of range (dt outside 1e-5..0.1 s, substeps or
    /// sweeps outside 1..64).
    pub fn new(options: PinchOptions) -> Option<Pinch> {
        let ok_dt = options.dt_s.is_finite() && (1e-5..=0.1).contains(&options.dt_s);
        if !ok_dt
            || !(1..=64).contains(&options.substeps)
            || !(1..=64).contains(&options.pgs_iterations)
        {
            return None;
        }
        let mut pw = PhysicsWorld::new();
        super::world::set_integration_parameters(
            &mut pw.integration_parameters,
            options.dt_s,
            options.substeps,
            0.1,
            1.0,
        );
        pw.integration_parameters.num_internal_pgs_iterations = options.pgs_iterations;
        pw.gravity = Vector::new(0.0, 0.0, -9.81);
        let hand = InteractionGroups::new(Group::GROUP_1, Group::GROUP_2, InteractionTestMode::And);
        let object =
            InteractionGroups::new(Group::GROUP_2, Group::GROUP_1, InteractionTestMode::And);
        pw.colliders.insert(
            ColliderBuilder::cuboid(PALM_HALF_M[0], PALM_HALF_M[1], PALM_HALF_M[2])
                .translation(vec3(PALM_CENTRE_M))
                .friction(FRICTION as f32)
                .collision_groups(hand),
        );
        let pad_points: Vec<Vector> = [-PAD_HALF_WIDTH_M, PAD_HALF_WIDTH_M]
            .iter()
            .flat_map(|&y| {
                PAD_PROFILE_XZ_M
                    .iter()
                    .map(move |p| Vector::new(p[0] as f32, y, p[1] as f32))
            })
            .collect();
        let pad_shape = SharedShape::convex_hull(&pad_points)?;
        let motor = |kv: f64| MotorOptions {
            stiffness_nm_per_rad: KP,
            damping_nm_s_per_rad: kv,
            max_torque_nm: MAX_TORQUE_NM,
            velocity_limit_deg_s: 1e4,
            acceleration_limit_deg_s2: 1e6,
            integral_per_s: 0.0,
        };
        let limits = [-JOINT_RANGE_RAD, JOINT_RANGE_RAD];
        let mut pads = Vec::with_capacity(2);
        let mut fingers = Vec::with_capacity(2);
        let compliant = options.pads == PinchPads::Compliant;
        for (finger, base) in [
            Pose::IDENTITY,
            Pose::from_parts(
                Vector::new(F2_BASE_X_M, 0.0, 0.0),
                Rotation::from_rotation_z(std::f32::consts::PI),
            ),
        ]
        .into_iter()
        .enumerate()
        {
            if compliant {
                fingers.push(FingerState {
                    base_mm: Units::METRES.iso_mm(&base),
                    q: Vector2::from(START_Q_RAD),
                    qdot: Vector2::zeros(),
                });
                continue;
            }
            let root = pw.bodies.insert(RigidBodyBuilder::fixed().pose(base));
            let link = |(mass, com_z, inertia): (f64, f64, [f64; 3]), pose: Pose| {
                RigidBodyBuilder::dynamic()
                    .pose(pose)
                    .additional_mass_properties(MassProperties::new(
                        Vector::new(0.0, 0.0, com_z as f32),
                        mass as f32,
                        super::world::vector(inertia),
                    ))
                    .can_sleep(false)
            };
            let prox = pw.bodies.insert(link(PROXIMAL, base));
            let dist = pw.bodies.insert(link(
                DISTAL,
                base * Pose::from_translation(Vector::new(0.0, 0.0, PROXIMAL_LENGTH_M)),
            ));
            let joints = [
                (root, prox, Pose::IDENTITY, motor(KV_PROXIMAL), 0),
                (
                    prox,
                    dist,
                    Pose::from_translation(Vector::new(0.0, 0.0, PROXIMAL_LENGTH_M)),
                    motor(KV_DISTAL),
                    1,
                ),
            ];
            let mut handles = Vec::with_capacity(2);
            for (b1, b2, frame1, m, k) in joints {
                let joint = finger_joint(frame1, Vector::Y, limits, Some((m, TARGET_Q_RAD[k])));
                handles.push(pw.multibody_joints.insert(b1, b2, joint, true)?);
            }
            place_joints(
                &mut pw,
                &[(handles[0], START_Q_RAD[0]), (handles[1], START_Q_RAD[1])],
                &[root],
            );
            let collider = pw.colliders.insert_with_parent(
                ColliderBuilder::new(pad_shape.clone())
                    .density(0.0)
                    .friction(FRICTION as f32)
                    .collision_groups(hand),
                dist,
                &mut pw.bodies,
            );
            pads.push(PadCollider {
                collider,
                matrix: [Matrix::F1Distal, Matrix::F2Distal][finger],
                link: finger,
            });
        }
        let object_body = pw.bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(super::world::vector(OBJECT_START_M))
                .can_sleep(false),
        );
        let object_collider = pw.colliders.insert_with_parent(
            ColliderBuilder::cylinder(OBJECT_HALF_LENGTH_M, OBJECT_RADIUS_M)
                .mass(OBJECT_MASS_KG)
                .friction(FRICTION as f32)
                .collision_groups(object),
            object_body,
            &mut pw.bodies,
        );
        let compliant = if compliant {
            // The pads' step applies the object's weight with its impulse.
            if let Some(b) = pw.bodies.get_mut(object_body) {
                b.set_gravity_scale(0.0, true);
            }
            let pad = super::config::PadOptions::SDH2;
            let layer = Layer::calibrated(
                pad.stiffness_n_per_mm,
                pad.dissipation_s_per_m,
                pad.thickness_mm,
            );
            // The fingertip matrices of fingers 1 and 2 on links 0 and 1.
            let list = [(0, 0, Matrix::F1Distal), (1, 1, Matrix::F2Distal)];
            Some(Compliant {
                pads: CompliantPads::new(layer, &list, pad.samples_per_cell),
                fingers: [*fingers.first()?, *fingers.get(1)?],
                poses_mm: vec![None; 2],
            })
        } else {
            None
        };
        Some(Pinch {
            pw,
            pads,
            compliant,
            object_body,
            object_collider,
            contacts: Vec::new(),
            twist: TwistFriction::new(1.0),
            steps: 0,
            dt_s: options.dt_s,
            recent_forces_n: Vec::with_capacity(FORCE_WINDOW),
        })
    }

    /// Advance by `n` physics steps (rigid pads: twist friction from the last contacts, the
    /// rapier step, reading the pad contacts; compliant pads: the patches' loads as joints,
    /// the rapier step).
    pub fn step(&mut self, n: u64) {
        for _ in 0..n {
            let f = if self.compliant.is_some() {
                self.step_compliant()
            } else {
                self.step_rigid()
            };
            let slot = (self.steps % FORCE_WINDOW as u64) as usize;
            if self.recent_forces_n.len() < FORCE_WINDOW {
                self.recent_forces_n.push(f);
            } else {
                self.recent_forces_n[slot] = f;
            }
            self.steps += 1;
        }
    }

    /// One step on the rigid pads; the pads' normal forces, N.
    fn step_rigid(&mut self) -> [f64; 2] {
        self.twist.apply(
            &mut self.pw,
            self.object_body,
            self.pads.len(),
            &self.contacts,
            FRICTION,
            TWIST_RADIUS_MM,
        );
        self.pw.step();
        pad_contacts(
            &self.pw,
            &self.pads,
            self.object_collider,
            1.0,
            &mut self.contacts,
            None,
        );
        let mut f = [0.0; 2];
        for c in &self.contacts {
            f[c.pad] += c.force_n;
        }
        f
    }

    /// One step on the compliant pads; the pads' normal forces at the step's end, N.
    fn step_compliant(&mut self) -> [f64; 2] {
        let Some(c) = self.compliant.as_mut() else {
            return [0.0; 2];
        };
        let u = Units::METRES;
        let h = self.dt_s;
        // The samples sit at the pad links' poses now; the poses a step back along the
        // joints' rates give the pads' velocity.
        for (slot, f) in c.poses_mm.iter_mut().zip(&c.fingers) {
            let back = f.links_mm(&(f.q - f.qdot * h))[1];
            let now = f.links_mm(&f.q)[1];
            *slot = Some((back, now));
        }
        let models = c.fingers.map(|f| f.model(h));
        let input = StepInput {
            link_poses_mm: &c.poses_mm,
            object_body: self.object_body,
            object_collider: self.object_collider,
            units: u,
            gravity_m_s2: [0.0, 0.0, -9.81],
            mu: FRICTION,
            h_s: h,
        };
        if let Some(qdot) = c.pads.step_coupled(&mut self.pw, &input, &models) {
            for (f, qd) in c.fingers.iter_mut().zip(qdot) {
                f.advance(qd, h);
            }
        }
        self.pw.step();
        let mut f = [0.0; 2];
        for (pad, slot) in f.iter_mut().enumerate() {
            if let Some(p) = c.pads.patch_of(pad) {
                *slot = p.sample_force_n.iter().sum();
            }
        }
        f
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.dt_s
    }

    /// The object and the pad forces now.
    pub fn state(&self) -> PinchState {
        let mut pad_forces_n = [0.0; 2];
        let n = self.recent_forces_n.len().max(1) as f64;
        for f in &self.recent_forces_n {
            pad_forces_n[0] += f[0] / n;
            pad_forces_n[1] += f[1] / n;
        }
        let b = self.pw.bodies.get(self.object_body);
        let m = |v: f32| f64::from(v) * 1000.0;
        PinchState {
            time_s: self.time_s(),
            object_z_mm: b.map_or(f64::NAN, |b| m(b.translation().z)),
            object_speed_mm_s: b.map_or(f64::NAN, |b| m(b.linvel().length())),
            object_spin_rad_s: b.map_or(f64::NAN, |b| f64::from(b.angvel().length())),
            pad_forces_n,
        }
    }
}

/// The hold rule of `mujoco_bench.py`: the object within 2 mm of its settled height, slower
/// than 1 mm/s and 0.1 rad/s.
pub fn pinch_holds(settled_z_mm: f64, s: &PinchState) -> bool {
    (s.object_z_mm - settled_z_mm).abs() <= 2.0
        && s.object_speed_mm_s <= 1.0
        && s.object_spin_rad_s <= 0.1
}
