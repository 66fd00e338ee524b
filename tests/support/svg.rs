//! A figure file read back as SVG: it must parse as well-formed XML with an `<svg>` root, and
//! its data (curves and markers) is returned by colour, so a test can check that each series
//! is drawn with the points it was given.

use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};
use std::collections::BTreeMap;

/// The drawn content of one SVG figure.
#[derive(Debug, Default)]
pub struct Figure {
    /// Width and height of the root `<svg>`, px.
    pub size_px: (f64, f64),
    /// Every `<polyline>`'s points, keyed by its `stroke` colour.
    pub polylines: BTreeMap<String, Vec<Vec<(f64, f64)>>>,
    /// Every `<circle>`'s centre, keyed by its `fill` colour (plotters draws one marker per
    /// data point).
    pub markers: BTreeMap<String, Vec<(f64, f64)>>,
    /// The text of every `<text>` element, trimmed.
    pub texts: Vec<String>,
}

impl Figure {
    /// The longest curve drawn in `color` (uppercase `#RRGGBB`), or no points.
    pub fn longest_curve(&self, color: &str) -> &[(f64, f64)] {
        self.polylines
            .get(color)
            .and_then(|c| c.iter().max_by_key(|p| p.len()))
            .map_or(&[], Vec::as_slice)
    }

    /// The markers drawn in `color`.
    pub fn markers_of(&self, color: &str) -> &[(f64, f64)] {
        self.markers.get(color).map_or(&[], Vec::as_slice)
    }

    /// Whether `p` lies inside the figure.
    pub fn contains(&self, p: (f64, f64)) -> bool {
        (0.0..=self.size_px.0).contains(&p.0) && (0.0..=self.size_px.1).contains(&p.1)
    }
}

fn attr(e: &BytesStart, name: &str) -> Result<Option<String>, String> {
    for a in e.attributes() {
        let a = a.map_err(|err| format!("bad attribute: {err}"))?;
        if a.key.as_ref() == name.as_bytes() {
            let v = a
                .unescape_value()
                .map_err(|err| format!("bad value of {name}: {err}"))?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn number(e: &BytesStart, name: &str) -> Result<f64, String> {
    let v = attr(e, name)?.ok_or_else(|| format!("no {name} attribute"))?;
    v.trim()
        .parse::<f64>()
        .map_err(|err| format!("{name}={v:?}: {err}"))
}

fn points(text: &str) -> Result<Vec<(f64, f64)>, String> {
    text.split_whitespace()
        .map(|pair| {
            let (x, y) = pair
                .split_once(',')
                .ok_or_else(|| format!("point {pair:?} is not x,y"))?;
            let parse = |s: &str| {
                s.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| format!("point {pair:?} is not two finite numbers"))
            };
            Ok((parse(x)?, parse(y)?))
        })
        .collect()
}

fn element(e: &BytesStart, fig: &mut Figure, depth: usize) -> Result<(), String> {
    let name = e.name();
    let name = std::str::from_utf8(name.as_ref()).map_err(|err| err.to_string())?;
    if depth == 0 {
        if name != "svg" {
            return Err(format!("the root element is <{name}>, not <svg>"));
        }
        fig.size_px = (number(e, "width")?, number(e, "height")?);
    }
    match name {
        "polyline" => {
            let stroke = attr(e, "stroke")?.unwrap_or_default().to_uppercase();
            let pts = points(&attr(e, "points")?.unwrap_or_default())?;
            fig.polylines.entry(stroke).or_default().push(pts);
        }
        "circle" => {
            let fill = attr(e, "fill")?.unwrap_or_default().to_uppercase();
            let c = (number(e, "cx")?, number(e, "cy")?);
            fig.markers.entry(fill).or_default().push(c);
        }
        _ => {}
    }
    Ok(())
}

/// Parse `text` as an SVG document and collect what it draws.
pub fn parse(text: &str) -> Result<Figure, String> {
    let mut reader = Reader::from_str(text);
    let mut fig = Figure::default();
    let mut depth = 0usize;
    let mut roots = 0usize;
    let mut in_text = false;
    loop {
        let pos = reader.buffer_position();
        let ev = reader
            .read_event()
            .map_err(|e| format!("not well-formed XML at byte {pos}: {e}"))?;
        match ev {
            Event::Start(e) => {
                roots += usize::from(depth == 0);
                element(&e, &mut fig, depth).map_err(|m| format!("byte {pos}: {m}"))?;
                in_text = e.name().as_ref() == b"text";
                if in_text {
                    fig.texts.push(String::new());
                }
                depth += 1;
            }
            Event::Empty(e) => {
                roots += usize::from(depth == 0);
                element(&e, &mut fig, depth).map_err(|m| format!("byte {pos}: {m}"))?;
            }
            Event::End(_) => {
                depth = depth
                    .checked_sub(1)
                    .ok_or_else(|| format!("byte {pos}: a closing tag with nothing open"))?;
                if in_text && let Some(last) = fig.texts.last_mut() {
                    *last = last.trim().to_owned();
                }
                in_text = false;
            }
            Event::Text(t) if in_text => {
                let s = t.decode().map_err(|e| format!("byte {pos}: {e}"))?;
                if let Some(last) = fig.texts.last_mut() {
                    last.push_str(&s);
                }
            }
            Event::GeneralRef(r) if in_text => {
                if let Some(last) = fig.texts.last_mut() {
                    last.push('&');
                    last.push_str(&String::from_utf8_lossy(&r));
                    last.push(';');
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if depth != 0 {
        return Err(format!("{depth} element(s) left open at the end"));
    }
    if roots != 1 {
        return Err(format!("{roots} root elements, expected one <svg>"));
    }
    Ok(fig)
}

/// Read and parse the SVG file at `path`, panicking with the path and the reason if it is not
/// a well-formed SVG document.
pub fn read(path: &std::path::Path) -> Figure {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    parse(&text).unwrap_or_else(|e| panic!("{} is not SVG: {e}", path.display()))
}
