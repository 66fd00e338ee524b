//! Friction constraint at two contacts (replaces the printed Eq. 12-14).
//!
//! At each contact i, beta_i is the angle between the outward sensor normal n_i and the
//! segment from P_i to the other contact. The grasp is acceptable when both beta_i are below
//! alpha = atan(mu).

use crate::kinematics::Vec2;

/// Result of the friction test, with the margins it computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionCheck {
    /// Angle at contact 1 between n1 and P1->P2, rad.
    pub beta1_rad: f64,
    /// Angle at contact 2 between n2 and P2->P1, rad.
    pub beta2_rad: f64,
    /// Friction cone half-angle atan(mu), rad.
    pub alpha_rad: f64,
}

impl FrictionCheck {
    /// Both contacts strictly inside their cones.
    pub fn holds(&self) -> bool {
        self.beta1_rad < self.alpha_rad && self.beta2_rad < self.alpha_rad
    }

    /// The smaller of the two margins alpha - beta_i, rad (negative when violated).
    pub fn margin_rad(&self) -> f64 {
        (self.alpha_rad - self.beta1_rad).min(self.alpha_rad - self.beta2_rad)
    }
}

fn angle_between(a: Vec2, b: Vec2) -> f64 {
    // atan2 of cross and dot: accurate for small and near-pi angles alike.
    let cross = a.x * b.y - a.y * b.x;
    cross.abs().atan2(a.dot(&b))
}

/// The friction test for contacts (p1, outward normal n1) and (p2, n2) with coefficient `mu`.
///
/// Coincident contacts have no segment direction: both betas are then pi (the test fails).
pub fn friction_check(p1: Vec2, n1: Vec2, p2: Vec2, n2: Vec2, mu: f64) -> FrictionCheck {
    let seg = p2 - p1;
    let alpha_rad = mu.max(0.0).atan();
    if seg.norm() <= f64::EPSILON * (p1.norm() + p2.norm() + 1.0) {
        return FrictionCheck {
            beta1_rad: std::f64::consts::PI,
            beta2_rad: std::f64::consts::PI,
            alpha_rad,
        };
    }
    FrictionCheck {
        beta1_rad: angle_between(n1, seg),
        beta2_rad: angle_between(n2, -seg),
        alpha_rad,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mu_0_4_gives_21_80_deg() {
        let c = friction_check(
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(10.0, 0.0),
            Vec2::new(-1.0, 0.0),
            0.4,
        );
        assert!((c.alpha_rad.to_degrees() - 21.801_409_486_351_81).abs() < 1e-9);
        assert!(c.beta1_rad.abs() < 1e-15 && c.beta2_rad.abs() < 1e-15);
        assert!(c.holds());
    }

    #[test]
    fn tilted_segment_golden() {
        // Segment (10, 3): angle atan(3/10) = 16.699 deg from both horizontal normals.
        let c = friction_check(
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(10.0, 3.0),
            Vec2::new(-1.0, 0.0),
            0.4,
        );
        assert!((c.beta1_rad.to_degrees() - 16.699_244_233_993_62).abs() < 1e-9);
        assert!((c.beta2_rad.to_degrees() - 16.699_244_233_993_62).abs() < 1e-9);
        assert!(c.holds());
        // Segment (10, 5): 26.565 deg > 21.80 deg: outside the cone.
        let c = friction_check(
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(10.0, 5.0),
            Vec2::new(-1.0, 0.0),
            0.4,
        );
        assert!(!c.holds());
        assert!(c.margin_rad() < 0.0);
    }

    #[test]
    fn coincident_contacts_fail() {
        let p = Vec2::new(3.0, 4.0);
        assert!(!friction_check(p, Vec2::new(1.0, 0.0), p, Vec2::new(-1.0, 0.0), 0.4).holds());
    }
}
