//! The pads on dynamic fingers: the pinch bench's fingers are two-hinge chains held by soft
//! position servos, so the pad's reaction moves the finger within the step. Coupling the two
//! one step late makes finger and object ring against the pad's stiffness (an explicit
//! spring on masses near 50 g is stable only below about 6 ms at 3 N/mm), and handing each
//! patch to rapier's solver as a soft joint on multibody fingers needed 16-24 Gauss-Seidel
//! sweeps at 20 ms for the chain finger-object-finger to converge. Here the step is solved
//! directly instead: the object's 6 dof and each finger's joints in one linearly implicit
//! system,
//!
//! (M + h G^T (h K + D) G) x1 = M x0 + h f + h G^T (f0 + D u0)
//!
//! with x = [object twist; finger joint rates], M the object's mass and each finger's step
//! impedance (its joint-space mass matrix plus the servo's implicit h kv + h^2 kp), f the
//! external load (gravity, the servo's pull toward its target), G each sample's relative
//! velocity (the object's point minus the pad's, u = G x) and (f0, K, D) the samples' forces
//! and their linearisation, the same as the hand's 6x6 step ([`super::implicit`]). The
//! samples' end forces push the object (an impulse on the rapier body); the fingers' rates
//! at the step's end are the caller's to integrate (`sim::pinch`). [`coupled_step`] is pure
//! math, SI.

use super::compliant::{
    Active, CompliantPads, FRICTION_PASSES, StepInput, object_body, slide_outside_the_cone,
};
use super::implicit::{Body, Loaded};
use nalgebra::{Matrix2, Matrix3, SMatrix, SVector, Vector2, Vector3};
use rapier3d::prelude::*;
use std::ops::AddAssign;

/// A finger as the coupled step sees it: two revolute joints in series, world frame, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Finger {
    /// The joints' unit axes.
    pub axes: [Vector3<f64>; 2],
    /// Points on the joints' axes, m.
    pub origins_m: [Vector3<f64>; 2],
    /// The joints' rates, rad/s.
    pub qdot: Vector2<f64>,
    /// The step's impedance A = M(q) + h kv + h^2 kp, kg m^2.
    pub impedance: Matrix2<f64>,
    /// The free momentum b = M qdot0 + h (kp (q_target - q) + tau_gravity), so that
    /// A qdot1 = b + h J^T f_pad.
    pub free: Vector2<f64>,
}

impl Finger {
    /// The Jacobian of the velocity of the distal link's point `p_m` (world, m) over the
    /// joint rates: columns axis_j x (p - o_j).
    fn jacobian(&self, p_m: &Vector3<f64>) -> [Vector3<f64>; 2] {
        [0, 1].map(|j| self.axes[j].cross(&(p_m - self.origins_m[j])))
    }
}

/// The result of a coupled step: each loaded sample's force on the object at the step's end
/// (N, world, in the order of the samples given) and the state at the end.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Coupled {
    pub forces_n: Vec<Vector3<f64>>,
    /// The object's twist at the end, [m/s; rad/s].
    pub object_twist: [Vector3<f64>; 2],
    /// Each finger's joint rates at the end, rad/s.
    pub finger_qdot: [Vector2<f64>; 2],
}

/// A sample's stiffness-like matrix: `along` on its normal, `across` in its plane.
fn sample_matrix(n: &Vector3<f64>, along: f64, across: f64) -> Matrix3<f64> {
    Matrix3::identity() * across + n * n.transpose() * (along - across)
}

/// Unknowns of the coupled step: the object's twist and two fingers' joint rates.
const DOF: usize = 10;

