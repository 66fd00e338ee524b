//! Where the pad's layer is sampled: on the DSACON32m cells of a fingertip matrix, `n x n`
//! points per cell (each the centre of an equal share of the cell's area). The layer is the
//! sensing area: every sample is read by its cell (the masked cells of the distal matrix
//! carry no rubber), so a sample's pressure times its area is its force, a cell's image value
//! is the sum of its samples' forces (the pressure integrated over the cell), and the force
//! the pad applies is the force its image reads.

use super::super::skin::surface_link_mm;
use crate::tactile::{CELLS_X, MatrixLayout, TEXEL_MM};

/// One sample of a pad's layer, in its link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PadSample {
    /// Point of the rest surface, mm.
    pub link_mm: [f64; 3],
    /// Outward unit normal of the rest surface.
    pub normal_link: [f64; 3],
    /// Area of rubber the sample stands for, mm^2.
    pub area_mm2: f64,
    /// The frame index of the cell that reads it.
    pub cell: usize,
}

/// The samples of matrix `m`, `per_cell` x `per_cell` to a cell.
pub(crate) fn pad_samples(m: &MatrixLayout, per_cell: usize) -> Vec<PadSample> {
    let n = per_cell.max(1);
    let step = TEXEL_MM / n as f64;
    let rows = m.cells_y;
    let mut out = Vec::new();
    for row in 0..rows {
        // Row `row` spans cgx from (rows - row - 1) T to (rows - row) T.
        let cgx0 = (rows - row - 1) as f64 * TEXEL_MM;
        for col in 0..CELLS_X {
            let cgy0 = col as f64 * TEXEL_MM - 0.5 * CELLS_X as f64 * TEXEL_MM;
            if !m.is_active(row, col) {
                continue;
            }
            let cell = m.offset + row * CELLS_X + col;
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

    #[test]
    fn samples_tile_each_active_cell_with_its_area_and_centroid() {
        let m = MatrixLayout::of(3).unwrap_or_else(|| unreachable!());
        for n in [1, 2, 3] {
            let s = pad_samples(&m, n);
            for row in 0..m.cells_y {
                for col in 0..CELLS_X {
                    let cell = m.offset + row * CELLS_X + col;
                    let mine: Vec<_> = s.iter().filter(|p| p.cell == cell).collect();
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
            // Every sample is on an active cell of this matrix.
            let active = (0..m.cells_y)
                .flat_map(|r| (0..CELLS_X).map(move |c| (r, c)))
                .filter(|&(r, c)| m.is_active(r, c))
                .count();
            assert_eq!(s.len(), active * n * n);
            assert!(
                s.iter()
                    .all(|p| p.cell >= m.offset && p.cell < m.offset + m.cells())
            );
        }
    }
}
