//! A campaign's two-parameter figure: the success rate over two varied parameters as a heat
//! map (`[report] grid = ["a", "b"]`), each parameter binned as in the one-parameter
//! figures, the met/total count written in every cell.

use super::campaign::binning;
use super::figures::PlotError;
use crate::campaign::{RunRow, RunStatus};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

const SIZE_PX: (u32, u32) = (900, 700);
const MET: RGBColor = RGBColor(40, 150, 60);
const UNMET: RGBColor = RGBColor(200, 50, 40);

/// File name of the heat map over `x` and `y`: `success_grid_<x>__<y>.svg`, with every
/// character other than a-z, 0-9, `.` and `_` written as `_`.
pub fn grid_file(x: &str, y: &str) -> String {
    let clean = |p: &str| -> String {
        p.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '.' || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect::<String>()
            .trim_end_matches('_')
            .to_owned()
    };
    format!("success_grid_{}__{}.svg", clean(x), clean(y))
}

/// The heat map's cells: labels of the x and y bins and, per (x, y) bin, (met, runs).
#[derive(Debug, Clone, PartialEq)]
pub struct GridCounts {
    /// Labels of the x bins, left to right.
    pub x_labels: Vec<String>,
    /// Labels of the y bins, bottom to top.
    pub y_labels: Vec<String>,
    /// `counts[ix][iy]` = (runs that met the expected outcome, runs) of that cell.
    pub counts: Vec<Vec<(u64, u64)>>,
}

/// Count the carried-out rows of `rows` per bin of varied columns `x` and `y`.
pub fn grid_counts(rows: &[RunRow], x: usize, y: usize) -> GridCounts {
    let ok: Vec<&RunRow> = rows.iter().filter(|r| r.status == RunStatus::Ok).collect();
    let column = |j: usize| -> Vec<String> {
        ok.iter()
            .map(|r| r.values.get(j).cloned().unwrap_or_default())
            .collect()
    };
    let (x_labels, xi) = binning(&column(x));
    let (y_labels, yi) = binning(&column(y));
    let mut counts = vec![vec![(0u64, 0u64); y_labels.len()]; x_labels.len()];
    for ((r, a), b) in ok.iter().zip(xi).zip(yi) {
        let c = &mut counts[a][b];
        c.1 += 1;
        if r.met() {
            c.0 += 1;
        }
    }
    GridCounts {
        x_labels,
        y_labels,
        counts,
    }
}

fn mix(rate: f64) -> RGBColor {
    let t = rate.clamp(0.0, 1.0);
    let m = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
    RGBColor(m(UNMET.0, MET.0), m(UNMET.1, MET.1), m(UNMET.2, MET.2))
}

/// Draw the heat map of `g` as SVG text.
pub fn render_grid(
    path: &Path,
    caption: &str,
    x_desc: &str,
    y_desc: &str,
    g: &GridCounts,
) -> Result<String, PlotError> {
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    // Segments 0..=hi: one per bin (the segmented axis has one more than its range's end).
    let hx = (g.x_labels.len() as u32).saturating_sub(1).max(1);
    let hy = (g.y_labels.len() as u32).saturating_sub(1).max(1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE_PX).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d((0u32..hx).into_segmented(), (0u32..hy).into_segmented())
            .map_err(|e| draw_err(&e))?;
        let label = |labels: &[String], v: &SegmentValue<u32>| match v {
            SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
                labels.get(*i as usize).cloned().unwrap_or_default()
            }
            SegmentValue::Last => String::new(),
        };
        let xl = |v: &SegmentValue<u32>| label(&g.x_labels, v);
        let yl = |v: &SegmentValue<u32>| label(&g.y_labels, v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(g.x_labels.len().max(1))
            .y_labels(g.y_labels.len().max(1))
            .x_label_formatter(&xl)
            .y_label_formatter(&yl)
            .x_desc(x_desc)
            .y_desc(y_desc)
            .draw()
            .map_err(|e| draw_err(&e))?;
        for (i, col) in g.counts.iter().enumerate() {
            for (j, &(k, n)) in col.iter().enumerate() {
                let (i, j) = (i as u32, j as u32);
                let corners = [
                    (SegmentValue::Exact(i), SegmentValue::Exact(j)),
                    (SegmentValue::Exact(i + 1), SegmentValue::Exact(j + 1)),
                ];
                let fill = if n == 0 {
                    WHITE
                } else {
                    mix(k as f64 / n as f64)
                };
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        corners.clone(),
                        fill.mix(0.85).filled(),
                    )))
                    .map_err(|e| draw_err(&e))?;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        corners,
                        WHITE.stroke_width(1),
                    )))
                    .map_err(|e| draw_err(&e))?;
                if n > 0 {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!("{k}/{n}"),
                            (SegmentValue::CenterOf(i), SegmentValue::CenterOf(j)),
                            ("sans-serif", 13)
                                .into_font()
                                .color(&BLACK)
                                .pos(Pos::new(HPos::Center, VPos::Center)),
                        )))
                        .map_err(|e| draw_err(&e))?;
                }
            }
        }
        root.present().map_err(|e| draw_err(&e))?;
    }
    Ok(svg)
}

/// Write the heat map of `rows` over varied columns `x` and `y` (named `x_path`, `y_path`)
/// into `dir`; returns the file.
pub fn write_grid_figure(
    rows: &[RunRow],
    (x, x_path): (usize, &str),
    (y, y_path): (usize, &str),
    dir: &Path,
    title: &str,
) -> Result<PathBuf, PlotError> {
    let g = grid_counts(rows, x, y);
    let file = dir.join(grid_file(x_path, y_path));
    let svg = render_grid(
        &file,
        &format!("{title}: expected outcome met (met/runs per cell; green 100 %, red 0 %)"),
        x_path,
        y_path,
        &g,
    )?;
    std::fs::write(&file, svg).map_err(|source| PlotError::Write {
        path: file.clone(),
        source,
    })?;
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::RunResult;

    fn row(run: u64, a: &str, b: &str, met: bool) -> RunRow {
        RunRow {
            run,
            seed: run,
            values: vec![a.to_owned(), b.to_owned()],
            status: RunStatus::Ok,
            result: Some(RunResult {
                stop_reason: "converged".to_owned(),
                object_dropped: false,
                expected_met: met,
                steps: 1,
                qc: None,
                quality: Default::default(),
                sim_time_s: 1.0,
                unmet: Vec::new(),
                first_event: None,
            }),
            wall_s: 0.0,
            failure: String::new(),
        }
    }

    #[test]
    fn cells_count_met_and_total_runs_per_bin_pair() {
        let rows = vec![
            row(0, "0.2", "0", false),
            row(1, "0.2", "6", false),
            row(2, "0.9", "0", true),
            row(3, "0.9", "0", true),
            row(4, "0.9", "6", false),
            row(5, "0.2", "0", true),
        ];
        let g = grid_counts(&rows, 0, 1);
        assert_eq!(g.x_labels, ["0.2", "0.9"]);
        assert_eq!(g.y_labels, ["0", "6"]);
        assert_eq!(g.counts, vec![vec![(1, 2), (0, 1)], vec![(2, 2), (0, 1)]]);
        let svg = render_grid(Path::new("g.svg"), "t", "a", "b", &g).unwrap_or_default();
        assert!(svg.contains("2/2") && svg.contains("0/1") && svg.contains("1/2"));
    }
}
