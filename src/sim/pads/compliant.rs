//! The fingertip pads as compliant contacts owned by the simulator: each sample of each pad's
//! layer ([`super::samples`]) is indented by the object (parry's point projection onto the
//! object's collider shape, so any `dyn Shape` works: primitives, hulls, meshes), pushes with
//! the layer's pressure ([`super::layer`]) and holds with its stick anchor; the pads' forces
//! are linearised over the object's 6 dof and stepped implicitly ([`super::implicit`]) as one
//! impulse on the rapier body; their reaction loads the fingers' axis drives, and the same
//! per-sample forces are the tactile image.

use super::implicit::{self, Body, Loaded};
use super::layer::{Layer, SHEAR_FRACTION, stick_or_slide};
use super::query::ObjectQuery;
use super::samples::{PadSample, pad_samples};
use crate::sim::contact::RawContact;
use crate::sim::units::Units;
use crate::tactile::Matrix;
use nalgebra::{Isometry3, Matrix3, Point3, Vector3, Vector6};
use rapier3d::prelude::*;

/// Active-set passes of the stick/slip decision per step.
pub(super) const FRICTION_PASSES: usize = 2;

/// One fingertip pad's patch: its samples, their anchors and last forces.
#[derive(Debug, Clone)]
pub(crate) struct Patch {
    /// Index of the pad in the world's pad list.
    pub pad: usize,
    /// Model link carrying it.
    pub link: usize,
    samples: Vec<PadSample>,
    /// The samples' bounding sphere in the link frame: centre and radius, mm.
    centre_link_mm: Point3<f64>,
    radius_mm: f64,
    /// Each sample's stick anchor: the object's material point (object frame, mm) that the
    /// sample holds, while it is loaded.
    anchors: Vec<Option<Vector3<f64>>>,
    /// Each sample's point in the object's frame (mm) when its distance to the object was
    /// last found, and that distance's lower bound (mm, 0 when it was inside): the distance
    /// is 1-Lipschitz, so while the point has moved less than that, it is still outside and
    /// its query is skipped.
    clearance: Vec<(Vector3<f64>, f64)>,
    /// Each sample's query hint (the hull faces its line crossed last time).
    hints: Vec<[usize; 2]>,
    /// Each sample's normal force at the end of the last step, N.
    pub sample_force_n: Vec<f64>,
    /// The patch's total force on the object at the end of the last step, world, N.
    pub force_n: Vector3<f64>,
    /// Its force-weighted point, world, mm.
    pub point_mm: Point3<f64>,
    /// Sum of the loaded samples' normal stiffness, N/mm.
    pub stiffness_n_per_mm: f64,
    /// Deepest indentation, mm.
    pub depth_mm: f64,
}

impl Patch {
    /// The samples with the cell each is read by.
    pub fn samples(&self) -> &[PadSample] {
        &self.samples
    }

    /// The patch as one contact for the axis drives and the release rule (`None` unloaded).
    pub fn as_contact(&self, units: Units) -> Option<RawContact> {
        let f = self.force_n.norm();
        if f.is_nan() || f <= 0.0 {
            return None;
        }
        let n = self.force_n / f;
        let p = self.point_mm;
        Some(RawContact {
            pad: self.pad,
            point: units.point([p.x, p.y, p.z]),
            normal: Vector::new(n.x as f32, n.y as f32, n.z as f32),
            force_n: f,
        })
    }
}

/// The object as the implicit steps see it: at its centre of mass, SI.
pub(super) fn object_body(body: &RigidBody, u: Units) -> Body {
    let per_m = u.per_m();
    let mp = body.mass_properties();
    let inv_i = mp.effective_world_inv_inertia;
    let col = |e: Vector| {
        let c = inv_i * e;
        Vector3::new(f64::from(c.x), f64::from(c.y), f64::from(c.z)) * per_m * per_m
    };
    let w = body.angvel();
    Body {
        inv_mass_per_kg: f64::from(mp.effective_inv_mass.x),
        inv_inertia: Matrix3::from_columns(&[col(Vector::X), col(Vector::Y), col(Vector::Z)]),
        linvel_m_s: Vector3::from(u.mm(body.linvel())) / 1000.0,
        angvel_rad_s: Vector3::new(f64::from(w.x), f64::from(w.y), f64::from(w.z)),
    }
}

