//! The six tactile matrices of an SDH2 as a type: which finger, which pad.
//!
//! The DSACON32m numbers its matrices `2 * sdh_finger + part` (part 0 proximal, 1 distal; the
//! thumb is SDH finger 1). That number appears only where the wire or a file needs it
//! ([`Matrix::index`], [`Matrix::from_index`]); inside the crate a matrix is a [`Matrix`].

use std::fmt;

use super::layout::{MATRIX_COUNT, MatrixLayout};
use crate::hand::{Finger, PadPart};

/// One of the six tactile matrices, in the frame's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Matrix {
    /// f1's proximal pad (DSACON32m matrix 0).
    F1Proximal,
    /// f1's fingertip pad (matrix 1).
    F1Distal,
    /// The thumb's proximal pad (matrix 2).
    ThumbProximal,
    /// The thumb's fingertip pad (matrix 3).
    ThumbDistal,
    /// f2's proximal pad (matrix 4).
    F2Proximal,
    /// f2's fingertip pad (matrix 5).
    F2Distal,
}

impl Matrix {
    /// All six, in frame order (index 0..6).
    pub const ALL: [Matrix; MATRIX_COUNT] = [
        Matrix::F1Proximal,
        Matrix::F1Distal,
        Matrix::ThumbProximal,
        Matrix::ThumbDistal,
        Matrix::F2Proximal,
        Matrix::F2Distal,
    ];

    /// The matrix on one of a paper finger's pads.
    pub const fn of(finger: Finger, part: PadPart) -> Matrix {
        match (finger, part) {
            (Finger::F1, PadPart::Proximal) => Matrix::F1Proximal,
            (Finger::F1, PadPart::Distal) => Matrix::F1Distal,
            (Finger::F2, PadPart::Proximal) => Matrix::F2Proximal,
            (Finger::F2, PadPart::Distal) => Matrix::F2Distal,
        }
    }

    /// The paper finger carrying this matrix; `None` for the thumb's two.
    pub const fn finger(self) -> Option<Finger> {
        match self {
            Matrix::F1Proximal | Matrix::F1Distal => Some(Finger::F1),
            Matrix::ThumbProximal | Matrix::ThumbDistal => None,
            Matrix::F2Proximal | Matrix::F2Distal => Some(Finger::F2),
        }
    }

    /// Proximal or distal pad.
    pub const fn part(self) -> PadPart {
        match self {
            Matrix::F1Proximal | Matrix::ThumbProximal | Matrix::F2Proximal => PadPart::Proximal,
            Matrix::F1Distal | Matrix::ThumbDistal | Matrix::F2Distal => PadPart::Distal,
        }
    }

    /// SDH finger number (0 = f1, 1 = thumb, 2 = f2).
    pub const fn sdh_finger(self) -> usize {
        self.index() / 2
    }

    /// The DSACON32m matrix number, `2 * sdh_finger + part` (0..6): for the wire and for
    /// files.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The matrix with DSACON32m number `index`; `None` outside 0..6.
    pub const fn from_index(index: usize) -> Option<Matrix> {
        if index < Matrix::ALL.len() {
            Some(Matrix::ALL[index])
        } else {
            None
        }
    }

    /// Where this matrix's cells lie in a frame, and its shape.
    pub const fn layout(self) -> MatrixLayout {
        MatrixLayout::of(self)
    }
}

impl fmt::Display for Matrix {
    /// The DSACON32m number, as the sensor and the files write it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.index())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_follow_the_fact_sheet() {
        assert_eq!(Matrix::of(Finger::F1, PadPart::Proximal).index(), 0);
        assert_eq!(Matrix::of(Finger::F1, PadPart::Distal).index(), 1);
        assert_eq!(Matrix::of(Finger::F2, PadPart::Proximal).index(), 4);
        assert_eq!(Matrix::of(Finger::F2, PadPart::Distal).index(), 5);
        assert_eq!(Matrix::ThumbDistal.sdh_finger(), 1);
        for (i, m) in Matrix::ALL.into_iter().enumerate() {
            assert_eq!(m.index(), i);
            assert_eq!(Matrix::from_index(i), Some(m));
            assert_eq!(m.index(), 2 * m.sdh_finger() + m.part() as usize);
            assert_eq!(m.layout().matrix, m);
        }
        assert_eq!(Matrix::from_index(6), None);
    }

    #[test]
    fn finger_and_part_invert_of() {
        for f in Finger::BOTH {
            for p in [PadPart::Proximal, PadPart::Distal] {
                let m = Matrix::of(f, p);
                assert_eq!((m.finger(), m.part()), (Some(f), p));
            }
        }
        assert_eq!(Matrix::ThumbProximal.finger(), None);
    }
}
