//! Contact distance (Eq. 16) and the comfort index Qc (Eq. 17).

use crate::hand::PlanarJoints;
use crate::kinematics::Vec2;

/// Range of each of the four planar joints (theta_max - theta_min), degrees.
pub const JOINT_RANGE_DEG: f64 = 180.0;

/// Qc = sum over theta2, theta3, theta5, theta6 of ((theta_i - 0) / 180 deg)^2.
///
/// The coupled base joint is excluded (fixed at 90 deg, it would add a constant).
pub fn comfort_index(q: &PlanarJoints) -> f64 {
    q.to_deg()
        .iter()
        .map(|t| (t / JOINT_RANGE_DEG).powi(2))
        .sum()
}

/// |P1 - P2| in the (x0, z0) plane, mm.
pub fn contact_distance_mm(p1: Vec2, p2: Vec2) -> f64 {
    (p1 - p2).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_qc() {
        // (30/180)^2 + (20/180)^2 + (40/180)^2 + (10/180)^2 = 3000/32400
        let q = PlanarJoints::from_deg([30.0, -20.0, 40.0, -10.0]);
        assert!((comfort_index(&q) - 3000.0 / 32400.0).abs() < 1e-15);
        assert_eq!(comfort_index(&PlanarJoints::default()), 0.0);
    }

    #[test]
    fn distance_is_euclidean() {
        assert!(
            (contact_distance_mm(Vec2::new(0.0, 0.0), Vec2::new(3.0, 4.0)) - 5.0).abs() < 1e-15
        );
    }
}
