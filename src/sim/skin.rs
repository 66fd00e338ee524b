//! The "skin" contact-patch model: each pad is a compliant layer `skin_depth_mm` thick; the
//! load at a point of the pad is how far the object reaches into that layer there, measured
//! on the exact object geometry (not the physics hull), sampled on a grid finer than the
//! texels and handed to the texels with bilinear weights. The pad's
//! solver normal force is shared out in those proportions. Samples beyond the sensing rows
//! (the pad surface goes on past the first and last rows) take part in the sharing but are
//! not reported, so a patch hanging over the end of the sensor loses the part that is off it.
//! Across the pad the skin ends where the pad does (the collider is as wide as the matrix):
//! the edge columns take the load up to the pad's edges, so a line contact across the whole
//! pad (a cylinder longer than the pad is wide) reads its full force.
//!
//! Why: the physics uses convex hulls for the ellipsoid and the two-curvature body, and the
//! hull's contact manifold is one facet that stays selected until another one is deeper, so
//! manifold points move along the pad in a sawtooth of a few mm. The distance field of the
//! true shape moves smoothly, like the pressure patch of the real rubber pad.

use super::config::ObjectShape;
use super::geometry::{PROXIMAL_PAD_START_Z_MM, PROXIMAL_PAD_X_MM};
use crate::hand::PadPart;
use crate::kinematics::{
    ARC_CENTER_X3, ARC_CENTER_Y3, ARC_RADIUS_MM, CGX_MAX_MM, FLAT_LENGTH_MM, FLAT_START_X3, FLAT_Y3,
};
use crate::tactile::{CELLS_X, MatrixLayout};

/// Virtual texels beyond the first and last rows that share the load but are not reported.
const BORDER_TEXELS: isize = 2;

/// Point of the pad surface at pad coordinates, extended beyond the sensing area (flat
/// continuation before cgx = 0, the arc up to the tip), and the surface's outward unit normal
/// there (+x on the proximal pad and the fingertip's flat, radial on its arc); link frame.
/// `None` past the fingertip's tip.
pub(crate) fn surface_link_mm(
    part: PadPart,
    cgx_mm: f64,
    cgy_mm: f64,
) -> Option<([f64; 3], [f64; 3])> {
    let flat_normal = [1.0, 0.0, 0.0];
    match part {
        PadPart::Proximal => Some((
            [PROXIMAL_PAD_X_MM, cgy_mm, PROXIMAL_PAD_START_Z_MM + cgx_mm],
            flat_normal,
        )),
        PadPart::Distal => {
            if cgx_mm < FLAT_LENGTH_MM {
                Some(([FLAT_Y3, cgy_mm, FLAT_START_X3 + cgx_mm], flat_normal))
            } else if cgx_mm <= CGX_MAX_MM {
                let (sin, cos) = ((cgx_mm - FLAT_LENGTH_MM) / ARC_RADIUS_MM).sin_cos();
                Some((
                    [
                        ARC_CENTER_Y3 + ARC_RADIUS_MM * cos,
                        cgy_mm,
                        ARC_CENTER_X3 + ARC_RADIUS_MM * sin,
                    ],
                    [cos, 0.0, sin],
                ))
            } else {
                None
            }
        }
    }
}

/// Sub-samples of the skin per texel along the pad (`cgx`) and across it (`cgy`).
const SUB_X: usize = 4;
const SUB_Y: usize = 2;

/// One sample point of the skin, with the texels it loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SkinSample {
    /// Pad coordinate along the pad, mm.
    pub cgx_mm: f64,
    /// Pad coordinate across the pad, mm.
    pub cgy_mm: f64,
    /// Point on the pad surface, link frame, mm.
    pub link_mm: [f64; 3],
    /// Outward unit normal of the pad surface there, link frame.
    pub normal_link: [f64; 3],
    /// The four texels around the sample with their bilinear weights; `None` for a virtual
    /// or masked texel (its share is lost, as it would be off the real sensor).
    pub targets: [(Option<usize>, f64); 4],
}

