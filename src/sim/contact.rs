//! Pad contacts read from rapier's solver manifolds, and the soft-finger twist friction that
//! rapier's point contacts lack. Shared by the hand ([`super::world`]) and the pinch
//! bench ([`super::pinch`]).

use rapier3d::prelude::*;

use crate::tactile::Matrix;

/// A collider that carries a tactile pad.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PadCollider {
    /// The collider.
    pub collider: ColliderHandle,
    /// Tactile matrix.
    pub matrix: Matrix,
    /// Model link index.
    pub link: usize,
}

/// A contact point read from the solver manifolds, pad side, world frame (rapier units).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RawContact {
    pub pad: usize,
    pub point: Vector,
    /// Unit normal from the pad toward the object.
    pub normal: Vector,
    pub force_n: f64,
}

/// Solver contacts of every pad with the object from the last step (`truth`: the points
/// that carry impulse), and the points the tactile model loads (`samples`, when asked for):
/// each manifold's total force shared equally by its distinct touching points (dist <= 0 or
/// impulse > 0), with a two-point (line) contact resampled every 1.7 mm along its segment.
/// The solver's split of a line contact's force between its two end points is arbitrary;
/// the pad sees the line.
pub(crate) fn pad_contacts(
    pw: &PhysicsWorld,
    pads: &[PadCollider],
    object_collider: ColliderHandle,
    units_per_m: f64,
    truth: &mut Vec<RawContact>,
    mut samples: Option<&mut Vec<RawContact>>,
) {
    truth.clear();
    if let Some(s) = samples.as_deref_mut() {
        s.clear();
    }
    let dt = f64::from(pw.integration_parameters.dt);
    let np = &pw.narrow_phase;
    let mut touching: Vec<Vector> = Vec::with_capacity(8);
    for (pi, pad) in pads.iter().enumerate() {
        let Some(pair) = np.contact_pair(pad.collider, object_collider) else {
            continue;
        };
        if !pair.has_any_active_contact() {
            continue;
        }
        let (Some(c1), Some(c2)) = (
            pw.colliders.get(pair.collider1),
            pw.colliders.get(pair.collider2),
        ) else {
            continue;
        };
        let sign = if pair.collider1 == pad.collider {
            1.0
        } else {
            -1.0
        };
        for m in pair.solver_manifolds() {
            let pos1 = m
                .subshape_pos1()
                .map_or(*c1.position(), |s| *c1.position() * *s);
            let pos2 = m
                .subshape_pos2()
                .map_or(*c2.position(), |s| *c2.position() * *s);
            let normal = m.data.normal * sign;
            let mut total = 0.0;
            touching.clear();
            for c in &m.points {
                let point = (pos1 * c.local_p1 + pos2 * c.local_p2) * 0.5;
                if c.data.impulse > 0.0 {
                    let force_n = f64::from(c.data.impulse) / dt / units_per_m;
                    total += force_n;
                    truth.push(RawContact {
                        pad: pi,
                        point,
                        normal,
                        force_n,
                    });
                }
                // Manifolds repeat points; merge those closer than 0.5 mm.
                if (c.data.impulse > 0.0 || c.dist <= 0.0)
                    && touching
                        .iter()
                        .all(|q| (*q - point).length() > (5e-4 * units_per_m) as f32)
                {
                    touching.push(point);
                }
            }
            let Some(samples) = samples.as_deref_mut() else {
                continue;
            };
            if total <= 0.0 || touching.is_empty() {
                continue;
            }
            if let [a, b] = touching[..] {
                let n = ((b - a).length() / (0.0017 * units_per_m) as f32)
                    .ceil()
                    .max(1.0) as usize;
                let share = total / (n + 1) as f64;
                for k in 0..=n {
                    let point = a + (b - a) * (k as f32 / n as f32);
                    samples.push(RawContact {
                        pad: pi,
                        point,
                        normal,
                        force_n: share,
                    });
                }
            } else {
                let share = total / touching.len() as f64;
                for &point in &touching {
                    samples.push(RawContact {
                        pad: pi,
                        point,
                        normal,
                        force_n: share,
                    });
                }
            }
        }
    }
}