/// One linearly implicit step of `h_s` of the object `body` (centre of mass `com_m`) and the
/// two `fingers` under the `loaded` samples, each on finger `finger` (an index into
/// `fingers`; another value couples it to no finger), and the external wrench `external` on
/// the object ([N; N m] about its centre of mass). `None` when the system is singular.
pub(crate) fn coupled_step(
    body: &Body,
    com_m: &Vector3<f64>,
    fingers: &[Finger; 2],
    loaded: &[(Loaded, usize)],
    external: &[Vector3<f64>; 2],
    h_s: f64,
) -> Option<Coupled> {
    let h = h_s;
    // The mass-like matrix and the free right-hand side.
    let mut a = SMatrix::<f64, DOF, DOF>::zeros();
    let mut rhs = SVector::<f64, DOF>::zeros();
    let mut x0 = SVector::<f64, DOF>::zeros();
    let mass = 1.0 / body.inv_mass_per_kg;
    let inertia = body.inv_inertia.try_inverse()?;
    let iw = inertia * body.angvel_rad_s;
    for k in 0..3 {
        a[(k, k)] = mass;
        rhs[k] = mass * body.linvel_m_s[k] + h * external[0][k];
        rhs[3 + k] = iw[k] + h * external[1][k];
        x0[k] = body.linvel_m_s[k];
        x0[3 + k] = body.angvel_rad_s[k];
    }
    a.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia);
    for (fi, f) in fingers.iter().enumerate() {
        let o = 6 + 2 * fi;
        a.fixed_view_mut::<2, 2>(o, o).copy_from(&f.impedance);
        rhs.fixed_rows_mut::<2>(o).add_assign(&f.free);
        x0.fixed_rows_mut::<2>(o).copy_from(&f.qdot);
    }
    // Each sample's relative velocity u = G x = v + w x r - J qdot_finger, and its block of
    // G^T (h K + D) G h, written out by blocks: with B = h K + D and R = [r]x,
    // the object's [[B, -B R], [R B, -R B R]], the finger's J^T B J, and the cross terms
    // [B J; R B J] (negated). Its force at the start plus its damping times u now.
    let velocity =
        |x: &SVector<f64, DOF>, r: &Vector3<f64>, j: Option<(usize, &[Vector3<f64>; 2])>| {
            let v = Vector3::new(x[0], x[1], x[2]);
            let w = Vector3::new(x[3], x[4], x[5]);
            let mut u = v + w.cross(r);
            if let Some((fi, j)) = j {
                let o = 6 + 2 * fi;
                u -= j[0] * x[o] + j[1] * x[o + 1];
            }
            u
        };
    let mut samples = Vec::with_capacity(loaded.len());
    for (s, fi) in loaded {
        let jac = fingers
            .get(*fi)
            .map(|f| (*fi, f.jacobian(&(com_m + s.r_m))));
        let b = sample_matrix(
            &s.normal,
            h * s.normal_stiffness_n_per_m + s.normal_damping_n_s_per_m,
            h * s.tangent_stiffness_n_per_m + s.tangent_damping_n_s_per_m,
        ) * h;
        let d = sample_matrix(
            &s.normal,
            s.normal_damping_n_s_per_m,
            s.tangent_damping_n_s_per_m,
        );
        let r = s.r_m.cross_matrix();
        let u0 = velocity(&x0, &s.r_m, jac.as_ref().map(|(k, j)| (*k, j)));
        let f0 = s.force_n + d * u0;
        let br = b * r;
        let rb = r * b;
        a.fixed_view_mut::<3, 3>(0, 0).add_assign(&b);
        a.fixed_view_mut::<3, 3>(0, 3).add_assign(&(-br));
        a.fixed_view_mut::<3, 3>(3, 0).add_assign(&rb);
        a.fixed_view_mut::<3, 3>(3, 3).add_assign(&(-(rb * r)));
        let fh = f0 * h;
        rhs.fixed_rows_mut::<3>(0).add_assign(&fh);
        rhs.fixed_rows_mut::<3>(3).add_assign(&s.r_m.cross(&fh));
        if let Some((k, j)) = &jac {
            let o = 6 + 2 * k;
            let bj = [b * j[0], b * j[1]];
            for c in 0..2 {
                let top = -bj[c];
                let bottom = -(r * bj[c]);
                a.fixed_view_mut::<3, 1>(0, o + c).add_assign(&top);
                a.fixed_view_mut::<3, 1>(3, o + c).add_assign(&bottom);
                a.fixed_view_mut::<1, 3>(o + c, 0)
                    .add_assign(&top.transpose());
                a.fixed_view_mut::<1, 3>(o + c, 3)
                    .add_assign(&bottom.transpose());
                rhs[o + c] -= j[c].dot(&fh);
                for e in 0..2 {
                    a[(o + c, o + e)] += j[c].dot(&bj[e]);
                }
            }
        }
        samples.push((jac, f0, b / h));
    }
    let x1 = a.cholesky()?.solve(&rhs);
    if !x1.iter().all(|v| v.is_finite()) {
        return None;
    }
    Some(Coupled {
        forces_n: loaded
            .iter()
            .zip(&samples)
            .map(|((s, _), (jac, f0, b))| {
                f0 - b * velocity(&x1, &s.r_m, jac.as_ref().map(|(k, j)| (*k, j)))
            })
            .collect(),
        object_twist: [
            Vector3::new(x1[0], x1[1], x1[2]),
            Vector3::new(x1[3], x1[4], x1[5]),
        ],
        finger_qdot: [0, 1].map(|fi| Vector2::new(x1[6 + 2 * fi], x1[7 + 2 * fi])),
    })
}

