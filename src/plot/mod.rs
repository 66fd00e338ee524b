//! Figures as SVG files: a run's Qc and joints against the step (the paper's figures), and
//! a campaign's success rates, Qc drops and stop reasons.

mod campaign;
mod figures;

pub use campaign::{success_file, write_campaign_figures};

pub use figures::{DISTANCE_FILE, JOINTS_FILE, PlotError, QC_FILE, write_figures};
