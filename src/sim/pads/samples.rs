//! Where the pad's layer is sampled: on the DSACON32m cells of a fingertip matrix, `n x n`
//! points per cell (each the centre of an equal share of the cell's area), and on
//! [`BORDER_ROWS`] rows beyond the sensing area at either end and on the masked cells, where
//! the rubber goes on but no cell reads it (an object pressing there meets the pad, as on the
//! real fingertip, and is not seen). A sample's pressure times its area is its force; a
//! cell's image value is the sum of its samples' forces: the pressure integrated over the
//! cell, so the force the sensing area applies is the force its image reads.

use crate::hand::PadPart;
use crate::kinematics::{self, CGX_MAX_MM, FLAT_START_X3, FLAT_Y3};
use crate::sim::geometry::{PROXIMAL_PAD_START_Z_MM, PROXIMAL_PAD_X_MM};
use crate::tactile::{CELLS_X, MatrixLayout, TEXEL_MM};

/// Point of the pad surface at pad coordinates and the surface's outward unit normal there
/// (+x on the proximal pad and the fingertip's flat, radial on its arc); link frame. On the
/// fingertip it is the paper's surface ([`kinematics::surface_point`]: the link's x is the
/// paper's y3, its z the x3), with the flat extended below cgx 0 for the rubber's border
/// rows. `None` past the fingertip's tip.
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
        PadPart::Distal if cgx_mm < 0.0 => {
            Some(([FLAT_Y3, cgy_mm, FLAT_START_X3 + cgx_mm], flat_normal))
        }
        PadPart::Distal if cgx_mm <= CGX_MAX_MM => {
            let s = kinematics::surface_point(cgx_mm).ok()?;
            Some((
                [s.point.y, cgy_mm, s.point.x],
                [s.normal.y, 0.0, s.normal.x],
            ))
        }
        PadPart::Distal => None,
    }
}

/// Rows of rubber beyond the first and last sensing rows.
pub(crate) const BORDER_ROWS: isize = 2;

/// One sample of a pad's layer, in its link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PadSample {
    /// Point of the rest surface, mm.
    pub link_mm: [f64; 3],
    /// Outward unit normal of the rest surface.
    pub normal_link: [f64; 3],
    /// Area of rubber the sample stands for, mm^2.
    pub area_mm2: f64,
    /// The frame index of the cell that reads it (`None` off the sensing area or on a masked
    /// cell).
    pub cell: Option<usize>,
}

/// The samples of matrix `m`, `per_cell` x `per_cell` to a cell.
pub(crate) fn pad_samples(m: &MatrixLayout, per_cell: usize) -> Vec<PadSample> {
    let n = per_cell.max(1);
    let step = TEXEL_MM / n as f64;
    let rows = m.cells_y as isize;
    let mut out = Vec::new();
    for row in -BORDER_ROWS..rows + BORDER_ROWS {
        // Row `row` spans cgx from (rows - row - 1) T to (rows - row) T.
        let cgx0 = (rows - row - 1) as f64 * TEXEL_MM;
        for col in 0..CELLS_X {
            let cgy0 = col as f64 * TEXEL_MM - 0.5 * CELLS_X as f64 * TEXEL_MM;
            let cell = (row >= 0 && row < rows && m.is_active(row as usize, col))
                .then(|| m.offset + row as usize * CELLS_X + col);
            for i in 0..n {
                for j in 0..n {
                    let cgx = cgx0 + (i as f64 + 0.5) * step;
                    let cgy = cgy0 + (j as f64 + 0.5) * step;
                    let Some((link_mm, normal_link)) = surface_link_mm(m.part, cgx, cgy) else {
                        continue;
                    };
                    out.push(PadSample {
                        link_mm,
                        normal_link,
                        area_mm2: step * step,
                        cell,
                    });
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::patch::pad_coordinates;
    use crate::tactile::Matrix;

    #[test]
    fn samples_tile_each_active_cell_with_its_area_and_centroid() {
        let m = Matrix::ThumbDistal.layout();
        for n in [1, 2, 3] {
            let s = pad_samples(&m, n);
            for row in 0..m.cells_y {
                for col in 0..CELLS_X {
                    let cell = m.offset + row * CELLS_X + col;
                    let mine: Vec<_> = s.iter().filter(|p| p.cell == Some(cell)).collect();
                    if !m.is_active(row, col) {
                        assert!(mine.is_empty());
                        continue;
                    }
                    assert_eq!(mine.len(), n * n, "cell {row},{col}");
                    let area: f64 = mine.iter().map(|p| p.area_mm2).sum();
                    assert!((area - TEXEL_MM * TEXEL_MM).abs() < 1e-9);
                    // The samples' centroid in pad coordinates is the cell's centre.
                    let (mut x, mut y) = (0.0, 0.0);
                    for p in &mine {
                        let c = pad_coordinates(m.part, p.link_mm);
                        assert!(c.surface_distance_mm.abs() < 1e-9);
                        x += c.cgx_mm / (n * n) as f64;
                        y += c.cgy_mm / (n * n) as f64;
                    }
                    assert!((x - m.row_cgx_mm(row as f64)).abs() < 1e-9, "{x}");
                    assert!(
                        (y - MatrixLayout::col_cgy_mm(col as f64)).abs() < 1e-9,
                        "{y}"
                    );
                }
            }
            // The border rows are rubber no cell reads; every read sample is this matrix's.
            assert!(s.iter().filter(|p| p.cell.is_none()).count() >= 2 * CELLS_X * n * n);
            assert!(
                s.iter()
                    .filter_map(|p| p.cell)
                    .all(|c| c >= m.offset && c < m.offset + m.cells())
            );
        }
    }
}