impl CompliantPads {
    /// One step with the pads on fingers the caller integrates, before rapier's step of the
    /// object: the loaded samples at the links' poses now (`input.link_poses_mm` gives a step
    /// back and now), the coupled step of the object and the `fingers` (a pad's link index is
    /// its finger's index), and the impulse on the object with its weight (its rapier gravity
    /// scale is 0). Returns the fingers' joint rates at the step's end (with no sample loaded,
    /// their free motion), or `None` when the object is missing, not dynamic, or the step
    /// singular.
    pub fn step_coupled(
        &mut self,
        pw: &mut PhysicsWorld,
        input: &StepInput<'_>,
        fingers: &[Finger; 2],
    ) -> Option<[Vector2<f64>; 2]> {
        let u = input.units;
        let h = input.h_s;
        if !self.gather(pw, input) {
            return None;
        }
        let body = pw.bodies.get(input.object_body)?;
        let obj = object_body(body, u);
        let com_m = Vector3::from(u.mm(body.center_of_mass())) / 1000.0;
        let weight_n = Vector3::from(input.gravity_m_s2) * body.mass() as f64;
        if !body.is_dynamic() || obj.inv_mass_per_kg <= 0.0 {
            return None;
        }
        let mut result = None;
        let mut loaded: Vec<(Loaded, usize)> = Vec::with_capacity(self.active.len());
        for pass in 0..FRICTION_PASSES {
            loaded.clear();
            loaded.extend(
                self.active
                    .iter()
                    .map(|a| (a.loaded, self.patches[a.patch].link)),
            );
            let Some(st) = coupled_step(
                &obj,
                &com_m,
                fingers,
                &loaded,
                &[weight_n, Vector3::zeros()],
                h,
            ) else {
                break;
            };
            let end =
                |i: usize, a: &Active| st.forces_n.get(i).copied().unwrap_or(a.loaded.force_n);
            let changed = pass + 1 < FRICTION_PASSES
                && slide_outside_the_cone(&mut self.active, end, input.mu);
            result = Some(st);
            if !changed {
                break;
            }
        }
        let st = result?;
        let end = |i: usize, a: &Active| st.forces_n.get(i).copied().unwrap_or(a.loaded.force_n);
        self.record_forces(end);
        let mut impulse = [weight_n * h, Vector3::zeros()];
        for (i, a) in self.active.iter().enumerate() {
            let f = end(i, a);
            impulse[0] += f * h;
            impulse[1] += a.loaded.r_m.cross(&f) * h;
        }
        if let Some(b) = pw.bodies.get_mut(input.object_body) {
            let j = impulse[0];
            b.apply_impulse(u.si([j.x, j.y, j.z]), true);
            let t = impulse[1].map(|x| u.torque(x));
            b.apply_torque_impulse(Vector::new(t.x, t.y, t.z), true);
        }
        Some(st.finger_qdot)
    }
}

#[cfg(test)]
mod tests {
    use super::super::implicit;
    use super::*;
    use nalgebra::Vector6;

    /// A finger that does not move: an enormous impedance, no free momentum.
    fn fixed_finger() -> Finger {
        Finger {
            axes: [Vector3::y(), Vector3::y()],
            origins_m: [Vector3::zeros(), Vector3::new(0.0, 0.0, 0.05)],
            qdot: Vector2::zeros(),
            impedance: Matrix2::identity() * 1e15,
            free: Vector2::zeros(),
        }
    }

    fn sample(r: [f64; 3], n: [f64; 3], f: [f64; 3], kn: f64, kt: f64) -> Loaded {
        Loaded {
            r_m: Vector3::from(r),
            normal: Vector3::from(n).normalize(),
            force_n: Vector3::from(f),
            normal_stiffness_n_per_m: kn,
            normal_damping_n_s_per_m: 0.003 * kn,
            tangent_stiffness_n_per_m: kt,
            tangent_damping_n_s_per_m: 0.001 * kt,
        }
    }

