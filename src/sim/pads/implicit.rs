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
    /// The stiffness times a displacement (or a velocity) `x` of the object's point, N.
    fn stiffness_times(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let (kn, kt) = (
            self.normal_stiffness_n_per_m,
            self.tangent_stiffness_n_per_m,
        );
        x * kt + self.normal * ((kn - kt) * self.normal.dot(x))
    }

    /// The damping times a velocity `v` of the object's point, N.
    fn damping_times(&self, v: &Vector3<f64>) -> Vector3<f64> {
        let (dn, dt) = (
            self.normal_damping_n_s_per_m,
            self.tangent_damping_n_s_per_m,
        );
        v * dt + self.normal * ((dn - dt) * self.normal.dot(v))
    }

    /// The velocity of the object's point at the sample for a twist [v; w].
    fn point_velocity(&self, twist: &Vector6<f64>) -> Vector3<f64> {
        let v = Vector3::new(twist[0], twist[1], twist[2]);
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        v + w.cross(&self.r_m)
    }

    /// The force at the step's end for the new twist `v1` and its change `dv` over the step.
    pub fn end_force(&self, v1: &Vector6<f64>, dv: &Vector6<f64>, h_s: f64) -> Vector3<f64> {
        self.force_n
            - self.stiffness_times(&(self.point_velocity(v1) * h_s))
            - self.damping_times(&self.point_velocity(dv))
    }
}

/// The wrench [f; r x f] of a force `f` at `r`.
fn wrench(r: &Vector3<f64>, f: &Vector3<f64>) -> Vector6<f64> {
    let m = r.cross(f);
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// The sum over the samples of `G^T A G`, `G = [I, -[r]x]` (a sample point's velocity from the
/// object's twist) and A = c_t I + (c_n - c_t) n n^T (a sample's stiffness or damping, or a
/// combination of both). It is kept as moments: the isotropic part is
/// `[[S0 I, -[S1]x], [[S1]x, S2]]` with S0 = sum c_t, S1 = sum c_t r and
/// S2 = sum c_t (|r|^2 I - r r^T); the normal part is a sum of rank-one terms
/// (c_n - c_t) g g^T with g = G^T n = [n; r x n].
#[derive(Debug, Clone, Copy)]
struct Congruence {
    s0: f64,
    s1: Vector3<f64>,
    s2: Matrix3<f64>,
    normal: Matrix6<f64>,
}

impl Congruence {
    fn new() -> Congruence {
        Congruence {
            s0: 0.0,
            s1: Vector3::zeros(),
            s2: Matrix3::zeros(),
            normal: Matrix6::zeros(),
        }
    }

    fn add(&mut self, r: &Vector3<f64>, n: &Vector3<f64>, c_n: f64, c_t: f64) {
        if c_t != 0.0 {
            self.s0 += c_t;
            self.s1 += r * c_t;
            self.s2 += (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * c_t;
        }
        let g = wrench(r, n);
        self.normal.ger(c_n - c_t, &g, &g, 1.0);
    }

    fn matrix(&self) -> Matrix6<f64> {
        let mut out = self.normal;
        let s1x = self.s1.cross_matrix();
        out.fixed_view_mut::<3, 3>(0, 0)
            .add_assign(&(Matrix3::identity() * self.s0));
        out.fixed_view_mut::<3, 3>(0, 3).add_assign(&(-s1x));
        out.fixed_view_mut::<3, 3>(3, 0).add_assign(&s1x);
        out.fixed_view_mut::<3, 3>(3, 3).add_assign(&self.s2);
        out
    }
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
    let v0 = Vector6::new(
        body.linvel_m_s.x,
        body.linvel_m_s.y,
        body.linvel_m_s.z,
        body.angvel_rad_s.x,
        body.angvel_rad_s.y,
        body.angvel_rad_s.z,
    );
    // h D + h^2 K as moments; f and K v0 as wrenches.
    let (h, h2) = (h_s, h_s * h_s);
    let mut kd = Congruence::new();
    let mut f = Vector6::zeros();
    let mut k_v0 = Vector6::zeros();
    for s in loaded {
        kd.add(
            &s.r_m,
            &s.normal,
            h2 * s.normal_stiffness_n_per_m + h * s.normal_damping_n_s_per_m,
            h2 * s.tangent_stiffness_n_per_m + h * s.tangent_damping_n_s_per_m,
        );
        f += wrench(&s.r_m, &s.force_n);
        k_v0 += wrench(&s.r_m, &s.stiffness_times(&s.point_velocity(&v0)));
    }
    // M^-1 (M + h D + h^2 K) dv = M^-1 (h (f + f_ext) - h^2 K v0): no inertia to invert.
    let mut inv_m = Matrix6::zeros();
    inv_m
        .fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * body.inv_mass_per_kg));
    inv_m
        .fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&body.inv_inertia);
    let a = Matrix6::identity() + inv_m * kd.matrix();
    let rhs = inv_m * ((f + external) * h - k_v0 * h2);
    let dv = a.lu().solve(&rhs)?;
    if !dv.iter().all(|x| x.is_finite()) {
        return None;
    }
    let v1 = v0 + dv;
    let impulse = loaded
        .iter()
        .map(|s| wrench(&s.r_m, &s.end_force(&v1, &dv, h)))
        .sum::<Vector6<f64>>()
        * h;
    Some(Step { v1, dv, impulse })
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A solid ball of 20 mm radius.
    pub(in crate::sim::pads) fn ball(mass_kg: f64, v: [f64; 3], w: [f64; 3]) -> Body {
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

    /// The moments sum to G^T A G computed as matrices, G = [I, -[r]x].
    #[test]
    fn the_congruence_moments_equal_the_matrix_products() {
        let samples = [
            ([0.01, -0.02, 0.005], [0.0, 0.6, 0.8], 3000.0, 1000.0),
            ([-0.015, 0.004, 0.02], [1.0, 0.0, 0.0], 500.0, 0.0),
            ([0.0, 0.03, -0.01], [0.48, 0.6, -0.64], 0.0, 200.0),
        ];
        let mut moments = Congruence::new();
        let mut direct = Matrix6::zeros();
        for (r, n, cn, ct) in samples {
            let (r, n) = (Vector3::from(r), Vector3::from(n));
            moments.add(&r, &n, cn, ct);
            let a = n * n.transpose() * cn + (Matrix3::identity() - n * n.transpose()) * ct;
            let mut g = nalgebra::Matrix3x6::zeros();
            g.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&Matrix3::identity());
            g.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&(-r.cross_matrix()));
            direct += g.transpose() * a * g;
        }
        let diff = (moments.matrix() - direct).abs().max();
        assert!(diff < 1e-9 * direct.abs().max(), "{diff}");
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
