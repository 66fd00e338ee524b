//! Figures as SVG files: a run's Qc and joints against the step (the paper's figures), and
//! a campaign's success rates (against one parameter, and as a heat map over two), Qc drops
//! and stop reasons.

mod campaign;
mod figures;
mod grid;

pub use campaign::{success_file, write_campaign_figures};
pub use grid::{GridCounts, grid_counts, grid_file, render_grid, write_grid_figure};

pub use figures::{DISTANCE_FILE, JOINTS_FILE, PlotError, QC_FILE, write_figures};
