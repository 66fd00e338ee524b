//! Direct (Eq. 5-6) and inverse (Eq. 7-11, corrected) kinematics of the fingers f1 and f2.
//!
//! World frame = base frame of f1; f2's base is at (66, 0) and f2 is the mirror image of f1
//! about x = 33. Planar vectors are (x, z) in mm; angles are radians.

use super::Vec2;
use super::fingertip::{FingertipError, VirtualLink, surface_point, virtual_link};
use crate::hand::Finger;
use std::f64::consts::{FRAC_PI_2, PI};
use thiserror::Error;

/// Proximal link length |O C|, mm.
pub const PROXIMAL_LENGTH_MM: f64 = 86.5;
/// x of f2's base in the world frame, mm.
pub const F2_BASE_X_MM: f64 = 66.0;
/// Joint limit of the four planar joints, rad (+-90 deg).
const PLANAR_LIMIT_RAD: f64 = FRAC_PI_2;
const LIMIT_TOL_RAD: f64 = 1e-9;
const REACH_TOL_MM: f64 = 1e-9;

/// A fingertip contact in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Contact point P, world (x, z), mm.
    pub point: Vec2,
    /// Outward sensor normal at P, world, unit.
    pub normal: Vec2,
    /// Distal joint C, world, mm.
    pub distal_joint: Vec2,
    /// The virtual link (r, phi) of the contact.
    pub link: VirtualLink,
}

/// Which elbow of the two-link inverse kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// The paper's branch: theta_dist > phi - pi/2 (0 < rho < pi with C counter-clockwise of
    /// O->P in the finger's own frame).
    Paper,
    /// The other elbow. Never chosen unless asked for.
    OtherElbow,
}

/// An inverse-kinematics answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Proximal joint, rad.
    pub prox_rad: f64,
    /// Distal joint, rad.
    pub dist_rad: f64,
    /// The branch this is.
    pub branch: Branch,
    /// Interior angle at C of the triangle O-C-P, rad (pi = distal link straight in line).
    pub rho_rad: f64,
}

/// Why inverse kinematics has no answer.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum IkError {
    /// The point is out of reach for this contact location.
    #[error(
        "point is {distance_mm:.3} mm from the {finger} base; with this contact it must be between {min_mm:.3} and {max_mm:.3} mm"
    )]
    Unreachable {
        /// The finger.
        finger: Finger,
        /// |O P|.
        distance_mm: f64,
        /// |86.5 - r|.
        min_mm: f64,
        /// 86.5 + r.
        max_mm: f64,
    },
    /// The solution leaves the joint limits.
    #[error("{finger} would need its {joint} joint at {value_deg:.3} deg, outside [-90, 90]")]
    JointLimit {
        /// The finger.
        finger: Finger,
        /// "proximal" or "distal".
        joint: &'static str,
        /// The angle needed.
        value_deg: f64,
    },
    /// The contact location is off the sensor surface.
    #[error(transparent)]
    OffSurface(#[from] FingertipError),
    /// A non-finite input.
    #[error("inverse kinematics was given a non-finite point")]
    NonFinite,
}

/// Map between a finger's own frame and the world frame (an involution: its own inverse).
fn to_local_point(finger: Finger, p: Vec2) -> Vec2 {
    match finger {
        Finger::F1 => p,
        Finger::F2 => Vec2::new(F2_BASE_X_MM - p.x, p.y),
    }
}

fn to_local_vector(finger: Finger, v: Vec2) -> Vec2 {
    match finger {
        Finger::F1 => v,
        Finger::F2 => Vec2::new(-v.x, v.y),
    }
}

fn wrap_pi(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w <= -PI { w + 2.0 * PI } else { w }
}

/// Direct kinematics: contact point, normal and distal joint of `finger` with joints
/// (`prox`, `dist`) and the contact at arc length `cgx_mm` on its fingertip.
pub fn fk(
    finger: Finger,
    prox_rad: f64,
    dist_rad: f64,
    cgx_mm: f64,
) -> Result<Contact, FingertipError> {
    let sp = surface_point(cgx_mm)?;
    let link = virtual_link(cgx_mm)?;
    let a = prox_rad + dist_rad;
    let (sa, ca) = a.sin_cos();
    let x3 = Vec2::new(sa, ca);
    let y3 = Vec2::new(ca, -sa);
    let c = PROXIMAL_LENGTH_MM * Vec2::new(prox_rad.sin(), prox_rad.cos());
    let p = c + x3 * sp.point.x + y3 * sp.point.y;
    let n = x3 * sp.normal.x + y3 * sp.normal.y;
    Ok(Contact {
        point: to_local_point(finger, p),
        normal: to_local_vector(finger, n),
        distal_joint: to_local_point(finger, c),
        link,
    })
}

