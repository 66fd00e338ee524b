//! Reading and validating scenario files. Errors name the file and the line or field.

use super::schema::{Action, SETTABLE_PARAMS, Scenario, Trigger, set_controller_param};
use crate::controller::StopReason;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A scenario that cannot be used.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("{}: cannot read the scenario: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Not valid TOML, or not the scenario's structure (unknown field, wrong type...).
    #[error("{}:{line}:{column}: {message} (in `{source_line}`)", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser said.
        message: String,
        /// The offending line of the file, trimmed.
        source_line: String,
    },
    /// Parsed, but a value is out of range or inconsistent, at a known line of the file.
    #[error("{}:{line}: {field}: {problem} (in `{source_line}`)", path.display())]
    InvalidAt {
        /// The file.
        path: PathBuf,
        /// 1-based line of the key.
        line: usize,
        /// The offending field (dotted path).
        field: String,
        /// What is wrong.
        problem: String,
        /// The offending line of the file, trimmed.
        source_line: String,
    },
    /// Parsed, but a value is out of range or inconsistent.
    #[error("{}: {field}: {problem}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The offending field (dotted path).
        field: String,
        /// What is wrong.
        problem: String,
    },
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = text.get(..offset.min(text.len())).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Where byte `offset` of `text` is: 1-based line and column, and that line trimmed (at most
/// 120 characters), for error messages that show the offending line.
pub(crate) fn locate(text: &str, offset: usize) -> (usize, usize, String) {
    let (line, column) = line_col(text, offset);
    let source_line: String = text
        .lines()
        .nth(line - 1)
        .unwrap_or("")
        .trim()
        .chars()
        .take(120)
        .collect();
    (line, column, source_line)
}

impl Scenario {
    /// Read and validate a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_owned(),
            source,
        })?;
        parse_scenario(&text, path)
    }
}

/// Parse and validate scenario text; `path` is used in error messages.
pub fn parse_scenario(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
    let scenario: Scenario = toml::from_str(text).map_err(|e| {
        let offset = quality_key_offset(text, e.message())
            .or(e.span().map(|s| s.start))
            .unwrap_or(0);
        let (line, column, source_line) = locate(text, offset);
        ScenarioError::Parse {
            path: path.to_owned(),
            line,
            column,
            message: e.message().trim().to_owned(),
            source_line,
        }
    })?;
    validated(scenario, path).map_err(|e| with_line(e, text))
}

/// The tables whose invalid keys are reported with their line (keys written as
/// `key = value` under the table's own `[header]`).
const LINED_TABLES: [&str; 1] = ["world.tactile.imperfections"];

/// `e` with the line of its key, when the key sits under one of [`LINED_TABLES`].
fn with_line(e: ScenarioError, text: &str) -> ScenarioError {
    let (path, field, problem) = match e {
        ScenarioError::Invalid {
            path,
            field,
            problem,
        } => (path, field, problem),
        other => return other,
    };
    let found = LINED_TABLES.iter().find_map(|table| {
        let key = field.strip_prefix(table)?.strip_prefix('.')?;
        key_line(text, table, key)
    });
    match found {
        Some(line) => {
            let source_line = text.lines().nth(line - 1).unwrap_or("").trim().to_owned();
            ScenarioError::InvalidAt {
                path,
                line,
                field,
                problem,
                source_line,
            }
        }
        None => ScenarioError::Invalid {
            path,
            field,
            problem,
        },
    }
}

/// 1-based line of `key = ...` inside `[table]` of `text`.
fn key_line(text: &str, table: &str, key: &str) -> Option<usize> {
    let mut inside = false;
    for (i, raw) in text.lines().enumerate() {
        let l = raw.trim();
        if l.starts_with('[') {
            inside = l.trim_start_matches('[').trim_end_matches(']').trim() == table;
            continue;
        }
        if inside
            && let Some(rest) = l.strip_prefix(key)
            && rest.trim_start().starts_with('=')
        {
            return Some(i + 1);
        }
    }
    None
}

/// The `[controller.quality]` checks that span several keys report `controller.quality.KEY:`;
/// the parser can only point at the table, so find KEY's own line in it (or the table's
/// `measure` line when KEY is absent, or the header).
fn quality_key_offset(text: &str, message: &str) -> Option<usize> {
    let key = message
        .trim()
        .strip_prefix("controller.quality.")?
        .split(':')
        .next()?;
    let mut offset = 0;
    let mut header = None;
    let mut found = None;
    let mut measure = None;
    for line in text.split_inclusive('\n') {
        let t = line.trim();
        if header.is_none() {
            if t == "[controller.quality]" {
                header = Some(offset);
            }
        } else if t.starts_with('[') {
            break;
        } else if let Some(rest) = t.strip_prefix(key)
            && rest.trim_start().starts_with('=')
        {
            found = Some(offset + (line.len() - line.trim_start().len()));
        } else if let Some(rest) = t.strip_prefix("measure")
            && rest.trim_start().starts_with('=')
        {
            measure = Some(offset + (line.len() - line.trim_start().len()));
        }
        offset += line.len();
    }
    found.or(measure).or(header)
}

