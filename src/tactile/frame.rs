//! One full tactile frame: 486 12-bit cells of the six matrices, with the controller's clock.

use super::layout::{CELLS_PER_FRAME, CELLS_X, MAX_VALUE, MatrixLayout};
use thiserror::Error;

/// A full DSACON32m frame in frame order (matrices 0..6, each row-major `row * 6 + col`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TactileFrame {
    /// The tactile controller's clock, ms.
    pub timestamp_ms: u32,
    /// Cell values, 0..=4095.
    pub cells: [u16; CELLS_PER_FRAME],
}

/// A frame that breaks the layout's rules.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum TactileFrameError {
    /// A cell value above 4095.
    #[error("cell {cell} holds {value}, above the 12-bit maximum 4095")]
    ValueOutOfRange {
        /// Cell index in the frame.
        cell: usize,
        /// The value found.
        value: u16,
    },
    /// Wrong number of cells.
    #[error("a frame has {expected} cells, got {got}")]
    WrongCellCount {
        /// 486.
        expected: usize,
        /// What was given.
        got: usize,
    },
}

impl Default for TactileFrame {
    fn default() -> Self {
        TactileFrame {
            timestamp_ms: 0,
            cells: [0; CELLS_PER_FRAME],
        }
    }
}

impl TactileFrame {
    /// A frame from a cell slice, checking the count and the 12-bit range.
    pub fn from_cells(timestamp_ms: u32, cells: &[u16]) -> Result<Self, TactileFrameError> {
        if cells.len() != CELLS_PER_FRAME {
            return Err(TactileFrameError::WrongCellCount {
                expected: CELLS_PER_FRAME,
                got: cells.len(),
            });
        }
        if let Some((cell, &value)) = cells.iter().enumerate().find(|(_, v)| **v > MAX_VALUE) {
            return Err(TactileFrameError::ValueOutOfRange { cell, value });
        }
        let mut out = TactileFrame {
            timestamp_ms,
            cells: [0; CELLS_PER_FRAME],
        };
        out.cells.copy_from_slice(cells);
        Ok(out)
    }

    /// The cells of one matrix, row-major.
    pub fn matrix(&self, m: &MatrixLayout) -> &[u16] {
        &self.cells[m.offset..m.offset + m.cells()]
    }

    /// Mutable cells of one matrix, row-major.
    pub fn matrix_mut(&mut self, m: &MatrixLayout) -> &mut [u16] {
        &mut self.cells[m.offset..m.offset + m.cells()]
    }

    /// One texel; `None` outside the matrix.
    pub fn texel(&self, m: &MatrixLayout, row: usize, col: usize) -> Option<u16> {
        (row < m.cells_y && col < CELLS_X).then(|| self.cells[m.offset + row * CELLS_X + col])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tactile::Matrix;

    #[test]
    fn rejects_wrong_length_and_13_bit_values() {
        assert!(matches!(
            TactileFrame::from_cells(0, &[0; 10]),
            Err(TactileFrameError::WrongCellCount { got: 10, .. })
        ));
        let mut cells = vec![0u16; CELLS_PER_FRAME];
        cells[7] = 4096;
        assert!(matches!(
            TactileFrame::from_cells(0, &cells),
            Err(TactileFrameError::ValueOutOfRange {
                cell: 7,
                value: 4096
            })
        ));
    }

    #[test]
    fn texel_addresses_row_major_inside_each_matrix() {
        let mut f = TactileFrame::default();
        let m = Matrix::F2Distal.layout();
        f.matrix_mut(&m)[2 * CELLS_X + 3] = 99;
        assert_eq!(f.texel(&m, 2, 3), Some(99));
        assert_eq!(f.cells[m.offset + 15], 99);
        assert_eq!(f.texel(&m, 13, 0), None);
    }
}
