//! One linearly implicit step of the object under the pads' forces: the forces linearised over
//! the object's 6 degrees of freedom, (M + h D + h^2 K) dv = h (f + f_ext) - h^2 K v, the
//! same linearisation as Drake's discrete per-polygon spring. An explicit pad spring would
//! need substeps near 1.25 ms on a 20 g object (w h < 2 on about 550 rad/s); this one is
//! stable at any step for its linear part. Pure math, SI units (m, N, kg, s), f64.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use std::ops::AddAssign;

/// The object as the step sees it: at its centre of mass, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Body {
    /// 1 / mass, 1/kg.
    pub inv_mass_per_kg: f64,
    /// Inverse world inertia about the centre of mass, 1/(kg m^2).
    pub inv_inertia: Matrix3<f64>,
    /// Velocity of the centre of mass, m/s.
    pub linvel_m_s: Vector3<f64>,
    /// Angular velocity, rad/s.
    pub angvel_rad_s: Vector3<f64>,
}

/// One loaded pad sample, linearised: its force on the object and how it changes with the
/// motion of the object's point at the sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Loaded {
    /// The sample's point relative to the object's centre of mass, m.
    pub r_m: Vector3<f64>,
    /// The pad's outward unit normal (the normal force on the object is along it).
    pub normal: Vector3<f64>,
    /// Force on the object at the step's start, N.
    pub force_n: Vector3<f64>,
    /// Normal stiffness, N/m.
    pub normal_stiffness_n_per_m: f64,
    /// Normal damping, N s/m.
    pub normal_damping_n_s_per_m: f64,
    /// Tangential stiffness, N/m (0 while sliding).
    pub tangent_stiffness_n_per_m: f64,
    /// Tangential damping, N s/m (0 while sliding).
    pub tangent_damping_n_s_per_m: f64,
}

impl Loaded {
    /// The 3x3 stiffness and damping of the point (force change per displacement and per
    /// velocity of the object's point).
    fn point_matrices(&self) -> (Matrix3<f64>, Matrix3<f64>) {
        let nn = self.normal * self.normal.transpose();
        let tt = Matrix3::identity() - nn;
        (
            nn * self.normal_stiffness_n_per_m + tt * self.tangent_stiffness_n_per_m,
            nn * self.normal_damping_n_s_per_m + tt * self.tangent_damping_n_s_per_m,
        )
    }

    /// The velocity of the object's point at the sample for a twist [v; w].
    fn point_velocity(&self, twist: &Vector6<f64>) -> Vector3<f64> {
        let v = Vector3::new(twist[0], twist[1], twist[2]);
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        v + w.cross(&self.r_m)
    }

    /// The force at the step's end for the new twist `v1` and its change `dv` over the step.
    pub fn end_force(&self, v1: &Vector6<f64>, dv: &Vector6<f64>, h_s: f64) -> Vector3<f64> {
        let (k, d) = self.point_matrices();
        self.force_n - k * (self.point_velocity(v1) * h_s) - d * self.point_velocity(dv)
    }
}

/// The wrench [f; r x f] of a force `f` at `r`.
fn wrench(r: &Vector3<f64>, f: &Vector3<f64>) -> Vector6<f64> {
    let m = r.cross(f);
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// G^T A G for G = [I, -[r]x] (the point's velocity from the twist), A a 3x3.
fn add_congruence(out: &mut Matrix6<f64>, r: &Vector3<f64>, a: &Matrix3<f64>) {
    let rx = r.cross_matrix();
    // G = [I | -rx]; G^T = [I; rx] (rx^T = -rx).
    let a_g2 = -a * rx;
    out.fixed_view_mut::<3, 3>(0, 0).add_assign(a);
    out.fixed_view_mut::<3, 3>(0, 3).add_assign(&a_g2);
    out.fixed_view_mut::<3, 3>(3, 0).add_assign(&(rx * a));
    out.fixed_view_mut::<3, 3>(3, 3).add_assign(&(rx * a_g2));
}

/// The result of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Step {
    /// The object's twist at the step's end, [v (m/s); w (rad/s)].
    pub v1: Vector6<f64>,
    /// Its change over the step.
    pub dv: Vector6<f64>,
    /// The impulse of the pads on the object over the step, [N s; N m s] about the centre of
    /// mass.
    pub impulse: Vector6<f64>,
}