/// The skin samples of matrix `m`: a grid `SUB_X` x `SUB_Y` times finer than the texels,
/// covering the pad and a border of `BORDER_TEXELS`. Each sample's load goes to its four
/// neighbouring texels with bilinear weights, which sum to one and reproduce linear
/// functions: the barycenter of the texel values equals the barycenter of the sampled load
/// (away from the edges), whatever the patch size.
pub(crate) fn skin_samples(m: &MatrixLayout) -> Vec<SkinSample> {
    let rows = m.cells_y as isize;
    let cols = CELLS_X as isize;
    let cell_of = |r: isize, c: isize| {
        ((0..rows).contains(&r) && (0..cols).contains(&c) && m.is_active(r as usize, c as usize))
            .then(|| m.offset + r as usize * CELLS_X + c as usize)
    };
    let mut out = Vec::new();
    let n_rows = (rows - 1 + 2 * BORDER_TEXELS) as usize * SUB_X;
    // Across: from edge to edge of the pad (column coordinates -0.5 .. cols - 0.5).
    let n_cols = cols as usize * SUB_Y;
    for i in 0..=n_rows {
        let u_row = -(BORDER_TEXELS as f64) + i as f64 / SUB_X as f64;
        for j in 0..=n_cols {
            let u_col = -0.5 + j as f64 / SUB_Y as f64;
            let (cgx, cgy) = (m.row_cgx_mm(u_row), MatrixLayout::col_cgy_mm(u_col));
            let Some((link_mm, normal_link)) = surface_link_mm(m.part, cgx, cgy) else {
                continue;
            };
            let (r0, c0) = (u_row.floor(), u_col.floor());
            let (fr, fc) = (u_row - r0, u_col - c0);
            let (r0, c0) = (r0 as isize, c0 as isize);
            // The edge columns reach the pad's edges.
            let (ca, cb) = (c0.clamp(0, cols - 1), (c0 + 1).clamp(0, cols - 1));
            let targets = [
                (cell_of(r0, ca), (1.0 - fr) * (1.0 - fc)),
                (cell_of(r0 + 1, ca), fr * (1.0 - fc)),
                (cell_of(r0, cb), (1.0 - fr) * fc),
                (cell_of(r0 + 1, cb), fr * fc),
            ];
            out.push(SkinSample {
                cgx_mm: cgx,
                cgy_mm: cgy,
                link_mm,
                normal_link,
                targets,
            });
        }
    }
    out
}

/// Signed distance (mm, negative inside) from `q` (object frame, mm) to the exact object.
pub(crate) fn object_sdf_mm(shape: &ObjectShape, q: [f64; 3]) -> f64 {
    let [x, y, z] = q;
    let extrude = |d2: f64, half_len: f64| {
        let dy = y.abs() - half_len;
        let (a, b) = (d2.max(0.0), dy.max(0.0));
        (a * a + b * b).sqrt() + d2.max(dy).min(0.0)
    };
    match *shape {
        ObjectShape::Mesh { ref loaded, .. } => loaded.get().map_or(f64::INFINITY, |m| m.sdf_mm(q)),
        ObjectShape::Sphere { radius_mm } => (x * x + y * y + z * z).sqrt() - radius_mm,
        ObjectShape::Box { size_mm } => {
            let d = [
                x.abs() - 0.5 * size_mm[0],
                y.abs() - 0.5 * size_mm[1],
                z.abs() - 0.5 * size_mm[2],
            ];
            let outside = d.iter().map(|v| v.max(0.0).powi(2)).sum::<f64>().sqrt();
            outside + d[0].max(d[1]).max(d[2]).min(0.0)
        }
        ObjectShape::Cylinder {
            radius_mm,
            length_mm,
        } => extrude((x * x + z * z).sqrt() - radius_mm, 0.5 * length_mm),
        ObjectShape::Ellipsoid {
            semi_axes_mm: [a, b, c],
            ..
        } => {
            // First-order distance |q/A| - 1 scaled by the gradient: exact on the surface and
            // accurate to well under a micrometre within the skin depth for these shapes.
            let k0 = ((x / a).powi(2) + (y / b).powi(2) + (z / c).powi(2)).sqrt();
            let k1 = ((x / (a * a)).powi(2) + (y / (b * b)).powi(2) + (z / (c * c)).powi(2)).sqrt();
            if k1 > 0.0 {
                k0 * (k0 - 1.0) / k1
            } else {
                -a.min(b).min(c)
            }
        }
        ObjectShape::TwoCurvature {
            radius_a_mm,
            radius_b_mm,
            center_distance_mm,
            length_mm,
            ..
        } => extrude(
            two_circle_hull_sdf(x, z, radius_a_mm, radius_b_mm, center_distance_mm),
            0.5 * length_mm,
        ),
    }
}

