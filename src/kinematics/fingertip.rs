//! The fingertip sensor surface (paper Eq. 1-4, conventions page) in the distal frame x3y3.
//!
//! Origin at the distal joint C, x3 along the distal link, y3 toward the object side of the
//! pad. Arc length `cgx` from x3 = 17.5 mm: a 16 mm flat part at y3 = 15, then an arc of
//! radius 60 mm about K = (33.5, -45) up to the tip at x3 = 66.4 mm.

use super::Vec2;
use thiserror::Error;

/// x3 where the sensing surface (cgx = 0) starts, mm.
pub const FLAT_START_X3: f64 = 17.5;
/// Length of the flat part, mm.
pub const FLAT_LENGTH_MM: f64 = 16.0;
/// y3 of the flat part, mm.
pub const FLAT_Y3: f64 = 15.0;
/// Arc centre K, x3, mm.
pub const ARC_CENTER_X3: f64 = 33.5;
/// Arc centre K, y3, mm.
pub const ARC_CENTER_Y3: f64 = -45.0;
/// Arc radius, mm.
pub const ARC_RADIUS_MM: f64 = 60.0;
/// Arc length at the tip: 16 + 60 asin((66.4 - 33.5) / 60) = 50.8222 mm.
pub const CGX_MAX_MM: f64 = 50.822_195_901_773_135;

/// A `cgx` the surface does not have.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum FingertipError {
    /// `cgx` outside [0, 50.82] mm or not finite.
    #[error("cgx = {cgx_mm} mm is off the fingertip sensor surface (0 to 50.82 mm)")]
    OffSurface {
        /// The value given.
        cgx_mm: f64,
    },
}

/// A point of the sensor surface with its outward unit normal, distal frame, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Position (x3, y3).
    pub point: Vec2,
    /// Outward unit normal (x3, y3).
    pub normal: Vec2,
}

/// The virtual link from C to the contact point: length `r` and angle `phi` from +y3 toward +x3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualLink {
    /// |P|, mm.
    pub r_mm: f64,
    /// atan2(P_x3, P_y3), rad.
    pub phi_rad: f64,
}

/// Closest surface point to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceProjection {
    /// Arc length of the closest point, clamped to the surface, mm.
    pub cgx_mm: f64,
    /// Signed distance along the outward normal (positive outside the pad), mm.
    pub signed_distance_mm: f64,
    /// The closest surface point.
    pub surface: SurfacePoint,
}

const CGX_TOL: f64 = 1e-9;

/// Point and outward normal at arc length `cgx` (mm). Continuous at the flat/arc boundary.
pub fn surface_point(cgx_mm: f64) -> Result<SurfacePoint, FingertipError> {
    if !cgx_mm.is_finite() || !(-CGX_TOL..=CGX_MAX_MM + CGX_TOL).contains(&cgx_mm) {
        return Err(FingertipError::OffSurface { cgx_mm });
    }
    let cgx = cgx_mm.clamp(0.0, CGX_MAX_MM);
    Ok(if cgx < FLAT_LENGTH_MM {
        SurfacePoint {
            point: Vec2::new(FLAT_START_X3 + cgx, FLAT_Y3),
            normal: Vec2::new(0.0, 1.0),
        }
    } else {
        let t = (cgx - FLAT_LENGTH_MM) / ARC_RADIUS_MM;
        let (s, c) = t.sin_cos();
        SurfacePoint {
            point: Vec2::new(
                ARC_CENTER_X3 + ARC_RADIUS_MM * s,
                ARC_CENTER_Y3 + ARC_RADIUS_MM * c,
            ),
            normal: Vec2::new(s, c),
        }
    })
}

/// The virtual link (r, phi) of the contact at `cgx`.
pub fn virtual_link(cgx_mm: f64) -> Result<VirtualLink, FingertipError> {
    let p = surface_point(cgx_mm)?.point;
    Ok(VirtualLink {
        r_mm: p.norm(),
        phi_rad: p.x.atan2(p.y),
    })
}

