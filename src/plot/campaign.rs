//! A campaign's figures as SVG bar charts: the success rate against each varied parameter
//! (with Wilson 95 % intervals), the distribution of the Qc drop, and the stop reasons.
//! Everything is computed from the rows, so a merge draws what one whole run draws.

use super::figures::PlotError;
use crate::campaign::{RunRow, RunStatus, wilson_interval};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const SIZE_PX: (u32, u32) = (900, 500);
const GREEN: RGBColor = RGBColor(40, 150, 60);
const GREY: RGBColor = RGBColor(120, 120, 120);

/// One bar, possibly stacked: (height, colour) segments from the bottom up, a label under
/// it, an optional interval drawn over it and a note above it.
struct Bar {
    label: String,
    segments: Vec<(f64, RGBColor)>,
    interval: Option<[f64; 2]>,
    note: String,
}

/// File name of the figure for a varied path: `success_vs_<path>.svg`, with every character
/// other than a-z, 0-9, `.` and `_` written as `_`.
pub fn success_file(path: &str) -> String {
    let clean: String = path
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("success_vs_{}.svg", clean.trim_end_matches('_'))
}

/// Number of bins for a numeric parameter with many distinct values.
const BINS: usize = 8;

/// `x` with enough decimals to tell bins of width `w` apart.
fn short(x: f64, w: f64) -> String {
    let decimals = (2.0 - w.abs().max(1e-9).log10().floor()).clamp(0.0, 4.0) as usize;
    let s = format!("{x:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_owned()
    } else {
        s
    }
}

/// Bin values into labelled groups: one per distinct value when there are few or they are
/// not numbers (in numeric, else text, order), equal-width bins otherwise. Returns the
/// labels and each value's group.
pub(crate) fn binning(values: &[String]) -> (Vec<String>, Vec<usize>) {
    let numeric: Option<Vec<f64>> = values.iter().map(|v| v.parse::<f64>().ok()).collect();
    let distinct: BTreeMap<&str, ()> = values.iter().map(|v| (v.as_str(), ())).collect();
    match numeric {
        Some(xs) if distinct.len() > BINS => {
            let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let w = (hi - lo) / BINS as f64;
            let labels = (0..BINS)
                .map(|b| {
                    let a = lo + w * b as f64;
                    format!("{}..{}", short(a, w), short(a + w, w))
                })
                .collect();
            let index = xs
                .iter()
                .map(|x| (((x - lo) / w) as usize).min(BINS - 1))
                .collect();
            (labels, index)
        }
        Some(xs) => {
            let mut m: Vec<(f64, &str)> = Vec::new();
            for (x, v) in xs.iter().zip(values) {
                if !m.iter().any(|(_, s)| *s == v) {
                    m.push((*x, v));
                }
            }
            m.sort_by(|a, b| a.0.total_cmp(&b.0));
            let index = values
                .iter()
                .map(|v| m.iter().position(|(_, s)| *s == v).unwrap_or(0))
                .collect();
            (m.into_iter().map(|(_, s)| s.to_owned()).collect(), index)
        }
        None => {
            let labels: Vec<String> = distinct.keys().map(|s| (*s).to_owned()).collect();
            let index = values
                .iter()
                .map(|v| labels.iter().position(|s| s == v).unwrap_or(0))
                .collect();
            (labels, index)
        }
    }
}

/// Group (value, met) pairs into labelled groups (see [`binning`]).
fn groups(points: &[(String, bool)]) -> Vec<(String, Vec<bool>)> {
    let values: Vec<String> = points.iter().map(|(v, _)| v.clone()).collect();
    let (labels, index) = binning(&values);
    let mut out: Vec<(String, Vec<bool>)> = labels.into_iter().map(|l| (l, Vec::new())).collect();
    for (b, (_, met)) in index.into_iter().zip(points) {
        out[b].1.push(*met);
    }
    out
}

