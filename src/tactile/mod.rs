//! Tactile frames in the DSACON32m layout and contact extraction, shared by sim and hardware.

mod contact;
mod frame;
mod imperfections;
mod layout;
mod matrix;

pub use contact::{ContactExtraction, PadContact, extract_contact};
pub use frame::{TactileFrame, TactileFrameError};
pub use imperfections::{ImperfectSensor, Imperfection, ImperfectionError, ImperfectionOptions};
pub use layout::{
    CELLS_PER_FRAME, CELLS_X, DISTAL_CELLS_Y, MATRIX_COUNT, MAX_VALUE, MatrixLayout,
    PROXIMAL_CELLS_Y, TEXEL_MM,
};
pub use matrix::Matrix;
