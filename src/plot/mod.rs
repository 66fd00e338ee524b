//! The paper's figures of a run as SVG files: Qc and the four joints against the step.

mod figures;

pub use figures::{JOINTS_FILE, PlotError, QC_FILE, write_figures};