fn success_bars(rows: &[&RunRow], column: usize) -> Vec<Bar> {
    let points: Vec<(String, bool)> = rows
        .iter()
        .map(|r| (r.values.get(column).cloned().unwrap_or_default(), r.met()))
        .collect();
    groups(&points)
        .into_iter()
        .map(|(label, mets)| {
            let n = mets.len() as u64;
            let k = mets.iter().filter(|m| **m).count() as u64;
            let rate = if n > 0 { k as f64 / n as f64 } else { 0.0 };
            Bar {
                label,
                segments: vec![(rate, GREEN)],
                interval: (n > 0).then(|| wilson_interval(k, n)),
                note: format!("{k}/{n}"),
            }
        })
        .collect()
}

fn drop_bars(rows: &[&RunRow]) -> Vec<Bar> {
    let drops: Vec<(f64, bool)> = rows
        .iter()
        .filter_map(|r| {
            let d = r.result.as_ref()?.qc_drop_fraction()?;
            d.is_finite().then_some((d, r.met()))
        })
        .collect();
    if drops.is_empty() {
        return Vec::new();
    }
    let width = 0.05;
    let lo = drops.iter().map(|d| d.0).fold(0.0f64, f64::min);
    let hi = drops.iter().map(|d| d.0).fold(0.0f64, f64::max);
    let first = (lo / width).floor() as i64;
    let last = ((hi / width).floor() as i64).max(first);
    (first..=last)
        .map(|b| {
            let in_bin: Vec<bool> = drops
                .iter()
                .filter(|(d, _)| (d / width).floor() as i64 == b)
                .map(|(_, m)| *m)
                .collect();
            let met = in_bin.iter().filter(|m| **m).count();
            Bar {
                label: format!("{:.0}%", 100.0 * width * b as f64),
                segments: vec![(met as f64, GREEN), ((in_bin.len() - met) as f64, RED)],
                interval: None,
                note: if in_bin.is_empty() {
                    String::new()
                } else {
                    in_bin.len().to_string()
                },
            }
        })
        .collect()
}

fn stop_bars(rows: &[&RunRow]) -> Vec<Bar> {
    let mut m: BTreeMap<String, (u64, u64)> = BTreeMap::new();
    for r in rows {
        if let Some(res) = &r.result {
            let e = m.entry(res.stop_reason.clone()).or_default();
            if r.met() {
                e.0 += 1;
            } else {
                e.1 += 1;
            }
        }
    }
    m.into_iter()
        .map(|(label, (met, unmet))| Bar {
            label,
            segments: vec![(met as f64, GREEN), (unmet as f64, RED)],
            interval: None,
            note: (met + unmet).to_string(),
        })
        .collect()
}

fn render(
    path: &Path,
    caption: &str,
    x_desc: &str,
    y_desc: &str,
    bars: &[Bar],
    y_max: f64,
) -> Result<String, PlotError> {
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    // Segments 0..=hi: one per bar (the segmented axis has one more than its range's end).
    let hi = (bars.len() as u32).saturating_sub(1).max(1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE_PX).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d((0u32..hi).into_segmented(), 0.0..y_max)
            .map_err(|e| draw_err(&e))?;
        let label_of = |v: &SegmentValue<u32>| match v {
            SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => bars
                .get(*i as usize)
                .map_or_else(String::new, |b| b.label.clone()),
            SegmentValue::Last => String::new(),
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(bars.len().max(1))
            .x_label_formatter(&label_of)
            .x_desc(x_desc)
            .y_desc(y_desc)
            .draw()
            .map_err(|e| draw_err(&e))?;
        for (i, bar) in bars.iter().enumerate() {
            let i = i as u32;
            let mut bottom = 0.0;
            for &(h, color) in &bar.segments {
                if h > 0.0 {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [
                                (SegmentValue::Exact(i), bottom),
                                (SegmentValue::Exact(i + 1), bottom + h),
                            ],
                            color.mix(0.8).filled(),
                        )))
                        .map_err(|e| draw_err(&e))?;
                }
                bottom += h;
            }
            if let Some([lo, hi]) = bar.interval {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        [
                            (SegmentValue::CenterOf(i), lo),
                            (SegmentValue::CenterOf(i), hi),
                        ],
                        BLACK.stroke_width(2),
                    )))
                    .map_err(|e| draw_err(&e))?;
            }
            let top = bar.interval.map_or(bottom, |[_, hi]| hi.max(bottom));
            chart
                .draw_series(std::iter::once(Text::new(
                    bar.note.clone(),
                    (SegmentValue::CenterOf(i), (top + 0.02 * y_max).min(y_max)),
                    ("sans-serif", 13)
                        .into_font()
                        .color(&GREY)
                        .pos(Pos::new(HPos::Center, VPos::Bottom)),
                )))
                .map_err(|e| draw_err(&e))?;
        }
        root.present().map_err(|e| draw_err(&e))?;
    }
    Ok(svg)
}