/// Signed distance in the (x, z) plane to the convex hull of a circle of radius `ra` at the
/// origin and one of radius `rb` at (0, `h`). The two common outer tangents touch the circles
/// where the outward normal is (+-sqrt(1 - s^2), s), s = (ra - rb) / h; between the touching
/// points the boundary is the tangent line, beyond them the circles.
fn two_circle_hull_sdf(x: f64, z: f64, ra: f64, rb: f64, h: f64) -> f64 {
    // Plain square roots: `hypot` guards against overflow we cannot have here and is slow.
    let circle_a = (x * x + z * z).sqrt() - ra;
    let circle_b = (x * x + (z - h) * (z - h)).sqrt() - rb;
    if h <= (ra - rb).abs() {
        return circle_a.min(circle_b);
    }
    let s = (ra - rb) / h;
    let c = (1.0 - s * s).sqrt();
    let x = x.abs();
    let along = -s * x + c * z; // coordinate along the tangent line
    if along < 0.0 {
        circle_a
    } else if along > c * h {
        circle_b
    } else {
        c * x + s * z - ra
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geometry::PAD_HALF_WIDTH_MM;

    /// Each sample's normal is perpendicular to the surface: a neighbour along the pad lies
    /// in the tangent plane to second order (the arc's sagitta, 0.1 mm^2 / 120 mm here).
    #[test]
    fn sample_normals_are_unit_and_perpendicular_to_the_surface() {
        for part in [PadPart::Proximal, PadPart::Distal] {
            for k in 0..160 {
                let cgx = f64::from(k) * 0.4;
                let (Some((p, n)), Some((q, _))) = (
                    surface_link_mm(part, cgx, 0.0),
                    surface_link_mm(part, cgx + 0.01, 0.0),
                ) else {
                    continue;
                };
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                assert!((len - 1.0).abs() < 1e-12);
                let dot: f64 = (0..3).map(|i| (q[i] - p[i]) * n[i]).sum();
                assert!(dot.abs() < 1e-5, "{part:?} at cgx {cgx}: {dot}");
                // Outward: away from the arc's centre, +x on the flats.
                assert!(n[0] > 0.0, "{part:?} at cgx {cgx}: {n:?}");
            }
        }
    }

    #[test]
    fn distances_of_simple_points() {
        let cyl = ObjectShape::Cylinder {
            radius_mm: 10.0,
            length_mm: 40.0,
        };
        assert!((object_sdf_mm(&cyl, [13.0, 5.0, 0.0]) - 3.0).abs() < 1e-12);
        assert!((object_sdf_mm(&cyl, [0.0, 0.0, -9.0]) + 1.0).abs() < 1e-12);
        let ell = ObjectShape::Ellipsoid {
            semi_axes_mm: [15.0, 25.0, 20.0],
        };
        assert!(object_sdf_mm(&ell, [15.0, 0.0, 0.0]).abs() < 1e-12);
        assert!((object_sdf_mm(&ell, [0.0, 0.0, 20.5]) - 0.5).abs() < 1e-3);
        let two = ObjectShape::TwoCurvature {
            radius_a_mm: 15.0,
            radius_b_mm: 8.0,
            center_distance_mm: 20.0,
            length_mm: 40.0,
            facet_deg: 3.0,
        };
        assert!((object_sdf_mm(&two, [0.0, 0.0, -16.0]) - 1.0).abs() < 1e-12);
        assert!((object_sdf_mm(&two, [0.0, 0.0, 29.0]) - 1.0).abs() < 1e-12);
        // On the tangent strip: the point ra*(c, s) is on the surface.
        let s = 7.0 / 20.0;
        let c = (1.0f64 - s * s).sqrt();
        assert!(object_sdf_mm(&two, [-15.0 * c, 0.0, 15.0 * s]).abs() < 1e-12);
    }

    #[test]
    fn sample_weights_are_a_partition_of_unity_with_exact_barycenters() {
        let d = MatrixLayout::of(1).unwrap_or_else(|| unreachable!());
        let samples = skin_samples(&d);
        for s in &samples {
            let w: f64 = s.targets.iter().map(|t| t.1).sum();
            assert!((w - 1.0).abs() < 1e-12);
        }
        // The skin ends at the pad's edges across the pad; between the edge columns' centres
        // and the edges, samples load the edge column alone.
        let edge_col = MatrixLayout::col_cgy_mm((CELLS_X - 1) as f64);
        for s in &samples {
            assert!(s.cgy_mm.abs() <= PAD_HALF_WIDTH_MM + 1e-9, "{s:?}");
            if s.cgy_mm.abs() > edge_col + 1e-9 {
                let col = if s.cgy_mm < 0.0 { 0 } else { CELLS_X - 1 };
                for (cell, w) in s.targets {
                    if let Some(cell) = cell.filter(|_| w > 0.0) {
                        assert_eq!((cell - d.offset) % CELLS_X, col, "{s:?}");
                    }
                }
            }
        }
        // Every sample between the column centres whose four texels are all real and active
        // hands its load to them with the sample itself as their barycenter.
        let mut interior = 0;
        for s in samples.iter().filter(|s| {
            s.cgy_mm.abs() <= edge_col + 1e-9 && s.targets.iter().all(|t| t.0.is_some())
        }) {
            let (mut x, mut y) = (0.0, 0.0);
            for (cell, w) in s.targets {
                let i = cell.unwrap_or_else(|| unreachable!()) - d.offset;
                x += w * d.row_cgx_mm((i / CELLS_X) as f64);
                y += w * MatrixLayout::col_cgy_mm((i % CELLS_X) as f64);
            }
            assert!(
                (x - s.cgx_mm).abs() < 1e-9 && (y - s.cgy_mm).abs() < 1e-9,
                "{s:?}"
            );
            interior += 1;
        }
        assert!(interior > 300, "{interior}");
    }
}
