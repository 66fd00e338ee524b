//! The online gradient: recursive least squares with forgetting over the steps the hand has
//! made and sensed.
//!
//! Model: between the last accepted step and the newly sensed one, the measure changes by
//! dQ ~= g . dq, with dq the change of the four sensed planar joints (degrees) and g the
//! measure's gradient over them. Both fingers' joints are regressors: the independent finger
//! moves on purpose and the follower moves to keep the contact distance, and the roles
//! alternate, so over a few steps the samples span all four joints. The gradient of the
//! independent finger is then the two entries of g for its joints: the same partial gradient
//! an analytic measure gives, so the descent is Algorithm 1's, with g in place of Qc's.
//!
//! Update per sample (x = dq, y = dQ, lambda = forgetting):
//!   e = y - g . x,  k = P x / (lambda + x' P x),  g += k e,  P = (P - k x' P) / lambda.
//! P starts at `INITIAL_COVARIANCE` * I and its trace is capped at 4 times that (no wind-up
//! along directions the samples stop exciting).

use crate::hand::Finger;

/// P(0) = this * I, (1/deg)^2: against samples of about 0.5 deg (information 0.25 deg^2
/// each) the prior g = 0 weighs 1e-4 of one sample, so the first samples decide.
pub const INITIAL_COVARIANCE: f64 = 1.0e4;

/// Joint changes below this (deg, Euclidean over the four) carry no information.
const MIN_STEP_DEG: f64 = 1e-6;

/// The estimator's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineGradient {
    /// dQ/dq per degree, [theta2, theta3, theta5, theta6].
    g: [f64; 4],
    p: [[f64; 4]; 4],
    forgetting: f64,
    samples: u32,
    last_relative_error: f64,
}

impl OnlineGradient {
    /// A fresh estimate (g = 0) with forgetting factor `forgetting` in (0, 1].
    pub fn new(forgetting: f64) -> Self {
        let mut p = [[0.0; 4]; 4];
        for (i, row) in p.iter_mut().enumerate() {
            row[i] = INITIAL_COVARIANCE;
        }
        OnlineGradient {
            g: [0.0; 4],
            p,
            forgetting,
            samples: 0,
            last_relative_error: 1.0,
        }
    }

    /// Add one sample: the joints changed by `dq_deg` and the measure by `dm`.
    pub fn update(&mut self, dq_deg: [f64; 4], dm: f64) {
        let norm = dq_deg.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm >= MIN_STEP_DEG && dm.is_finite()) {
            return;
        }
        let x = dq_deg;
        let predicted: f64 = (0..4).map(|i| self.g[i] * x[i]).sum();
        let e = dm - predicted;
        let mut px = [0.0; 4];
        for (i, v) in px.iter_mut().enumerate() {
            *v = (0..4).map(|j| self.p[i][j] * x[j]).sum();
        }
        let xpx: f64 = (0..4).map(|i| x[i] * px[i]).sum();
        let den = self.forgetting + xpx;
        let k = px.map(|v| v / den);
        for (g, ki) in self.g.iter_mut().zip(k) {
            *g += ki * e;
        }
        // P = (P - k (P x)') / lambda; P is symmetric, so x' P = (P x)'.
        for (row, ki) in self.p.iter_mut().zip(k) {
            for (v, pxj) in row.iter_mut().zip(px) {
                *v = (*v - ki * pxj) / self.forgetting;
            }
        }
        let trace: f64 = (0..4).map(|i| self.p[i][i]).sum();
        let cap = 4.0 * INITIAL_COVARIANCE;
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

    /// Samples taken so far.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// |a-priori prediction error| / max(|dQ|, |predicted dQ|) of the last sample (1 before
    /// any sample): how poorly the estimate predicted the last step.
    pub fn last_relative_error(&self) -> f64 {
        self.last_relative_error
    }

    /// The estimated gradient over all four planar joints, per rad.
    pub fn gradient_per_rad(&self) -> [f64; 4] {
        self.g.map(|v| v * 180.0 / std::f64::consts::PI)
    }

    /// The estimated d Q / d (proximal, distal) of `finger`, per rad.
    pub fn finger_gradient_per_rad(&self, finger: Finger) -> [f64; 2] {
        let g = self.gradient_per_rad();
        let i = 2 * finger.index();
        [g[i], g[i + 1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_linear_map_exactly_from_four_independent_samples() {
        // dQ = 0.3 dq0 - 0.1 dq1 + 0.02 dq2 + 0.5 dq3 (per degree).
        let g = [0.3, -0.1, 0.02, 0.5];
        let mut est = OnlineGradient::new(1.0);
        let xs = [
            [0.5, 0.0, 0.1, 0.0],
            [0.0, 0.5, 0.0, -0.2],
            [0.1, -0.1, 0.5, 0.0],
            [0.0, 0.2, 0.0, 0.5],
            [0.3, 0.3, -0.3, 0.3],
            [-0.2, 0.1, 0.4, -0.1],
        ];
        for x in xs {
            let y: f64 = (0..4).map(|i| g[i] * x[i]).sum();
            est.update(x, y);
        }
        let got = est.gradient_per_rad().map(|v| v.to_radians());
        for (a, b) in got.iter().zip(g) {
            // The prior g = 0 with P(0) = 1e4 I shifts the answer by about 1e-4 of it.
            assert!((a - b).abs() < 1e-3, "{a} vs {b}");
        }
        assert!(est.last_relative_error() < 1e-3);
        assert_eq!(est.samples(), 6);
    }

    #[test]
    fn ignores_a_step_that_did_not_move() {
        let mut est = OnlineGradient::new(0.9);
        est.update([0.0; 4], 1.0);
        est.update([1.0, 0.0, 0.0, 0.0], f64::NAN);
        assert_eq!(est.samples(), 0);
        assert_eq!(est.gradient_per_rad(), [0.0; 4]);
    }
}