    /// On fingers that cannot move, the coupled step is the hand's 6x6 step on a kinematic
    /// pad: the same object twist and the same end forces.
    #[test]
    fn on_fixed_fingers_it_is_the_six_dof_step() {
        let b = implicit::tests::ball(0.06, [0.01, -0.02, 0.005], [0.3, -0.1, 0.2]);
        let com = Vector3::new(0.033, 0.0, 0.11);
        let samples = [
            sample(
                [-0.02, 0.004, 0.001],
                [1.0, 0.0, 0.1],
                [1.2, 0.1, 0.2],
                400.0,
                300.0,
            ),
            sample(
                [-0.02, -0.006, -0.002],
                [1.0, 0.1, 0.0],
                [0.9, -0.2, 0.1],
                350.0,
                0.0,
            ),
            sample(
                [0.02, 0.0, 0.003],
                [-1.0, 0.0, 0.05],
                [-1.5, 0.0, 0.3],
                500.0,
                380.0,
            ),
        ];
        let external = [Vector3::new(0.0, 0.0, -0.59), Vector3::new(0.0, 0.001, 0.0)];
        let h = 0.02;
        let six = implicit::step(
            &b,
            &samples,
            &Vector6::new(external[0].x, external[0].y, external[0].z, 0.0, 0.001, 0.0),
            h,
        )
        .expect("the 6x6 step solves");
        let loaded: Vec<(Loaded, usize)> = samples
            .iter()
            .enumerate()
            .map(|(i, s)| (*s, i % 2))
            .collect();
        let coupled = coupled_step(
            &b,
            &com,
            &[fixed_finger(), fixed_finger()],
            &loaded,
            &external,
            h,
        )
        .expect("the coupled step solves");
        let twist = [coupled.object_twist[0], coupled.object_twist[1]];
        for k in 0..3 {
            assert!(
                (twist[0][k] - six.v1[k]).abs() < 1e-9,
                "{twist:?} vs {:?}",
                six.v1
            );
            assert!(
                (twist[1][k] - six.v1[3 + k]).abs() < 1e-9,
                "{twist:?} vs {:?}",
                six.v1
            );
        }
        for (f, s) in coupled.forces_n.iter().zip(&samples) {
            let expected = s.end_force(
                &six.v1,
                &(six.v1 - Vector6::new(0.01, -0.02, 0.005, 0.3, -0.1, 0.2)),
                h,
            );
            assert!((f - expected).norm() < 1e-6, "{f} vs {expected}");
        }
    }

    /// A 1-D check against the closed form: an object of mass m pressed by a sample of
    /// stiffness k on a finger whose first joint turns about y at the origin with the pad at
    /// height L (its point moves along x at L qdot, effective mass I / L^2). Backward Euler
    /// over h of the pair, written out by hand:
    ///   m (v1 - v0) = h f1,  I (w1 - w0) = -h L f1 + h tau,  f1 = f0 - k h (v1 - L w1).
    #[test]
    fn a_finger_and_an_object_on_one_spring_follow_backward_euler() {
        let (m, inertia, l, k, h) = (0.06, 2e-4, 0.1, 3000.0, 0.02);
        let (v0, w0, f0, tau) = (0.01, -0.05, 2.0, 0.25);
        let b = Body {
            inv_mass_per_kg: 1.0 / m,
            inv_inertia: Matrix3::identity() / 1e-5,
            linvel_m_s: Vector3::new(v0, 0.0, 0.0),
            angvel_rad_s: Vector3::zeros(),
        };
        let finger = Finger {
            axes: [Vector3::y(), Vector3::y()],
            origins_m: [Vector3::zeros(), Vector3::new(0.0, 0.0, 0.05)],
            qdot: Vector2::new(w0, 0.0),
            impedance: Matrix2::new(inertia, 0.0, 0.0, 1e15),
            free: Vector2::new(inertia * w0 + h * tau, 0.0),
        };
        // The sample at the pad point (0, 0, L), on the object's centre of mass.
        let s = Loaded {
            r_m: Vector3::zeros(),
            normal: Vector3::x(),
            force_n: Vector3::new(f0, 0.0, 0.0),
            normal_stiffness_n_per_m: k,
            normal_damping_n_s_per_m: 0.0,
            tangent_stiffness_n_per_m: 0.0,
            tangent_damping_n_s_per_m: 0.0,
        };
        let com = Vector3::new(0.0, 0.0, l);
        let c = coupled_step(
            &b,
            &com,
            &[finger, fixed_finger()],
            &[(s, 0)],
            &[Vector3::zeros(); 2],
            h,
        )
        .expect("solves");
        // Solve the two equations for v1 and w1 (Cramer).
        // (m + k h^2) v1 - k h^2 L w1 = m v0 + h f0
        // -k h^2 L v1 + (I + k h^2 L^2) w1 = I w0 + h tau - h L f0
        let (a11, a12, a22) = (m + k * h * h, -k * h * h * l, inertia + k * h * h * l * l);
        let (r1, r2) = (m * v0 + h * f0, inertia * w0 + h * tau - h * l * f0);
        let det = a11 * a22 - a12 * a12;
        let v1 = (r1 * a22 - a12 * r2) / det;
        let w1 = (a11 * r2 - a12 * r1) / det;
        assert!(
            (c.object_twist[0].x - v1).abs() < 1e-12,
            "{} vs {v1}",
            c.object_twist[0].x
        );
        assert!(
            (c.finger_qdot[0][0] - w1).abs() < 1e-12,
            "{} vs {w1}",
            c.finger_qdot[0][0]
        );
        let f1 = f0 - k * h * (v1 - l * w1);
        assert!(
            (c.forces_n[0].x - f1).abs() < 1e-9,
            "{} vs {f1}",
            c.forces_n[0].x
        );
    }
}