/// The surface point closest to `p` (distal frame, mm): the inverse of [`surface_point`] for
/// points on or near the surface. Beyond either end, the end point is returned.
pub fn project_onto_surface(p: Vec2) -> SurfaceProjection {
    // Flat candidate.
    let flat_cgx = (p.x - FLAT_START_X3).clamp(0.0, FLAT_LENGTH_MM);
    // Arc candidate: the angle of p about K, measured from +y3 toward +x3.
    let k = Vec2::new(ARC_CENTER_X3, ARC_CENTER_Y3);
    let d = p - k;
    let t_max = (CGX_MAX_MM - FLAT_LENGTH_MM) / ARC_RADIUS_MM;
    let t = d.x.atan2(d.y).clamp(0.0, t_max);
    let arc_cgx = FLAT_LENGTH_MM + ARC_RADIUS_MM * t;
    let best = [flat_cgx, arc_cgx]
        .into_iter()
        .map(|cgx| {
            let sp = surface_point(cgx)
                .unwrap_or_else(|_| unreachable!("clamped cgx is on the surface"));
            (cgx, sp, (p - sp.point).norm())
        })
        .fold(
            None,
            |acc: Option<(f64, SurfacePoint, f64)>, cand| match acc {
                Some(a) if a.2 <= cand.2 => Some(a),
                _ => Some(cand),
            },
        )
        .unwrap_or_else(|| unreachable!("two candidates"));
    let (cgx, sp, dist) = best;
    let side = (p - sp.point).dot(&sp.normal);
    SurfaceProjection {
        cgx_mm: cgx,
        signed_distance_mm: if side >= 0.0 { dist } else { -dist },
        surface: sp,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Golden values worked out by hand from the conventions page.
    #[test]
    fn start_of_flat_part() {
        let s = surface_point(0.0).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.point, Vec2::new(17.5, 15.0));
        assert_eq!(s.normal, Vec2::new(0.0, 1.0));
        let v = virtual_link(0.0).unwrap_or_else(|e| panic!("{e}"));
        // r = sqrt(17.5^2 + 15^2) = sqrt(531.25); phi = atan2(17.5, 15) = 49.3987 deg
        assert!((v.r_mm - 23.048_861_143_232_22).abs() < 1e-12);
        assert!((v.phi_rad.to_degrees() - 49.398_705_354_995_5).abs() < 1e-9);
    }

    #[test]
    fn boundary_is_continuous() {
        let a = surface_point(16.0 - 1e-10).unwrap_or_else(|e| panic!("{e}"));
        let b = surface_point(16.0).unwrap_or_else(|e| panic!("{e}"));
        assert!((a.point - b.point).norm() < 1e-9);
        assert!((a.normal - b.normal).norm() < 1e-9);
        assert!((b.point - Vec2::new(33.5, 15.0)).norm() < 1e-12);
    }

    #[test]
    fn tip_at_x3_66_4() {
        let s = surface_point(CGX_MAX_MM).unwrap_or_else(|e| panic!("{e}"));
        assert!((s.point.x - 66.4).abs() < 1e-9);
        // y3 = -45 + 60 cos(asin(32.9/60)) = -45 + sqrt(3600 - 1082.41) = 5.17557...
        assert!((s.point.y - (-45.0 + (3600.0f64 - 32.9 * 32.9).sqrt())).abs() < 1e-9);
        assert!(surface_point(50.9).is_err());
        assert!(surface_point(-0.1).is_err());
        assert!(surface_point(f64::NAN).is_err());
    }

    #[test]
    fn projection_inverts_the_surface() {
        for i in 0..=100 {
            let cgx = CGX_MAX_MM * f64::from(i) / 100.0;
            let s = surface_point(cgx).unwrap_or_else(|e| panic!("{e}"));
            let outside = project_onto_surface(s.point + s.normal * 0.7);
            assert!(
                (outside.cgx_mm - cgx).abs() < 1e-9,
                "{cgx} -> {}",
                outside.cgx_mm
            );
            assert!((outside.signed_distance_mm - 0.7).abs() < 1e-9);
            let inside = project_onto_surface(s.point - s.normal * 0.3);
            assert!((inside.cgx_mm - cgx).abs() < 1e-9);
            assert!((inside.signed_distance_mm + 0.3).abs() < 1e-9);
        }
    }
}
