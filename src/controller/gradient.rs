//! The online gradient: recursive least squares with forgetting over the steps the hand has
//! made and sensed, with a curvature term so that the estimate is the gradient *at* the
//! current joints, not a lagging average of the gradients along the way.
//!
//! Model: the measure is locally a quadratic with isotropic curvature over the four sensed
//! planar joints (degrees), Q(q) = c + g0 . q + (h / 2) |q|^2, so its gradient is
//! g(q) = g0 + h q. Between the last accepted step and the newly sensed one (joints a -> b,
//! change dq = b - a, midpoint m = (a + b) / 2) the measure changes by exactly
//! dQ = g(m) . dq = g0 . dq + h (m . dq) for such a quadratic: a linear regression on the
//! regressor x = [dq, m . dq] with the five parameters [g0, h]. Qc is such a quadratic, so for
//! `comfort` the model is exact; for the other measures it is their local second-order
//! approximation, and the forgetting keeps it local.
//!
//! Both fingers' joints are regressors: the independent finger moves on purpose and the
//! follower moves to keep the contact distance, and the roles alternate. The controller
//! keeps the samples spanning all four joints (see `machine.rs`): every online step turns the
//! descent direction by `explore_angle_deg`, to alternate sides for each finger, and shifts the
//! planned contact distance by `squeeze_dither_mm`, alternately in and out; without that
//! squeeze the symmetric closing of both fingers is never sampled (the follower holds the
//! distance) and the estimate along it is arbitrary. The gradient of the independent finger
//! is then the two entries of g(q) for its joints: the same partial gradient an analytic
//! measure gives.
//!
//! Update per sample (x as above, y = dQ, lambda = forgetting):
//!   e = y - theta . x,  k = P x / (lambda + x' P x),  theta += k e,  P = (P - k x' P) / lambda.
//! P starts at `INITIAL_COVARIANCE` * I and its trace is capped at 5 times that (no wind-up
//! along directions the samples stop exciting).

use crate::hand::Finger;

/// P(0) = this * I (units of the parameters squared per unit of dQ squared): against samples
/// of about 0.5 deg (information 0.25 deg^2 each) the prior g = 0, h = 0 weighs 1e-4 of one
/// sample, so the first samples decide.
pub const INITIAL_COVARIANCE: f64 = 1.0e4;

/// Joint changes below this (deg, Euclidean over the four) carry no information.
const MIN_STEP_DEG: f64 = 1e-6;

/// Parameters: the gradient at q = 0 over the four joints, then the curvature h.
const N: usize = 5;

/// The estimator's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineGradient {
    /// [g0 (per degree, theta2, theta3, theta5, theta6), h (per degree^2)].
    theta: [f64; N],
    p: [[f64; N]; N],
    forgetting: f64,
    samples: u32,
    last_relative_error: f64,
}

impl OnlineGradient {
    /// A fresh estimate (g = 0, h = 0) with forgetting factor `forgetting` in (0, 1].
    pub fn new(forgetting: f64) -> Self {
        let mut p = [[0.0; N]; N];
        for (i, row) in p.iter_mut().enumerate() {
            row[i] = INITIAL_COVARIANCE;
        }
        OnlineGradient {
            theta: [0.0; N],
            p,
            forgetting,
            samples: 0,
            last_relative_error: 1.0,
        }
    }

