//! The SDH2 tactile matrix layout (fact sheet 3.5): six matrices, 486 cells per frame.
//!
//! Each matrix is a [`Matrix`]; the DSACON32m numbers them 2 * sdh_finger + part (part 0
//! proximal, 1 distal). Proximal pads are 6 x 14 cells, distal pads 6 x 13 with the factory
//! mask (rows 0-4 only columns 1-4 active), texel pitch 3.4 mm, 12-bit values. Row 0 lies at the tip end of each pad; cell index inside
//! a matrix is `row * 6 + col`.
//!
//! Pad coordinates used throughout the crate: `cgx` runs along the pad from its palm-side
//! edge toward the tip (for the distal pad this is exactly the paper's `cgx`, measured from
//! x3 = 17.5 mm), and `cgy` runs across the pad, 0 at the centre line, positive toward
//! column 5. Row r's centre lies at `cgx = (cells_y - r - 0.5) * 3.4` and column c's centre at
//! `cgy = (c + 0.5) * 3.4 - 10.2`.

use super::matrix::Matrix;
use crate::hand::PadPart;

/// Number of matrices in an SDH2 frame.
pub const MATRIX_COUNT: usize = 6;
/// Columns of every matrix (across the finger).
pub const CELLS_X: usize = 6;
/// Rows of a proximal matrix.
pub const PROXIMAL_CELLS_Y: usize = 14;
/// Rows of a distal matrix.
pub const DISTAL_CELLS_Y: usize = 13;
/// Texel pitch, mm.
pub const TEXEL_MM: f64 = 3.4;
/// Largest 12-bit cell value.
pub const MAX_VALUE: u16 = 4095;
/// Cells in one full frame (3 fingers x (84 + 78)).
pub const CELLS_PER_FRAME: usize = 3 * CELLS_X * (PROXIMAL_CELLS_Y + DISTAL_CELLS_Y);

/// Geometry of one matrix inside a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MatrixLayout {
    /// Which matrix.
    pub matrix: Matrix,
    /// Proximal or distal pad.
    pub part: PadPart,
    /// Rows (along the pad).
    pub cells_y: usize,
    /// Offset of the matrix's first cell in the frame.
    pub offset: usize,
}

impl MatrixLayout {
    /// Layout of `matrix` ([`Matrix::layout`] is the public way to it).
    pub(super) const fn of(matrix: Matrix) -> MatrixLayout {
        let part = matrix.part();
        let cells_y = match part {
            PadPart::Proximal => PROXIMAL_CELLS_Y,
            PadPart::Distal => DISTAL_CELLS_Y,
        };
        let offset = matrix.sdh_finger() * CELLS_X * (PROXIMAL_CELLS_Y + DISTAL_CELLS_Y)
            + match part {
                PadPart::Proximal => 0,
                PadPart::Distal => CELLS_X * PROXIMAL_CELLS_Y,
            };
        MatrixLayout {
            matrix,
            part,
            cells_y,
            offset,
        }
    }

    /// All six matrices in frame order.
    pub fn all() -> [MatrixLayout; MATRIX_COUNT] {
        Matrix::ALL.map(Matrix::layout)
    }

    /// Cells in this matrix.
    pub const fn cells(&self) -> usize {
        CELLS_X * self.cells_y
    }

    /// Whether cell (row, col) is active under the factory static mask.
    pub const fn is_active(&self, row: usize, col: usize) -> bool {
        if row >= self.cells_y || col >= CELLS_X {
            return false;
        }
        match self.part {
            PadPart::Proximal => true,
            PadPart::Distal => row >= 5 || (col >= 1 && col <= 4),
        }
    }

    /// Active cells under the factory mask (84 proximal, 68 distal).
    pub fn active_cells(&self) -> usize {
        (0..self.cells_y)
            .flat_map(|r| (0..CELLS_X).map(move |c| (r, c)))
            .filter(|&(r, c)| self.is_active(r, c))
            .count()
    }

    /// Pad coordinate `cgx` (mm along the pad, from the palm-side edge) of a row's centre.
    pub fn row_cgx_mm(&self, row: f64) -> f64 {
        (self.cells_y as f64 - row - 0.5) * TEXEL_MM
    }

    /// Row coordinate (fractional) of a pad coordinate `cgx`; inverse of [`Self::row_cgx_mm`].
    pub fn cgx_row(&self, cgx_mm: f64) -> f64 {
        self.cells_y as f64 - 0.5 - cgx_mm / TEXEL_MM
    }

    /// Pad coordinate `cgy` (mm across the pad, 0 at the centre line) of a column's centre.
    pub fn col_cgy_mm(col: f64) -> f64 {
        (col + 0.5) * TEXEL_MM - 0.5 * CELLS_X as f64 * TEXEL_MM
    }

    /// Column coordinate (fractional) of a pad coordinate `cgy`.
    pub fn cgy_col(cgy_mm: f64) -> f64 {
        (cgy_mm + 0.5 * CELLS_X as f64 * TEXEL_MM) / TEXEL_MM - 0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_has_486_cells_and_456_active() {
        assert_eq!(CELLS_PER_FRAME, 486);
        let active: usize = MatrixLayout::all().iter().map(|m| m.active_cells()).sum();
        assert_eq!(active, 456);
        assert_eq!(Matrix::F1Distal.layout().active_cells(), 68);
    }

    #[test]
    fn matrices_are_contiguous_in_frame_order() {
        let all = MatrixLayout::all();
        let mut next = 0;
        for m in all {
            assert_eq!(m.offset, next);
            next += m.cells();
        }
        assert_eq!(next, CELLS_PER_FRAME);
    }

    #[test]
    fn row_zero_is_at_the_tip_end() {
        let d = Matrix::F1Distal.layout();
        assert!((d.row_cgx_mm(12.0) - 1.7).abs() < 1e-12);
        assert!((d.row_cgx_mm(0.0) - 42.5).abs() < 1e-12);
        assert!((d.cgx_row(d.row_cgx_mm(3.25)) - 3.25).abs() < 1e-12);
        assert!((MatrixLayout::col_cgy_mm(0.0) + 8.5).abs() < 1e-12);
        assert!((MatrixLayout::col_cgy_mm(5.0) - 8.5).abs() < 1e-12);
    }
}
