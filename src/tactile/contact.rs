//! Contact extraction: one pure function from a tactile frame to the pad's contact.
//!
//! The simulator and the hardware backend both call [`extract_contact`] on their frames; the
//! controller's `cgx` always comes from here.

use super::frame::TactileFrame;
use super::layout::{CELLS_X, MatrixLayout, TEXEL_MM};

/// How raw cell values are turned into a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactExtraction {
    /// Cells at or below this value are ignored (noise floor), counts.
    pub threshold: u16,
    /// Calibration: newtons of normal force per count summed over the contact cells.
    pub newtons_per_count: f64,
    /// Fewest cells above threshold that count as a contact.
    pub min_cells: usize,
}

impl Default for ContactExtraction {
    fn default() -> Self {
        ContactExtraction {
            threshold: 10,
            newtons_per_count: 0.001,
            min_cells: 1,
        }
    }
}

/// What one pad senses.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PadContact {
    /// At least `min_cells` cells above threshold.
    pub in_contact: bool,
    /// Barycenter along the pad, mm (see the layout's coordinate convention).
    pub cgx_mm: f64,
    /// Barycenter across the pad, mm, 0 at the centre line.
    pub cgy_mm: f64,
    /// Normal force, N.
    pub force_n: f64,
    /// Contact area, mm^2 (cells above threshold times the texel area).
    pub area_mm2: f64,
    /// Number of cells above threshold.
    pub cells: usize,
}

/// Barycenter, force and area of the contact on matrix `m` of `frame`.
///
/// Only cells active under the factory mask and above the threshold count. The barycenter is
/// weighted by the value above threshold, so a single saturated cell or a uniform patch both
/// land on their geometric centre. Without a contact, `in_contact` is false and the position
/// fields are 0.
pub fn extract_contact(
    frame: &TactileFrame,
    m: &MatrixLayout,
    p: &ContactExtraction,
) -> PadContact {
    let cells = frame.matrix(m);
    let (mut w_sum, mut wx, mut wy, mut counts, mut n) = (0.0f64, 0.0, 0.0, 0.0, 0usize);
    for row in 0..m.cells_y {
        for col in 0..CELLS_X {
            let v = cells[row * CELLS_X + col];
            if v <= p.threshold || !m.is_active(row, col) {
                continue;
            }
            let w = f64::from(v - p.threshold);
            w_sum += w;
            wx += w * m.row_cgx_mm(row as f64);
            wy += w * MatrixLayout::col_cgy_mm(col as f64);
            counts += f64::from(v);
            n += 1;
        }
    }
    if n < p.min_cells.max(1) || w_sum <= 0.0 {
        return PadContact {
            cells: n,
            ..PadContact::default()
        };
    }
    PadContact {
        in_contact: true,
        cgx_mm: wx / w_sum,
        cgy_mm: wy / w_sum,
        force_n: counts * p.newtons_per_count,
        area_mm2: n as f64 * TEXEL_MM * TEXEL_MM,
        cells: n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tactile::Matrix;

    fn distal() -> MatrixLayout {
        Matrix::F1Distal.layout()
    }

    #[test]
    fn empty_frame_has_no_contact() {
        let c = extract_contact(
            &TactileFrame::default(),
            &distal(),
            &ContactExtraction::default(),
        );
        assert!(!c.in_contact);
        assert_eq!(c.force_n, 0.0);
    }

    #[test]
    fn symmetric_patch_lands_on_its_centre() {
        // Rows 6..=8, columns 2..=3, equal values: centre row 7 -> cgx = (13 - 7 - 0.5) * 3.4
        // = 18.7 mm; centre between columns 2 and 3 -> cgy = 0.
        let m = distal();
        let mut f = TactileFrame::default();
        for row in 6..=8 {
            for col in 2..=3 {
                f.matrix_mut(&m)[row * CELLS_X + col] = 1000;
            }
        }
        let p = ContactExtraction {
            threshold: 10,
            newtons_per_count: 0.002,
            min_cells: 1,
        };
        let c = extract_contact(&f, &m, &p);
        assert!(c.in_contact);
        assert!((c.cgx_mm - 18.7).abs() < 1e-9, "{}", c.cgx_mm);
        assert!(c.cgy_mm.abs() < 1e-9);
        assert!((c.force_n - 6.0 * 1000.0 * 0.002).abs() < 1e-9);
        assert!((c.area_mm2 - 6.0 * 11.56).abs() < 1e-9);
    }

    #[test]
    fn masked_cells_are_ignored() {
        let m = distal();
        let mut f = TactileFrame::default();
        f.matrix_mut(&m)[0] = 4000; // row 0, col 0: masked on a distal pad
        let c = extract_contact(&f, &m, &ContactExtraction::default());
        assert!(!c.in_contact);
    }
}