/// Interior angle opposite side `c` of a triangle with sides `a`, `b`, `c` (half-angle form,
/// well conditioned near 0 and pi).
fn opposite_angle(a: f64, b: f64, c: f64) -> f64 {
    let num = ((c - a + b) * (c + a - b)).max(0.0);
    let den = ((a + b + c) * (a + b - c)).max(0.0);
    2.0 * num.sqrt().atan2(den.sqrt())
}

/// Inverse kinematics on the paper's branch: joints that put the fingertip point at `cgx_mm`
/// on the world point `point`, inside the joint limits.
pub fn ik(finger: Finger, point: Vec2, cgx_mm: f64) -> Result<IkSolution, IkError> {
    ik_branch(finger, point, cgx_mm, Branch::Paper)
}

/// Inverse kinematics on the requested branch.
pub fn ik_branch(
    finger: Finger,
    point: Vec2,
    cgx_mm: f64,
    branch: Branch,
) -> Result<IkSolution, IkError> {
    if !point.x.is_finite() || !point.y.is_finite() {
        return Err(IkError::NonFinite);
    }
    let VirtualLink {
        r_mm: r,
        phi_rad: phi,
    } = virtual_link(cgx_mm)?;
    let p = to_local_point(finger, point);
    let l = PROXIMAL_LENGTH_MM;
    let d = p.norm();
    let (min, max) = ((l - r).abs(), l + r);
    if d < min - REACH_TOL_MM || d > max + REACH_TOL_MM {
        return Err(IkError::Unreachable {
            finger,
            distance_mm: d,
            min_mm: min,
            max_mm: max,
        });
    }
    let d = d.clamp(min, max);
    let rho = opposite_angle(l, r, d);
    let sigma = opposite_angle(l, d, r);
    let gamma = p.y.atan2(p.x);
    let (prox, dist) = match branch {
        Branch::Paper => (FRAC_PI_2 - sigma - gamma, FRAC_PI_2 + phi - rho),
        Branch::OtherElbow => (FRAC_PI_2 + sigma - gamma, phi + rho - 3.0 * FRAC_PI_2),
    };
    let (prox, dist) = (wrap_pi(prox), wrap_pi(dist));
    for (joint, value) in [("proximal", prox), ("distal", dist)] {
        if value.abs() > PLANAR_LIMIT_RAD + LIMIT_TOL_RAD {
            return Err(IkError::JointLimit {
                finger,
                joint,
                value_deg: value.to_degrees(),
            });
        }
    }
    Ok(IkSolution {
        prox_rad: prox.clamp(-PLANAR_LIMIT_RAD, PLANAR_LIMIT_RAD),
        dist_rad: dist.clamp(-PLANAR_LIMIT_RAD, PLANAR_LIMIT_RAD),
        branch,
        rho_rad: rho,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deg(v: f64) -> f64 {
        v.to_radians()
    }

    #[test]
    fn all_zero_golden() {
        let c = fk(Finger::F1, 0.0, 0.0, 0.0).unwrap_or_else(|e| panic!("{e}"));
        assert!((c.point - Vec2::new(15.0, 104.0)).norm() < 1e-12);
        assert!((c.normal - Vec2::new(1.0, 0.0)).norm() < 1e-12);
        let c2 = fk(Finger::F2, 0.0, 0.0, 0.0).unwrap_or_else(|e| panic!("{e}"));
        assert!((c2.point - Vec2::new(51.0, 104.0)).norm() < 1e-12);
        assert!((c2.normal - Vec2::new(-1.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn wrap_is_into_minus_pi_pi() {
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-0.5) + 0.5).abs() < 1e-15);
    }

    #[test]
    fn ik_inverts_fk_at_a_generic_pose() {
        // cgx = 25 gives phi = 71.35 deg: theta_dist = -10 deg is on the paper's branch.
        let c = fk(Finger::F2, deg(30.0), deg(-10.0), 25.0).unwrap_or_else(|e| panic!("{e}"));
        let s = ik(Finger::F2, c.point, 25.0).unwrap_or_else(|e| panic!("{e}"));
        assert!((s.prox_rad - deg(30.0)).abs() < 1e-12);
        assert!((s.dist_rad - deg(-10.0)).abs() < 1e-12);
        // theta_dist = -20 deg is below phi - 90 deg: the other elbow.
        let c = fk(Finger::F2, deg(30.0), deg(-20.0), 25.0).unwrap_or_else(|e| panic!("{e}"));
        let s = ik_branch(Finger::F2, c.point, 25.0, Branch::OtherElbow)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!((s.prox_rad - deg(30.0)).abs() < 1e-12);
        assert!((s.dist_rad - deg(-20.0)).abs() < 1e-12);
    }
}
