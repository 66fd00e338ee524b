//! Pure geometry and colour helpers for the recording: tactile images, friction cones, meshes.

use crate::tactile::{CELLS_X, MAX_VALUE, MatrixLayout, TactileFrame};
use nalgebra::{UnitQuaternion, Vector3};

/// Segments of a friction cone's rim.
const CONE_RIM_SEGMENTS: usize = 24;
/// Generator lines drawn from the apex to the rim.
const CONE_GENERATORS: usize = 8;

/// Viridis colour map at five stops (t = 0, 0.25, 0.5, 0.75, 1).
const VIRIDIS: [[f64; 3]; 5] = [
    [68.0, 1.0, 84.0],
    [59.0, 82.0, 139.0],
    [33.0, 145.0, 140.0],
    [94.0, 201.0, 98.0],
    [253.0, 231.0, 37.0],
];

/// Smallest display full scale, in counts: frames that hold only noise or light touches stay
/// dark instead of being stretched to full colour.
pub const MIN_DISPLAY_FULL_SCALE: u16 = 100;

/// Colour of a cell value on a scale where 0 is dark violet and `full_scale` (or more) is
/// yellow, opaque RGBA.
pub fn cell_rgba(value: u16, full_scale: u16) -> [u8; 4] {
    let full = f64::from(full_scale.max(1));
    let t = (f64::from(value) / full).min(1.0) * 4.0;
    // t is in [0, 4]; the cast truncates toward zero on purpose.
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let c = |k: usize| (VIRIDIS[i][k] + f * (VIRIDIS[i + 1][k] - VIRIDIS[i][k])).round() as u8;
    [c(0), c(1), c(2), 255]
}

/// The display full scale for the active cells of one frame's matrices (as
/// [`tactile_counts`] gives them): their largest value, at least [`MIN_DISPLAY_FULL_SCALE`],
/// at most the sensor's 12-bit maximum. A grasp spreads a few newtons over many texels at a
/// few percent of the 12-bit range each, which on a fixed 0..4095 scale is an all-dark image;
/// the raw values are recorded beside the image.
pub fn display_full_scale(counts: impl IntoIterator<Item = u16>) -> u16 {
    counts
        .into_iter()
        .max()
        .unwrap_or(0)
        .clamp(MIN_DISPLAY_FULL_SCALE, MAX_VALUE)
}

/// One tactile matrix as an RGBA image, `CELLS_X` wide and `cells_y` high, row 0 (the tip end)
/// on top, coloured on `full_scale` (see [`cell_rgba`]). Cells outside the factory mask are
/// fully transparent.
pub fn tactile_rgba(frame: &TactileFrame, layout: &MatrixLayout, full_scale: u16) -> Vec<u8> {
    let cells = frame.matrix(layout);
    let mut out = Vec::with_capacity(4 * cells.len());
    for (i, &v) in cells.iter().enumerate() {
        let (row, col) = (i / CELLS_X, i % CELLS_X);
        if layout.is_active(row, col) {
            out.extend_from_slice(&cell_rgba(v, full_scale));
        } else {
            out.extend_from_slice(&[0, 0, 0, 0]);
        }
    }
    out
}

/// The raw 12-bit values of one matrix, inactive cells set to 0.
pub fn tactile_counts(frame: &TactileFrame, layout: &MatrixLayout) -> Vec<u16> {
    frame
        .matrix(layout)
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            if layout.is_active(i / CELLS_X, i % CELLS_X) {
                v
            } else {
                0
            }
        })
        .collect()
}

/// A wireframe friction cone: apex at `apex`, opening along the unit `axis` with half-angle
/// `atan(mu)`, `height` long. Returns the rim (closed) followed by the generator lines. A
/// degenerate axis or non-finite input gives no lines.
pub fn friction_cone_strips(
    apex: [f64; 3],
    axis: [f64; 3],
    mu: f64,
    height: f64,
) -> Vec<Vec<[f32; 3]>> {
    let a = Vector3::from(axis);
    let p = Vector3::from(apex);
    let inputs_finite = a.iter().chain(p.iter()).all(|v| v.is_finite());
    if !inputs_finite || !mu.is_finite() || !height.is_finite() || a.norm() < 1e-9 {
        return Vec::new();
    }
    let a = a.normalize();
    // Any vector not parallel to the axis gives a perpendicular basis (u, v).
    let helper = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = a.cross(&helper).normalize();
    let v = a.cross(&u);
    let radius = height * mu.abs();
    let rim_point = |k: usize, n: usize| {
        let phi = std::f64::consts::TAU * k as f64 / n as f64;
        p + a * height + (u * phi.cos() + v * phi.sin()) * radius
    };
    let f32s = |x: Vector3<f64>| [x.x as f32, x.y as f32, x.z as f32];
    let mut strips = vec![
        (0..=CONE_RIM_SEGMENTS)
            .map(|k| f32s(rim_point(k, CONE_RIM_SEGMENTS)))
            .collect::<Vec<_>>(),
    ];
    strips.extend((0..CONE_GENERATORS).map(|k| vec![f32s(p), f32s(rim_point(k, CONE_GENERATORS))]));
    strips
}