fn write(path: PathBuf, svg: String, out: &mut Vec<PathBuf>) -> Result<(), PlotError> {
    std::fs::write(&path, svg).map_err(|source| PlotError::Write {
        path: path.clone(),
        source,
    })?;
    out.push(path);
    Ok(())
}

/// Write the campaign figures for `rows` (varied columns named by `paths`) into `dir`.
pub fn write_campaign_figures(
    rows: &[RunRow],
    paths: &[String],
    dir: &Path,
    title: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut sorted: Vec<&RunRow> = rows.iter().filter(|r| r.status == RunStatus::Ok).collect();
    sorted.sort_by_key(|r| r.run);
    let mut out = Vec::new();
    for (j, p) in paths.iter().enumerate() {
        let file = dir.join(success_file(p));
        let bars = success_bars(&sorted, j);
        let svg = render(
            &file,
            &format!("{title}: expected outcome met against {p} (95% Wilson intervals)"),
            p,
            "success rate",
            &bars,
            1.1,
        )?;
        write(file, svg, &mut out)?;
    }
    let count_max = |bars: &[Bar]| {
        let m = bars
            .iter()
            .map(|b| b.segments.iter().map(|s| s.0).sum::<f64>())
            .fold(0.0, f64::max);
        (m * 1.15).max(1.0)
    };
    let file = dir.join("qc_drop.svg");
    let bars = drop_bars(&sorted);
    let svg = render(
        &file,
        &format!("{title}: Qc drop (Qc0 - QcN) / Qc0 (green: expected outcome met, red: not)"),
        "Qc drop, 5% bins",
        "runs",
        &bars,
        count_max(&bars),
    )?;
    write(file, svg, &mut out)?;
    let file = dir.join("stop_reasons.svg");
    let bars = stop_bars(&sorted);
    let svg = render(
        &file,
        &format!("{title}: stop reasons (green: expected outcome met, red: not)"),
        "stop reason",
        "runs",
        &bars,
        count_max(&bars),
    )?;
    write(file, svg, &mut out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_are_safe() {
        assert_eq!(
            success_file("world.object.position_mm[0]"),
            "success_vs_world.object.position_mm_0.svg"
        );
    }

    #[test]
    fn few_values_group_by_value_many_by_bin() {
        let few: Vec<(String, bool)> = ["2", "0", "2", "6"]
            .iter()
            .map(|s| (s.to_string(), true))
            .collect();
        let g = groups(&few);
        let labels: Vec<&str> = g.iter().map(|(l, _)| l.as_str()).collect();
        assert_eq!(labels, ["0", "2", "6"]);
        assert_eq!(g[1].1.len(), 2);
        let many: Vec<(String, bool)> = (0..100)
            .map(|i| (format!("{}", i as f64 / 10.0), i % 2 == 0))
            .collect();
        let g = groups(&many);
        assert_eq!(g.len(), BINS);
        assert_eq!(g.iter().map(|(_, v)| v.len()).sum::<usize>(), 100);
    }
}