/// One implicit step of `h_s` for `body` under the `loaded` samples and an external wrench
/// `external` (gravity; [N; N m] about the centre of mass). `None` if the system is singular
/// (no mass).
pub(crate) fn step(
    body: &Body,
    loaded: &[Loaded],
    external: &Vector6<f64>,
    h_s: f64,
) -> Option<Step> {
    let mut k = Matrix6::zeros();
    let mut d = Matrix6::zeros();
    let mut f = Vector6::zeros();
    for s in loaded {
        let (ks, ds) = s.point_matrices();
        add_congruence(&mut k, &s.r_m, &ks);
        add_congruence(&mut d, &s.r_m, &ds);
        f += wrench(&s.r_m, &s.force_n);
    }
    let v0 = Vector6::new(
        body.linvel_m_s.x,
        body.linvel_m_s.y,
        body.linvel_m_s.z,
        body.angvel_rad_s.x,
        body.angvel_rad_s.y,
        body.angvel_rad_s.z,
    );
    // M^-1 (M + h D + h^2 K) dv = M^-1 (h (f + f_ext) - h^2 K v0): no inertia to invert.
    let mut inv_m = Matrix6::zeros();
    inv_m
        .fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * body.inv_mass_per_kg));
    inv_m
        .fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&body.inv_inertia);
    let kd = d * h_s + k * (h_s * h_s);
    let a = Matrix6::identity() + inv_m * kd;
    let rhs = inv_m * ((f + external) * h_s - k * v0 * (h_s * h_s));
    let dv = a.lu().solve(&rhs)?;
    if !dv.iter().all(|x| x.is_finite()) {
        return None;
    }
    let v1 = v0 + dv;
    let impulse = (f - k * v1 * h_s - d * dv) * h_s;
    Some(Step { v1, dv, impulse })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ball(mass_kg: f64, v: [f64; 3], w: [f64; 3]) -> Body {
        // A solid 20 mm ball: I = 2/5 m r^2.
        let i = 0.4 * mass_kg * 0.02 * 0.02;
        Body {
            inv_mass_per_kg: 1.0 / mass_kg,
            inv_inertia: Matrix3::identity() / i,
            linvel_m_s: Vector3::from(v),
            angvel_rad_s: Vector3::from(w),
        }
    }

    /// A spring and damper under the body at height `x_m` moving at `v_m_s`.
    fn spring_under(k: f64, c: f64, x_m: f64, v_m_s: f64) -> Loaded {
        Loaded {
            r_m: Vector3::new(0.0, 0.0, -0.02),
            normal: Vector3::z(),
            force_n: Vector3::new(0.0, 0.0, -k * x_m - c * v_m_s),
            normal_stiffness_n_per_m: k,
            normal_damping_n_s_per_m: c,
            tangent_stiffness_n_per_m: 0.0,
            tangent_damping_n_s_per_m: 0.0,
        }
    }

    /// A mass on a spring and damper, stepped by hand: the 6x6 step is backward Euler on
    /// x'' = -(k x + c x') / m - g, i.e. (1 + h c / m + h^2 k / m) v1 = v0 - h (k x0 / m + g).
    #[test]
    fn a_mass_on_the_pad_is_backward_euler_and_settles_on_m_g_over_k() {
        let (m, k, c, g, h) = (0.1, 3000.0, 5.0, 9.81, 0.01);
        let (mut x, mut v) = (0.0f64, 0.0f64);
        for _ in 0..400 {
            // The pad pushes up by k * indentation (x < 0 is into the pad).
            let s = spring_under(k, c, x, v);
            let body = ball(m, [0.0, 0.0, v], [0.0; 3]);
            let ext = Vector6::new(0.0, 0.0, -m * g, 0.0, 0.0, 0.0);
            let st = step(&body, &[s], &ext, h).unwrap_or_else(|| unreachable!());
            let v1 = (v - h * (k * x / m + g)) / (1.0 + h * c / m + h * h * k / m);
            assert!((st.v1[2] - v1).abs() < 1e-12, "{} vs {v1}", st.v1[2]);
            // The impulse is what changes the momentum besides gravity.
            assert!((st.impulse[2] - (m * (v1 - v) + h * m * g)).abs() < 1e-12);
            v = v1;
            x += h * v;
        }
        assert!((x + m * g / k).abs() < 1e-6, "rest {x}");
    }

    /// At 10 ms on a 20 g body, a 3 N/mm pad has w h = 3.9: explicit Euler blows up, the
    /// implicit step decays.
    #[test]
    fn a_stiff_pad_on_a_light_body_is_stable_at_a_coarse_step() {
        let (m, k, h) = (0.02, 3000.0, 0.01);
        let (mut x, mut v) = (-0.001f64, 0.0f64);
        for _ in 0..200 {
            let body = ball(m, [0.0, 0.0, v], [0.0; 3]);
            let st = step(&body, &[spring_under(k, 0.0, x, v)], &Vector6::zeros(), h)
                .unwrap_or_else(|| unreachable!());
            v = st.v1[2];
            x += h * v;
        }
        assert!(x.abs() < 1e-5 && v.abs() < 1e-3, "x {x} v {v}");
    }

    /// Two tangential springs either side of the centre resist a spin about the normal:
    /// the angular stiffness is 2 k_t r^2 (a torsion spring), stepped as backward Euler.
    #[test]
    fn tangential_springs_off_centre_give_a_torsion_spring() {
        let (m, kt, h, r) = (0.05, 1000.0, 0.005, 0.01);
        // Spinning at 2 rad/s about the springs' normal (x).
        let body = ball(m, [0.0; 3], [2.0, 0.0, 0.0]);
        let at = |y: f64| Loaded {
            r_m: Vector3::new(0.0, y, 0.0),
            normal: Vector3::x(),
            force_n: Vector3::zeros(),
            normal_stiffness_n_per_m: 0.0,
            normal_damping_n_s_per_m: 0.0,
            tangent_stiffness_n_per_m: kt,
            tangent_damping_n_s_per_m: 0.0,
        };
        let st =
            step(&body, &[at(r), at(-r)], &Vector6::zeros(), h).unwrap_or_else(|| unreachable!());
        let i = 0.4 * m * 0.02 * 0.02;
        let kw = 2.0 * kt * r * r;
        let w1 = 2.0 / (1.0 + h * h * kw / i);
        assert!((st.v1[3] - w1).abs() < 1e-9, "{} vs {w1}", st.v1[3]);
        let others = [0, 1, 2, 4, 5].map(|i| st.v1[i].abs());
        assert!(others.iter().all(|v| *v < 1e-12), "{others:?}");
    }
}
