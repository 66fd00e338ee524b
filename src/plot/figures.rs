//! `qc.svg` (Fig. 8/10/15), `joints.svg` (Fig. 9/14/16) and `distance.svg` (sensed and
//! commanded contact distance) from a run's accepted steps.

use crate::controller::StepRecord;
use plotters::prelude::*;
use std::ops::Range;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// File name of the quality-index figure.
pub const QC_FILE: &str = "qc.svg";
/// File name of the joint figure.
pub const JOINTS_FILE: &str = "joints.svg";
/// File name of the contact-distance figure (sensed and commanded).
pub const DISTANCE_FILE: &str = "distance.svg";

/// Figure size, pixels.
const SIZE_PX: (u32, u32) = (800, 500);
/// The paper's joint names and colours: theta2 red, theta3 blue, theta5 black, theta6 green.
const JOINTS: [(&str, RGBColor); 4] = [
    ("theta2", RED),
    ("theta3", BLUE),
    ("theta5", BLACK),
    ("theta6", RGBColor(0, 150, 0)),
];

/// One curve of a figure: legend name, colour and (step, value) points.
struct Series<'a> {
    name: &'a str,
    color: RGBColor,
    points: Vec<(f64, f64)>,
}

/// Why the figures could not be written.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The output directory could not be created.
    #[error("cannot create the figure directory {path}: {source}", path = path.display())]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A figure file could not be written.
    #[error("cannot write the figure {path}: {source}", path = path.display())]
    Write {
        /// The figure file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The plotting library failed to lay out or draw a figure.
    #[error("cannot draw the figure {path}: {message}", path = path.display())]
    Draw {
        /// The figure file it was meant for.
        path: PathBuf,
        /// The plotting library's description.
        message: String,
    },
}

/// Write `qc.svg`, `joints.svg` and `distance.svg` for `records` into `dir` (created if missing) and return
/// their paths. Non-finite values are left out of the curves.
pub fn write_figures(
    records: &[StepRecord],
    dir: &Path,
    title: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })?;
    let qc_path = dir.join(QC_FILE);
    let qc: Vec<(f64, f64)> = records.iter().map(|r| (f64::from(r.k), r.qc)).collect();
    let svg = render(
        &qc_path,
        &format!("{title}: quality index"),
        "Qc",
        &[Series {
            name: "Qc",
            color: BLACK,
            points: qc,
        }],
    )?;
    write(&qc_path, &svg)?;

    let joints_path = dir.join(JOINTS_FILE);
    let series: Vec<Series> = JOINTS
        .iter()
        .enumerate()
        .map(|(j, &(name, color))| {
            let points = records
                .iter()
                .map(|r| (f64::from(r.k), r.joints_deg[j]))
                .collect();
            Series {
                name,
                color,
                points,
            }
        })
        .collect();
    let svg = render(
        &joints_path,
        &format!("{title}: joints"),
        "joint angle (deg)",
        &series,
    )?;
    write(&joints_path, &svg)?;

    let distance_path = dir.join(DISTANCE_FILE);
    let pick = |f: fn(&StepRecord) -> f64| -> Vec<(f64, f64)> {
        records.iter().map(|r| (f64::from(r.k), f(r))).collect()
    };
    let svg = render(
        &distance_path,
        &format!("{title}: contact distance"),
        "d (mm)",
        &[
            Series {
                name: "sensed d",
                color: BLACK,
                points: pick(|r| r.distance_mm),
            },
            Series {
                name: "commanded d",
                color: RED,
                points: pick(|r| r.commanded_distance_mm),
            },
        ],
    )?;
    write(&distance_path, &svg)?;
    Ok(vec![qc_path, joints_path, distance_path])
}

fn write(path: &Path, svg: &str) -> Result<(), PlotError> {
    std::fs::write(path, svg).map_err(|source| PlotError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Range covering the finite values, padded by 5 % (1 unit around a single value).
fn padded_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return 0.0..1.0;
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    (lo - pad)..(hi + pad)
}

/// A step axis label: whole steps without decimals.
fn step_label(x: &f64) -> String {
    if (x - x.round()).abs() < 1e-9 {
        // Adding 0.0 turns -0 into 0.
        format!("{:.0}", x.round() + 0.0)
    } else {
        format!("{x:.1}")
    }
}

/// One line chart against the manipulation step, as an SVG document.
fn render(
    path: &Path,
    caption: &str,
    y_label: &str,
    series: &[Series],
) -> Result<String, PlotError> {
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let all = || series.iter().flat_map(|s| s.points.iter()).filter(finite);
    let x_range = padded_range(all().map(|p| p.0));
    let y_range = padded_range(all().map(|p| p.1));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE_PX).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x_range, y_range)
            .map_err(|e| draw_err(&e))?;
        chart
            .configure_mesh()
            .x_desc("manipulation step")
            .x_label_formatter(&step_label)
            .y_desc(y_label)
            .draw()
            .map_err(|e| draw_err(&e))?;
        for Series {
            name,
            color,
            points,
        } in series
        {
            let color = *color;
            let finite_points: Vec<(f64, f64)> = points.iter().filter(finite).copied().collect();
            chart
                .draw_series(LineSeries::new(
                    finite_points.iter().copied(),
                    color.stroke_width(2),
                ))
                .map_err(|e| draw_err(&e))?
                .label(*name)
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart
                .draw_series(
                    finite_points
                        .iter()
                        .map(|&p| Circle::new(p, 3, color.filled())),
                )
                .map_err(|e| draw_err(&e))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| draw_err(&e))?;
        root.present().map_err(|e| draw_err(&e))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_cover_finite_values() {
        let r = padded_range([1.0, f64::NAN, 3.0].into_iter());
        assert!(r.start < 1.0 && r.end > 3.0 && r.end < 3.2);
        assert_eq!(padded_range(std::iter::empty()), 0.0..1.0);
        assert_eq!(padded_range([2.0].into_iter()), 1.0..3.0);
    }
}
