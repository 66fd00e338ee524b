//! The compliant pinch's fingers: pinch.xml's two-hinge chains, integrated by the pads'
//! coupled step (`sim::pads::coupling`) rather than by rapier.

use super::{
    DISTAL, JOINT_RANGE_RAD, KP, KV_DISTAL, KV_PROXIMAL, PROXIMAL, PROXIMAL_LENGTH_M, TARGET_Q_RAD,
};
use crate::sim::pads::coupling::Finger;
use nalgebra::{Isometry3, Matrix2, Matrix3, UnitQuaternion, Vector2, Vector3};

/// One finger of the compliant pinch: its fixed base and its joints' angles and rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct FingerState {
    /// The base hinge's frame, world, mm.
    pub base_mm: Isometry3<f64>,
    /// Proximal and distal angles, rad, and rates, rad/s.
    pub q: Vector2<f64>,
    pub qdot: Vector2<f64>,
}

impl FingerState {
    /// The proximal and distal links' poses (their hinges' frames) at angles `q`, world, mm:
    /// pinch.xml's chain, hinges about y, the distal hinge 86.5 mm up the proximal link.
    pub fn links_mm(&self, q: &Vector2<f64>) -> [Isometry3<f64>; 2] {
        let hinge = |a: f64| {
            Isometry3::from_parts(
                Default::default(),
                UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a),
            )
        };
        let prox = self.base_mm * hinge(q[0]);
        let up = Isometry3::translation(0.0, 0.0, f64::from(PROXIMAL_LENGTH_M) * 1000.0);
        [prox, prox * up * hinge(q[1])]
    }

    /// The finger as the coupled step sees it over a step of `h_s`: joint axes and origins,
    /// rates, the step impedance M(q) + h kv + h^2 kp and the free momentum
    /// M qdot + h (kp (q_target - q) + tau_gravity). The servo is pinch.xml's (its 1.5 N m
    /// clamp is far from the pinch's 0.3 N m); the Coriolis and centrifugal terms, of the
    /// order of m l^2 qdot^2 (below 1e-4 N m while the fingers close and hold), are left out.
    pub fn model(&self, h_s: f64) -> Finger {
        let [prox, dist] = self.links_mm(&self.q);
        let y = Vector3::y();
        let axes = [prox.rotation * y, dist.rotation * y];
        let origins = [
            prox.translation.vector / 1000.0,
            dist.translation.vector / 1000.0,
        ];
        let g = Vector3::new(0.0, 0.0, -9.81);
        let mut m = Matrix2::zeros();
        let mut tau_g = Vector2::zeros();
        for (pose, (mass, com_z, inertia), joints) in [(prox, PROXIMAL, 1), (dist, DISTAL, 2)] {
            let c = pose * nalgebra::Point3::new(0.0, 0.0, com_z * 1000.0) / 1000.0;
            let r = pose.rotation.to_rotation_matrix().into_inner();
            let i_world = r * Matrix3::from_diagonal(&Vector3::from(inertia)) * r.transpose();
            let jv = |j: usize| {
                if j < joints {
                    axes[j].cross(&(c.coords - origins[j]))
                } else {
                    Vector3::zeros()
                }
            };
            let jw = |j: usize| {
                if j < joints {
                    axes[j]
                } else {
                    Vector3::zeros()
                }
            };
            for a in 0..2 {
                tau_g[a] += jv(a).dot(&(g * mass));
                for b in 0..2 {
                    m[(a, b)] += mass * jv(a).dot(&jv(b)) + jw(a).dot(&(i_world * jw(b)));
                }
            }
        }
        let kv = Matrix2::from_diagonal(&Vector2::new(KV_PROXIMAL, KV_DISTAL));
        let target = Vector2::from(TARGET_Q_RAD);
        Finger {
            axes,
            origins_m: origins,
            qdot: self.qdot,
            impedance: m + kv * h_s + Matrix2::identity() * (KP * h_s * h_s),
            free: m * self.qdot + (KP * (target - self.q) + tau_g) * h_s,
        }
    }

    /// Advance to the rates `qdot` over `h_s` (the implicit step's q1 = q0 + h qdot1), within
    /// the joints' range.
    pub fn advance(&mut self, qdot: Vector2<f64>, h_s: f64) {
        self.qdot = qdot;
        self.q = (self.q + qdot * h_s).map(|a| a.clamp(-JOINT_RANGE_RAD, JOINT_RANGE_RAD));
    }
}