    /// Add one sample: the joints moved from `from_deg` to `to_deg` and the measure changed
    /// by `dm`.
    pub fn update(&mut self, from_deg: [f64; 4], to_deg: [f64; 4], dm: f64) {
        let dq: [f64; 4] = std::array::from_fn(|i| to_deg[i] - from_deg[i]);
        let norm = dq.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm >= MIN_STEP_DEG && dm.is_finite()) {
            return;
        }
        // dQ = g(m) . dq with g(q) = g0 + h q and m the step's midpoint.
        let curv: f64 = (0..4)
            .map(|i| dq[i] * 0.5 * (to_deg[i] + from_deg[i]))
            .sum();
        let x = [dq[0], dq[1], dq[2], dq[3], curv];
        let predicted: f64 = (0..N).map(|i| self.theta[i] * x[i]).sum();
        let e = dm - predicted;
        let mut px = [0.0; N];
        for (i, v) in px.iter_mut().enumerate() {
            *v = (0..N).map(|j| self.p[i][j] * x[j]).sum();
        }
        let xpx: f64 = (0..N).map(|i| x[i] * px[i]).sum();
        let den = self.forgetting + xpx;
        let k = px.map(|v| v / den);
        for (g, ki) in self.theta.iter_mut().zip(k) {
            *g += ki * e;
        }
        for (row, ki) in self.p.iter_mut().zip(k) {
            for (v, pxj) in row.iter_mut().zip(px) {
                *v = (*v - ki * pxj) / self.forgetting;
            }
        }
        let trace: f64 = (0..N).map(|i| self.p[i][i]).sum();
        let cap = N as f64 * INITIAL_COVARIANCE;
        if trace > cap {
            let s = cap / trace;
            for row in &mut self.p {
                for v in row {
                    *v *= s;
                }
            }
        }
        let scale = dm.abs().max(predicted.abs()).max(1e-15);
        self.last_relative_error = e.abs() / scale;
        self.samples += 1;
    }

    /// The curvature estimate h, per degree^2.
    pub fn curvature_per_deg2(&self) -> f64 {
        self.theta[4]
    }

    /// Samples taken so far.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// |a-priori prediction error| / max(|dQ|, |predicted dQ|) of the last sample (1 before
    /// any sample): how poorly the estimate predicted the last step.
    pub fn last_relative_error(&self) -> f64 {
        self.last_relative_error
    }

    /// The estimated gradient over all four planar joints at `at_deg`, per rad.
    pub fn gradient_per_rad(&self, at_deg: [f64; 4]) -> [f64; 4] {
        std::array::from_fn(|i| (self.theta[i] + self.theta[4] * at_deg[i]).to_degrees())
    }

    /// The estimated d Q / d (proximal, distal) of `finger` at `at_deg`, per rad.
    pub fn finger_gradient_per_rad(&self, finger: Finger, at_deg: [f64; 4]) -> [f64; 2] {
        let g = self.gradient_per_rad(at_deg);
        let i = 2 * finger.index();
        [g[i], g[i + 1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// dQ of the quadratic Q(q) = g0 . q + (h / 2) |q|^2 from `a` to `b` (degrees).
    fn quadratic(g0: [f64; 4], h: f64, a: [f64; 4], b: [f64; 4]) -> f64 {
        let q = |v: [f64; 4]| -> f64 { (0..4).map(|i| g0[i] * v[i] + 0.5 * h * v[i] * v[i]).sum() };
        q(b) - q(a)
    }

    #[test]
    fn recovers_a_quadratic_and_its_gradient_at_the_current_joints() {
        // Q = 0.3 q0 - 0.1 q1 + 0.02 q2 + 0.5 q3 + 0.01 |q|^2 (per degree): the gradient at
        // q is g0 + 0.02 q, worked out here by hand, not by the estimator.
        let g0 = [0.3, -0.1, 0.02, 0.5];
        let h = 0.02;
        // A wandering path of 16 steps of about 0.5 deg around (10, -5, 3, 7) deg.
        let path: Vec<[f64; 4]> = (0..17)
            .map(|k| {
                let t = f64::from(k);
                [
                    10.0 + 0.6 * (0.9 * t).sin(),
                    -5.0 + 0.6 * (1.3 * t + 1.0).cos(),
                    3.0 + 0.6 * (0.7 * t + 2.0).sin(),
                    7.0 + 0.6 * (1.7 * t).cos(),
                ]
            })
            .collect();
        let mut est = OnlineGradient::new(1.0);
        for w in path.windows(2) {
            est.update(w[0], w[1], quadratic(g0, h, w[0], w[1]));
        }
        let at = path[path.len() - 1];
        let want: [f64; 4] = std::array::from_fn(|i| g0[i] + h * at[i]);
        let got = est.gradient_per_rad(at).map(f64::to_radians);
        for (a, b) in got.iter().zip(want) {
            // The prior (P(0) = 1e4 I) shifts the answer by about 1e-4 of it.
            assert!((a - b).abs() < 1e-3, "{a} vs {b}");
        }
        // h alone is identified less well than g(q): over a path 0.6 deg wide around a point
        // 13 deg from the origin, a change of h is nearly made up by g0.
        assert!(
            (est.curvature_per_deg2() - h).abs() < 0.1 * h,
            "h {}",
            est.curvature_per_deg2()
        );
        assert!(est.last_relative_error() < 1e-3);
        assert_eq!(est.samples(), 16);
        let f2 = est
            .finger_gradient_per_rad(Finger::F2, at)
            .map(f64::to_radians);
        assert!((f2[0] - want[2]).abs() < 1e-3 && (f2[1] - want[3]).abs() < 1e-3);
    }

    #[test]
    fn ignores_a_step_that_did_not_move() {
        let mut est = OnlineGradient::new(0.9);
        est.update([1.0; 4], [1.0; 4], 1.0);
        est.update([0.0; 4], [1.0, 0.0, 0.0, 0.0], f64::NAN);
        assert_eq!(est.samples(), 0);
        assert_eq!(est.gradient_per_rad([3.0; 4]), [0.0; 4]);
    }
}