/// Flat-shaded triangle soup: three vertices per triangle and each triangle's face normal as
/// their vertex normals (degenerate triangles get a zero normal).
pub fn flat_mesh(triangles: &[[[f32; 3]; 3]]) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    let mut positions = Vec::with_capacity(3 * triangles.len());
    let mut normals = Vec::with_capacity(3 * triangles.len());
    for t in triangles {
        let [a, b, c] = t.map(|v| Vector3::new(v[0], v[1], v[2]));
        let n = (b - a).cross(&(c - a));
        let n = if n.norm() > 0.0 {
            n.normalize()
        } else {
            Vector3::zeros()
        };
        positions.extend_from_slice(t);
        normals.extend_from_slice(&[[n.x, n.y, n.z]; 3]);
    }
    (positions, normals)
}

/// The rotation taking +z onto `axis` (identity for a zero or non-finite axis), as xyzw.
pub fn rotation_z_to(axis: [f64; 3]) -> [f32; 4] {
    let a = Vector3::from(axis);
    let q = if a.iter().all(|v| v.is_finite()) && a.norm() > 1e-12 {
        UnitQuaternion::rotation_between(&Vector3::z(), &a).unwrap_or_else(|| {
            // Anti-parallel: half a turn about x.
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        })
    } else {
        UnitQuaternion::identity()
    };
    let c = q.coords;
    [c.x as f32, c.y as f32, c.z as f32, c.w as f32]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tactile::{CELLS_PER_FRAME, Matrix};

    #[test]
    fn tactile_image_masks_inactive_cells() {
        let frame = TactileFrame {
            timestamp_ms: 0,
            cells: [MAX_VALUE; CELLS_PER_FRAME],
        };
        let layout = Matrix::F1Distal.layout();
        let rgba = tactile_rgba(&frame, &layout, MAX_VALUE);
        assert_eq!(rgba.len(), 4 * 6 * 13);
        // Row 0, column 0 is masked; row 0, column 1 is active and saturated (yellow).
        assert_eq!(rgba[3], 0);
        assert_eq!(&rgba[4..8], &[253, 231, 37, 255]);
        let counts = tactile_counts(&frame, &layout);
        assert_eq!(counts.iter().filter(|&&c| c > 0).count(), 68);
    }

    #[test]
    fn display_scale_follows_the_strongest_cell_within_bounds() {
        let layout = Matrix::F1Distal.layout();
        let mut frame = TactileFrame {
            timestamp_ms: 0,
            cells: [0; CELLS_PER_FRAME],
        };
        // Noise only: the floor keeps the image dark.
        assert_eq!(
            display_full_scale(tactile_counts(&frame, &layout)),
            MIN_DISPLAY_FULL_SCALE
        );
        // 10 / 100 -> t = 0.4 of the first viridis segment: 68 - 0.4 * 9, 1 + 0.4 * 81, 84 + 0.4 * 55.
        assert_eq!(cell_rgba(10, MIN_DISPLAY_FULL_SCALE), [64, 33, 106, 255]);
        // A light grasp: its peak cell is drawn yellow, half of it mid-map (t = 0.5 -> teal).
        // Row 0, column 1 is active (see above).
        frame.matrix_mut(&layout)[1] = 240;
        let full = display_full_scale(tactile_counts(&frame, &layout));
        assert_eq!(full, 240);
        assert_eq!(cell_rgba(240, full), [253, 231, 37, 255]);
        assert_eq!(cell_rgba(120, full), [33, 145, 140, 255]);
        // Above the scale saturates; the scale never exceeds the 12-bit range.
        assert_eq!(cell_rgba(4095, 240), [253, 231, 37, 255]);
        frame.matrix_mut(&layout)[1] = u16::MAX;
        assert_eq!(
            display_full_scale(tactile_counts(&frame, &layout)),
            MAX_VALUE
        );
    }

    #[test]
    fn cone_opens_with_atan_mu() {
        let strips = friction_cone_strips([0.0; 3], [0.0, 0.0, 2.0], 0.4, 1.0);
        assert_eq!(strips.len(), 1 + CONE_GENERATORS);
        for p in &strips[0] {
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            assert!((r - 0.4).abs() < 1e-6 && (p[2] - 1.0).abs() < 1e-6);
        }
        assert!(friction_cone_strips([0.0; 3], [0.0; 3], 0.4, 1.0).is_empty());
        assert!(friction_cone_strips([f64::NAN; 3], [0.0, 0.0, 1.0], 0.4, 1.0).is_empty());
    }

    #[test]
    fn z_turns_onto_the_axis() {
        for axis in [[1.0, 0.0, 0.0], [0.0, 0.0, -3.0], [0.3, -0.2, 0.5]] {
            let [x, y, z, w] = rotation_z_to(axis).map(f64::from);
            let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
            let got = q * Vector3::z();
            assert!((got - Vector3::from(axis).normalize()).norm() < 1e-6);
        }
    }
}