/// Build and validate a scenario from an already parsed TOML table (a campaign's sampled
/// variant of a scenario file); `path` is the file the table came from, for messages.
pub fn scenario_from_table(table: toml::Table, path: &Path) -> Result<Scenario, ScenarioError> {
    let scenario: Scenario =
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| ScenarioError::Invalid {
                path: path.to_owned(),
                field: "(structure)".to_owned(),
                problem: e.message().trim().to_owned(),
            })?;
    validated(scenario, path)
}

/// `scenario` if it passes validation, with a mesh object's file resolved against the
/// scenario's folder and loaded; otherwise the offending field of `path`.
fn validated(mut scenario: Scenario, path: &Path) -> Result<Scenario, ScenarioError> {
    validate(&scenario).map_err(|(field, problem)| ScenarioError::Invalid {
        path: path.to_owned(),
        field,
        problem,
    })?;
    let dir = path.parent().unwrap_or(Path::new(""));
    scenario
        .world
        .object
        .shape
        .load_mesh(dir)
        .map_err(|e| ScenarioError::Invalid {
            path: path.to_owned(),
            field: "world.object.shape.path".to_owned(),
            problem: e.to_string(),
        })?;
    Ok(scenario)
}

fn range(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), (String, String)> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err((
            field.to_owned(),
            format!("must be a number in [{lo}, {hi}], got {v}"),
        ))
    }
}

fn validate(s: &Scenario) -> Result<(), (String, String)> {
    if s.name.trim().is_empty() {
        return Err(("name".into(), "must not be empty".into()));
    }
    let c = &s.control;
    range("control.period_s", c.period_s, 1e-4, 1.0)?;
    range("control.max_time_s", c.max_time_s, c.period_s, 3600.0)?;
    range("control.hold_after_s", c.hold_after_s, 0.0, 60.0)?;
    range(
        "control.max_target_step_deg",
        c.max_target_step_deg,
        0.01,
        90.0,
    )?;
    range("control.drop_distance_mm", c.drop_distance_mm, 0.1, 1000.0)?;
    s.controller
        .validate()
        .map_err(|e| (format!("controller.{}", e.field), e.problem))?;
    s.world.sim_config(s.seed).validate().map_err(|e| {
        let msg = e.to_string();
        match e {
            crate::sim::SimConfigError::OutOfRange { field, .. } => (format!("world.{field}"), msg),
        }
    })?;
    let h = &s.hardware;
    range(
        "hardware.newtons_per_count",
        h.newtons_per_count,
        1e-9,
        10.0,
    )?;
    if h.threshold_counts > 4095 {
        return Err((
            "hardware.threshold_counts".into(),
            format!("must be at most 4095, got {}", h.threshold_counts),
        ));
    }
    range("hardware.current_limit_a", h.current_limit_a, 0.0, 1.0)?;
    let e = &s.expect;
    if e.stop_reason.is_empty() {
        return Err((
            "expect.stop_reason".into(),
            "must list at least one stop reason".into(),
        ));
    }
    for r in &e.stop_reason {
        if !StopReason::NAMES.contains(&r.as_str()) && r != "time_limit" {
            return Err((
                "expect.stop_reason".into(),
                format!(
                    "unknown stop reason `{r}` (known: {}, time_limit)",
                    StopReason::NAMES.join(", ")
                ),
            ));
        }
    }
    if let (Some(lo), Some(hi)) = (e.min_steps, e.max_steps)
        && lo > hi
    {
        return Err((
            "expect.min_steps".into(),
            format!("{lo} is above expect.max_steps {hi}"),
        ));
    }
    if let Some(f) = e.min_qc_drop_fraction {
        range("expect.min_qc_drop_fraction", f, 0.0, 1.0)?;
    }
    if let Some(f) = e.min_quality_improvement_fraction {
        range("expect.min_quality_improvement_fraction", f, 0.0, 1.0)?;
    }
    for (i, ev) in s.events.iter().enumerate() {
        let at = format!("events[{i}]");
        match ev.at {
            Trigger::Step(n) if n > 1_000_000 => {
                return Err((
                    format!("{at}.at.step"),
                    format!("must be at most 1000000, got {n}"),
                ));
            }
            Trigger::TimeS(t) => range(&format!("{at}.at.time_s"), t, 0.0, c.max_time_s)?,
            Trigger::Step(_) => {}
        }
        match &ev.action {
            Action::Stop => {}
            Action::Impulse { impulse_ns } => {
                for (j, v) in impulse_ns.iter().enumerate() {
                    range(&format!("{at}.action.impulse_ns[{j}]"), *v, -10.0, 10.0)?;
                }
            }
            Action::Force {
                force_n,
                duration_s,
            } => {
                for (j, v) in force_n.iter().enumerate() {
                    range(&format!("{at}.action.force_n[{j}]"), *v, -100.0, 100.0)?;
                }
                range(&format!("{at}.action.duration_s"), *duration_s, 0.0, 60.0)?;
            }
            Action::SetParam { name, value } => {
                let mut p = s.controller.clone();
                if !set_controller_param(&mut p, name, *value) {
                    return Err((
                        format!("{at}.action.name"),
                        format!(
                            "`{name}` cannot be changed by an event (settable: {})",
                            SETTABLE_PARAMS.join(", ")
                        ),
                    ));
                }
                p.validate()
                    .map_err(|e| (format!("{at}.action.value"), format!("would make {}", e)))?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }
}