/// The samples whose stick force at the step's end (`end_force` of the sample's index and
/// scratch) would leave the friction cone slide, on its bound; `true` if any changed.
pub(super) fn slide_outside_the_cone(
    active: &mut [Active],
    end_force: impl Fn(usize, &Active) -> Vector3<f64>,
    mu: f64,
) -> bool {
    let mut changed = false;
    for (i, a) in active.iter_mut().enumerate() {
        if a.loaded.tangent_stiffness_n_per_m == 0.0 {
            continue;
        }
        let f1 = end_force(i, a);
        let n = a.loaded.normal;
        let fn1 = n.dot(&f1).max(0.0);
        let ft1 = f1 - n * n.dot(&f1);
        if ft1.norm() > mu * fn1 * (1.0 + 1e-9) {
            let fn0 = n.dot(&a.loaded.force_n);
            let dir = ft1 / ft1.norm();
            a.loaded.force_n = n * fn0 + dir * a.limit_n;
            a.loaded.tangent_stiffness_n_per_m = 0.0;
            a.loaded.tangent_damping_n_s_per_m = 0.0;
            changed = true;
        }
    }
    changed
}

/// Distance from `p` to the box `lo..hi` (0 inside), mm.
fn box_distance_mm(lo: &[f64; 3], hi: &[f64; 3], p: &Point3<f64>) -> f64 {
    (0..3)
        .map(|i| (lo[i] - p[i]).max(p[i] - hi[i]).max(0.0).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// What a step needs from the world.
pub(crate) struct StepInput<'a> {
    /// Each pad link's pose at the step's start and end, world, mm (by link index).
    pub link_poses_mm: &'a [Option<(Isometry3<f64>, Isometry3<f64>)>],
    /// The object's body and collider.
    pub object_body: RigidBodyHandle,
    pub object_collider: ColliderHandle,
    /// The world's length unit.
    pub units: Units,
    /// Gravity, m/s^2. The pads' step applies the object's weight itself, as part of its
    /// impulse (the object's rapier gravity scale is 0): rapier integrates gravity once per
    /// substep, which over several substeps does not move the object by `h v1` as the
    /// implicit step assumes, and a resting object would settle short of its weight's depth.
    pub gravity_m_s2: [f64; 3],
    /// Friction coefficient pad-object.
    pub mu: f64,
    /// Step, s.
    pub h_s: f64,
}

/// Scratch of one loaded sample.
#[derive(Debug, Clone, Copy)]
pub(super) struct Active {
    pub patch: usize,
    pub sample: usize,
    pub loaded: Loaded,
    pub limit_n: f64,
    pub world_mm: Point3<f64>,
}

/// The compliant pads of a hand.
#[derive(Debug, Clone)]
pub(crate) struct CompliantPads {
    pub(super) layer: Layer,
    /// The object's geometry for the samples' queries (built at the first step).
    query: Option<ObjectQuery>,
    pub patches: Vec<Patch>,
    pub(super) active: Vec<Active>,
    /// Scratch: the active samples' linearisations handed to the implicit step.
    loaded: Vec<Loaded>,
}

impl CompliantPads {
    /// Patches for the given (pad index, link, matrix) triples, `per_cell` samples a side.
    pub fn new(layer: Layer, pads: &[(usize, usize, Matrix)], per_cell: usize) -> CompliantPads {
        let patches = pads
            .iter()
            .map(|&(pad, link, matrix)| {
                let samples = pad_samples(&matrix.layout(), per_cell);
                let n = samples.len();
                let centre = samples
                    .iter()
                    .fold(Vector3::zeros(), |c, s| c + Vector3::from(s.link_mm))
                    / n.max(1) as f64;
                let radius_mm = samples
                    .iter()
                    .map(|s| (Vector3::from(s.link_mm) - centre).norm())
                    .fold(0.0, f64::max);
                Patch {
                    pad,
                    link,
                    samples,
                    centre_link_mm: Point3::from(centre),
                    radius_mm,
                    anchors: vec![None; n],
                    clearance: vec![(Vector3::zeros(), 0.0); n],
                    hints: vec![[0; 2]; n],
                    sample_force_n: vec![0.0; n],
                    force_n: Vector3::zeros(),
                    point_mm: Point3::origin(),
                    stiffness_n_per_mm: 0.0,
                    depth_mm: 0.0,
                }
            })
            .collect();
        CompliantPads {
            layer,
            query: None,
            patches,
            active: Vec::new(),
            loaded: Vec::new(),
        }
    }

    /// The patch of pad `pad`, if it is compliant.
    pub fn patch_of(&self, pad: usize) -> Option<&Patch> {
        self.patches.iter().find(|p| p.pad == pad)
    }

    /// Record each loaded sample's force at the step's end (`end_force` of its index and
    /// scratch): its normal part for the image, the patches' total force and their
    /// force-weighted points.
    pub(super) fn record_forces(&mut self, end_force: impl Fn(usize, &Active) -> Vector3<f64>) {
        let mut weight = vec![0.0; self.patches.len()];
        let mut point = vec![Vector3::zeros(); self.patches.len()];
        for (i, a) in self.active.iter().enumerate() {
            let f = end_force(i, a);
            let fn1 = a.loaded.normal.dot(&f).max(0.0);
            let p = &mut self.patches[a.patch];
            p.sample_force_n[a.sample] = fn1;
            p.force_n += f;
            weight[a.patch] += fn1;
            point[a.patch] += a.world_mm.coords * fn1;
        }
        for (i, p) in self.patches.iter_mut().enumerate() {
            if weight[i] > 0.0 {
                p.point_mm = Point3::from(point[i] / weight[i]);
            }
        }
    }

    /// One step, before rapier's: the pads' forces on the object at the links' end-of-step
    /// poses, stepped implicitly and applied as an impulse (if the object is dynamic).
    pub fn step(&mut self, pw: &mut PhysicsWorld, input: &StepInput<'_>) {
        if !self.gather(pw, input) {
            return;
        }
        self.solve(pw, input);
    }

    /// Find the loaded samples at the links' end-of-step poses and linearise them
    /// (`self.active`). `false` when the object is not in the world.
    pub(super) fn gather(&mut self, pw: &PhysicsWorld, input: &StepInput<'_>) -> bool {
        let u = input.units;
        self.active.clear();
        for p in &mut self.patches {
            p.sample_force_n.iter_mut().for_each(|f| *f = 0.0);
            p.force_n = Vector3::zeros();
            p.stiffness_n_per_mm = 0.0;
            p.depth_mm = 0.0;
        }
        let (Some(collider), Some(body)) = (
            pw.colliders.get(input.object_collider),
            pw.bodies.get(input.object_body),
        ) else {
            return false;
        };
        let world_from_object = u.iso_mm(collider.position());
        let object_from_world = world_from_object.inverse();
        let query = self
            .query
            .get_or_insert_with(|| ObjectQuery::of(collider.shared_shape(), u));
        let shape = collider.shape();
        let aabb = shape.compute_local_aabb();
        let (lo, hi) = (u.mm(aabb.mins), u.mm(aabb.maxs));
        let com = Point3::from(u.mm(body.center_of_mass()));
        let v_com = Vector3::from(u.mm(body.linvel()));
        let w = body.angvel();
        let w = Vector3::new(f64::from(w.x), f64::from(w.y), f64::from(w.z));
        let h = input.h_s;
        let layer = self.layer;
        for (pi, patch) in self.patches.iter_mut().enumerate() {
            let Some((start, end)) = input.link_poses_mm.get(patch.link).copied().flatten() else {
                continue;
            };
            // The whole patch is skipped while its bounding sphere is off the object's box.
            let to_object = object_from_world * end;
            let centre = to_object * patch.centre_link_mm;
            if box_distance_mm(&lo, &hi, &centre) > patch.radius_mm {
                patch.anchors.iter_mut().for_each(|a| *a = None);
                continue;
            }
            let (rot, shift) = (
                to_object.rotation.to_rotation_matrix().into_inner(),
                to_object.translation.vector,
            );
            for (si, s) in patch.samples.iter().enumerate() {
                let q = Point3::from(rot * Vector3::from(s.link_mm) + shift);
                let (last, clear) = patch.clearance[si];
                if clear > 0.0 && (q.coords - last).norm_squared() < clear * clear {
                    patch.anchors[si] = None;
                    continue;
                }
                // Outside the object's box: the distance to the box bounds the distance.
                let to_box = box_distance_mm(&lo, &hi, &q);
                let depth = if to_box > 0.0 {
                    Err(to_box)
                } else {
                    query.indentation_hinted_mm(
                        &q,
                        &(rot * Vector3::from(s.normal_link)),
                        &mut patch.hints[si],
                    )
                };
                let depth = match depth {
                    Ok(d) => d,
                    Err(clear) => {
                        patch.clearance[si] = (q.coords, clear);
                        patch.anchors[si] = None;
                        continue;
                    }
                };
                patch.clearance[si] = (q.coords, 0.0);
                let at_end = end * Point3::from(s.link_mm);
                let n = end.rotation * Vector3::from(s.normal_link);
                let v_pad = (at_end - start * Point3::from(s.link_mm)) / h;
                let v_obj = v_com + w.cross(&(at_end - com));
                let rel = v_obj - v_pad;
                let nf = layer.normal(s.area_mm2, depth, -rel.dot(&n));
                if nf.force_n <= 0.0 {
                    patch.anchors[si] = None;
                    continue;
                }
                patch.depth_mm = patch.depth_mm.max(depth);
                // The anchor: the object's material point the sample holds.
                let anchor = *patch.anchors[si].get_or_insert(q.coords);
                let d = world_from_object * Point3::from(anchor) - at_end;
                let offset = d - n * n.dot(&d);
                let kt = layer.shear_stiffness_n_per_mm(s.area_mm2);
                let limit = input.mu * nf.force_n;
                let (f_spring, kept, slid) = stick_or_slide(offset.into(), kt, limit);
                if slid {
                    patch.anchors[si] =
                        Some((object_from_world * (at_end + Vector3::from(kept))).coords);
                }
                let ct = nf.damping_n_s_per_mm * SHEAR_FRACTION;
                let rel_t = rel - n * n.dot(&rel);
                let mut ft = Vector3::from(f_spring);
                if !slid {
                    ft -= rel_t * ct;
                }
                if ft.norm() > limit {
                    ft *= limit / ft.norm();
                }
                let sliding = slid || ft.norm() >= limit;
                self.active.push(Active {
                    patch: pi,
                    sample: si,
                    limit_n: limit,
                    world_mm: at_end,
                    loaded: Loaded {
                        r_m: (at_end - com) / 1000.0,
                        normal: n,
                        force_n: n * nf.force_n + ft,
                        normal_stiffness_n_per_m: nf.stiffness_n_per_mm * 1000.0,
                        normal_damping_n_s_per_m: nf.damping_n_s_per_mm * 1000.0,
                        tangent_stiffness_n_per_m: if sliding { 0.0 } else { kt * 1000.0 },
                        tangent_damping_n_s_per_m: if sliding { 0.0 } else { ct * 1000.0 },
                    },
                });
                patch.stiffness_n_per_mm += nf.stiffness_n_per_mm;
            }
        }
        true
    }

    /// The implicit step over the gathered samples, its impulse on the object, and the
    /// samples' end-of-step forces.
    fn solve(&mut self, pw: &mut PhysicsWorld, input: &StepInput<'_>) {
        let u = input.units;
        let h = input.h_s;
        let Some(body) = pw.bodies.get(input.object_body) else {
            return;
        };
        let dynamic = body.is_dynamic();
        let weight_n = Vector3::from(input.gravity_m_s2) * body.mass() as f64;
        if self.active.is_empty() {
            if dynamic && let Some(b) = pw.bodies.get_mut(input.object_body) {
                b.apply_impulse(u.si((weight_n * h).into()), true);
            }
            return;
        }
        let per_m = u.per_m();
        let obj = object_body(body, u);
        // The external wrench the step sees: the weight, and the user's force and torque
        // (a disturbance), which rapier applies itself.
        let uf = body.user_force();
        let ut = body.user_torque();
        let user_f = Vector3::new(f64::from(uf.x), f64::from(uf.y), f64::from(uf.z)) / per_m;
        let user_t =
            Vector3::new(f64::from(ut.x), f64::from(ut.y), f64::from(ut.z)) / (per_m * per_m);
        let g = weight_n + user_f;
        let external = Vector6::new(g.x, g.y, g.z, user_t.x, user_t.y, user_t.z);
        let mut result = None;
        if dynamic && obj.inv_mass_per_kg > 0.0 {
            for pass in 0..FRICTION_PASSES {
                self.loaded.clear();
                self.loaded.extend(self.active.iter().map(|a| a.loaded));
                let Some(st) = implicit::step(&obj, &self.loaded, &external, h) else {
                    break;
                };
                result = Some(st);
                if pass + 1 == FRICTION_PASSES {
                    break;
                }
                let end = |_: usize, a: &Active| a.loaded.end_force(&st.v1, &st.dv, h);
                if !slide_outside_the_cone(&mut self.active, end, input.mu) {
                    break;
                }
            }
        }
        // The forces at the step's end: the image, the reaction on the fingers.
        self.record_forces(|_, a| match &result {
            Some(st) => a.loaded.end_force(&st.v1, &st.dv, h),
            None => a.loaded.force_n,
        });
        if let (Some(st), Some(b)) = (result, pw.bodies.get_mut(input.object_body)) {
            let j = st.impulse;
            let w = weight_n * h;
            b.apply_impulse(u.si([j[0] + w.x, j[1] + w.y, j[2] + w.z]), true);
            let t = [j[3], j[4], j[5]].map(|x| u.torque(x));
            b.apply_torque_impulse(Vector::new(t[0], t[1], t[2]), true);
        }
    }
}

#[cfg(test)]
#[path = "compliant_tests.rs"]
mod tests;