/// Fraction of the held twist error corrected per physics step (Baumgarte-style).
const TWIST_CORRECTION_PER_STEP: f64 = 0.2;

/// Soft-finger twist friction on the object, from the last step's pad contacts. Per pad, an
/// angular impulse about the pad's force-weighted contact normal, bounded by
/// `mu * N * radius * dt`, that stops the object's spin about it and undoes the twist it has
/// accumulated since the pad stuck: static friction, so a steady torque about the grasp axis
/// (gravity on an off-axis centre of mass) does not make the object creep. When the bound is
/// reached the pad slips and every pad's held twist is forgotten. The fingers' own spin
/// about their pad normals is taken as zero (their joint axes lie in the pad planes).
#[derive(Debug, Clone)]
pub(crate) struct TwistFriction {
    /// Length units per metre of the world it acts in.
    units_per_m: f64,
    /// Twist of the object about each pad's normal since the pad stuck, rad.
    held_rad: Vec<f64>,
    /// Scratch of one step: (pad, normal, force) of each pad in contact (kept to reuse its
    /// allocation on the physics hot path).
    axes: Vec<(usize, Vector, f64)>,
}

impl TwistFriction {
    /// No pad holding a twist yet, in a world of `units_per_m` length units per metre.
    pub(crate) fn new(units_per_m: f64) -> Self {
        TwistFriction {
            units_per_m,
            held_rad: Vec::new(),
            axes: Vec::new(),
        }
    }

    /// Apply one step's twist friction to `object_body` (before the rapier step).
    pub(crate) fn apply(
        &mut self,
        pw: &mut PhysicsWorld,
        object_body: RigidBodyHandle,
        pads: usize,
        contacts: &[RawContact],
        mu: f64,
        radius_mm: f64,
    ) {
        let units_per_m = self.units_per_m;
        self.held_rad.resize(pads, 0.0);
        // Nothing touches: leave the body alone (get_mut marks it modified for the pipeline).
        if radius_mm <= 0.0 || mu <= 0.0 || contacts.is_empty() {
            self.held_rad.fill(0.0);
            return;
        }
        let dt = f64::from(pw.integration_parameters.dt);
        let Some(body) = pw.bodies.get_mut(object_body) else {
            return;
        };
        if !body.is_dynamic() {
            return;
        }
        // The twist each pad held through the last step, from the spin the step ended with
        // (positions integrate that velocity), before any of this step's impulses.
        let spin_of = |body: &RigidBody, n: Vector| f64::from(body.angvel().dot(n));
        self.axes.clear();
        for (pad, held) in self.held_rad.iter_mut().enumerate() {
            let (mut weighted, mut force_n) = (Vector::ZERO, 0.0);
            for c in contacts.iter().filter(|c| c.pad == pad) {
                weighted += c.normal * c.force_n as f32;
                force_n += c.force_n;
            }
            let n = weighted.normalize_or_zero();
            if force_n <= 0.0 || n == Vector::ZERO {
                *held = 0.0;
            } else {
                *held += spin_of(body, n) * dt;
                self.axes.push((pad, n, force_n));
            }
        }
        let mut slipped = false;
        for &(pad, n, force_n) in &self.axes {
            let held = &mut self.held_rad[pad];
            let inv_inertia =
                f64::from(n.dot(body.mass_properties().effective_world_inv_inertia * n));
            if inv_inertia <= 0.0 {
                *held = 0.0;
                continue;
            }
            // Earlier pads' impulses of this step included in the spin.
            let wanted = (spin_of(body, n) + TWIST_CORRECTION_PER_STEP * *held / dt) / inv_inertia;
            // mu * N * r * dt in kg*m^2/s, in the world's length unit.
            let limit = mu * force_n * radius_mm * 1e-3 * dt * units_per_m * units_per_m;
            slipped |= wanted.abs() > limit;
            body.apply_torque_impulse(-n * wanted.clamp(-limit, limit) as f32, false);
        }
        if slipped {
            // One pad slipping lets the object turn: every pad holds from the new attitude
            // (pads forgetting one at a time would pull against each other).
            self.held_rad.fill(0.0);
        }
    }
}
