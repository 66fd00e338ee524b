//! The campaign file (`campaigns/*.toml`): a base scenario, a number of runs, a seed, fixed
//! overrides (`[set]`) and distributions over scenario fields (`[vary]`), each addressed by
//! its dotted path. Loading checks every path and type against the base scenario, so a wrong
//! file never starts a campaign.

use super::path::{FieldPath, describe};
use crate::scenario::{Scenario, ScenarioError, locate, scenario_from_table};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;
use toml::Spanned;

/// How one field is drawn for each run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    /// Uniform in [lo, hi].
    Uniform([f64; 2]),
    /// The base value plus a uniform draw from [lo, hi].
    Offset([f64; 2]),
    /// The base value times a uniform draw from [lo, hi] (e.g. [0.85, 1.15] for +-15 %).
    Scale([f64; 2]),
    /// Normal with [mean, standard deviation].
    Normal([f64; 2]),
    /// A uniform integer in [lo, hi], both included.
    UniformInt([i64; 2]),
    /// One of the listed values, each equally likely.
    Choice(Vec<toml::Value>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CampaignFile {
    name: Option<String>,
    description: Option<String>,
    scenario: Spanned<String>,
    runs: Spanned<u64>,
    seed: u64,
    min_success_rate: Option<Spanned<f64>>,
    #[serde(default)]
    set: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    #[serde(default)]
    vary: BTreeMap<Spanned<String>, Spanned<Distribution>>,
    report: Option<ReportFile>,
}

/// `[report]`: extra figures of the campaign's report.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReportFile {
    /// Two varied paths: a success-rate heat map over them.
    grid: Option<Spanned<Vec<String>>>,
}

/// One varied field: its path, as written, and its distribution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Varied {
    /// The dotted path (also the CSV column name).
    #[serde(serialize_with = "path_text")]
    pub path: FieldPath,
    /// The field's value in the base scenario (after `[set]`).
    pub base: toml::Value,
    /// How it is drawn.
    pub distribution: Distribution,
}

fn path_text<S: serde::Serializer>(p: &FieldPath, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(p.as_str())
}

/// A loaded, checked campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Campaign {
    /// Name (the file's `name`, or its file stem).
    pub name: String,
    /// What the campaign measures.
    pub description: String,
    /// The base scenario file, resolved against the campaign file's folder.
    pub scenario_path: PathBuf,
    /// The base scenario file's text, as read.
    pub scenario_text: String,
    /// Number of runs (run indices 0..runs).
    pub runs: u64,
    /// The campaign seed; each run's seed derives from it and the run index.
    pub seed: u64,
    /// The campaign fails (exit 1) when its success rate is below this.
    pub min_success_rate: Option<f64>,
    /// Fixed overrides applied to every run, in file order: (path, value).
    #[serde(skip)]
    pub set: Vec<(FieldPath, toml::Value)>,
    /// Varied fields, in file order.
    pub vary: Vec<Varied>,
    /// The base scenario's tree with `[set]` applied.
    #[serde(skip)]
    pub base: toml::Table,
    /// `[report] grid`: two varied paths (x, y) of a success-rate heat map.
    #[serde(skip)]
    pub grid: Option<[String; 2]>,
}

/// A campaign file that cannot be used.
#[derive(Debug, Error)]
pub enum CampaignError {
    /// The file cannot be read.
    #[error("{}: cannot read the campaign: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Not valid TOML, not the campaign's structure, or a value that cannot be used.
    #[error("{}:{line}:{column}: {message} (in `{source_line}`)", path.display())]
    At {
        /// The campaign file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
        /// The offending line, trimmed.
        source_line: String,
    },
    /// The base scenario is unreadable or invalid.
    #[error("the campaign's base scenario: {0}")]
    Scenario(#[from] ScenarioError),
}

struct Located<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Located<'_> {
    fn at(&self, offset: usize, message: impl Into<String>) -> CampaignError {
        let (line, column, source_line) = locate(self.text, offset);
        CampaignError::At {
            path: self.path.to_owned(),
            line,
            column,
            message: message.into(),
            source_line,
        }
    }
}

impl Campaign {
    /// Read and check a campaign file.
    pub fn load(path: &Path) -> Result<Campaign, CampaignError> {
        let text = std::fs::read_to_string(path).map_err(|source| CampaignError::Io {
            path: path.to_owned(),
            source,
        })?;
        parse_campaign(&text, path)
    }
}

/// Parse and check campaign text; `path` locates the base scenario and names errors.
pub fn parse_campaign(text: &str, path: &Path) -> Result<Campaign, CampaignError> {
    let here = Located { path, text };
    let file: CampaignFile = toml::from_str(text)
        .map_err(|e| here.at(e.span().map_or(0, |s| s.start), e.message().trim()))?;
    let runs = *file.runs.get_ref();
    if !(1..=10_000_000).contains(&runs) {
        return Err(here.at(
            file.runs.span().start,
            format!("runs must be in [1, 10000000], got {runs}"),
        ));
    }
    if let Some(m) = &file.min_success_rate {
        let v = *m.get_ref();
        if !(0.0..=1.0).contains(&v) {
            return Err(here.at(
                m.span().start,
                format!("min_success_rate must be in [0, 1], got {v}"),
            ));
        }
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let scenario_path = dir.join(file.scenario.get_ref());
    let scenario_text = std::fs::read_to_string(&scenario_path).map_err(|e| {
        here.at(
            file.scenario.span().start,
            format!("cannot read the scenario {}: {e}", scenario_path.display()),
        )
    })?;
    // The base must be a valid scenario on its own.
    crate::scenario::parse_scenario(&scenario_text, &scenario_path)?;
    let mut base: toml::Table = toml::from_str(&scenario_text).map_err(|e| {
        here.at(
            file.scenario.span().start,
            format!("{}: {}", scenario_path.display(), e.message().trim()),
        )
    })?;

    let mut set_entries: Vec<_> = file.set.into_iter().collect();
    set_entries.sort_by_key(|(k, _)| k.span().start);
    let mut set = Vec::new();
    for (key, value) in set_entries {
        let p = field(&here, &key)?;
        let value = match p.get(&base) {
            Ok(old) => {
                let value = conform(old, value.get_ref().clone())
                    .map_err(|m| here.at(value.span().start, format!("{p}: {m}")))?;
                p.set(&mut base, value.clone())
                    .map_err(|e| here.at(key.span().start, e.to_string()))?;
                value
            }
            // A key the base scenario leaves at its default (its table exists): added, and
            // checked with the whole scenario below.
            Err(e) => {
                let value = value.get_ref().clone();
                p.insert(&mut base, value.clone())
                    .ok_or_else(|| here.at(key.span().start, e.to_string()))?;
                value
            }
        };
        set.push((p, value));
    }
    if !set.is_empty() {
        scenario_from_table(base.clone(), &scenario_path)
            .map_err(|e| here.at(0, format!("[set] makes the scenario invalid: {e}")))?;
    }

    let mut vary_entries: Vec<_> = file.vary.into_iter().collect();
    vary_entries.sort_by_key(|(k, _)| k.span().start);
    let mut vary: Vec<Varied> = Vec::new();
    for (key, dist) in vary_entries {
        let p = field(&here, &key)?;
        if set.iter().any(|(s, _)| s == &p) {
            return Err(here.at(key.span().start, format!("{p} is both set and varied")));
        }
        let old = p
            .get(&base)
            .map_err(|e| here.at(key.span().start, e.to_string()))?;
        check_distribution(old, dist.get_ref())
            .map_err(|m| here.at(dist.span().start, format!("{p}: {m}")))?;
        vary.push(Varied {
            path: p,
            base: old.clone(),
            distribution: dist.into_inner(),
        });
    }
    let grid = match file.report.and_then(|r| r.grid) {
        None => None,
        Some(g) => {
            let at = g.span().start;
            let names = g.into_inner();
            let [a, b] = <[String; 2]>::try_from(names.clone()).map_err(|_| {
                here.at(
                    at,
                    format!(
                        "report.grid needs exactly two varied paths, got {}",
                        names.len()
                    ),
                )
            })?;
            for n in [&a, &b] {
                if !vary.iter().any(|v| v.path.as_str() == n) {
                    return Err(here.at(
                        at,
                        format!("report.grid: `{n}` is not one of the [vary] paths"),
                    ));
                }
            }
            if a == b {
                return Err(here.at(at, format!("report.grid names `{a}` twice")));
            }
            Some([a, b])
        }
    };
    let name = match file.name {
        Some(n) if !n.trim().is_empty() => n,
        Some(_) => return Err(here.at(0, "name must not be empty")),
        None => path.file_stem().map_or_else(
            || "campaign".to_owned(),
            |s| s.to_string_lossy().into_owned(),
        ),
    };
    Ok(Campaign {
        name,
        description: file.description.unwrap_or_default(),
        scenario_path,
        scenario_text,
        runs,
        seed: file.seed,
        min_success_rate: file.min_success_rate.map(|m| m.into_inner()),
        set,
        vary,
        base,
        grid,
    })
}

fn field(here: &Located<'_>, key: &Spanned<String>) -> Result<FieldPath, CampaignError> {
    let p =
        FieldPath::parse(key.get_ref()).map_err(|e| here.at(key.span().start, e.to_string()))?;
    if p.as_str() == "seed" {
        return Err(here.at(
            key.span().start,
            "`seed` is given to each run from the campaign seed and the run index; set the campaign's `seed` instead",
        ));
    }
    Ok(p)
}

/// `new` as a value of the same TOML type as `old` (an integer is taken for a float).
pub(crate) fn conform(old: &toml::Value, new: toml::Value) -> Result<toml::Value, String> {
    use toml::Value as V;
    match (old, new) {
        (V::Float(_), V::Integer(i)) => Ok(V::Float(i as f64)),
        (V::Float(_), V::Float(f)) if f.is_finite() => Ok(V::Float(f)),
        (V::Float(_), V::Float(f)) => Err(format!("{f} is not a finite number")),
        (o, n) if std::mem::discriminant(o) == std::mem::discriminant(&n) => Ok(n),
        (o, n) => Err(format!(
            "the scenario's value is {}, got {}",
            describe(o),
            describe(&n)
        )),
    }
}

fn check_distribution(old: &toml::Value, d: &Distribution) -> Result<(), String> {
    use toml::Value as V;
    let numeric = matches!(old, V::Float(_));
    let interval = |[lo, hi]: [f64; 2], what: &str| {
        if lo.is_finite() && hi.is_finite() && lo <= hi {
            Ok(())
        } else {
            Err(format!(
                "{what} needs finite [lo, hi] with lo <= hi, got [{lo}, {hi}]"
            ))
        }
    };
    let needs_number = |name: &str| {
        Err(format!(
            "`{name}` draws numbers, but the scenario's value is {}{}",
            describe(old),
            if matches!(old, V::Integer(_)) {
                " (use uniform_int or choice)"
            } else {
                " (use choice)"
            }
        ))
    };
    match d {
        Distribution::Uniform(r) if numeric => interval(*r, "uniform"),
        Distribution::Offset(r) if numeric => interval(*r, "offset"),
        Distribution::Scale(r) if numeric => interval(*r, "scale"),
        Distribution::Normal([m, s]) if numeric => {
            if m.is_finite() && s.is_finite() && *s >= 0.0 {
                Ok(())
            } else {
                Err(format!(
                    "normal needs a finite mean and a standard deviation >= 0, got [{m}, {s}]"
                ))
            }
        }
        Distribution::Uniform(_) => needs_number("uniform"),
        Distribution::Offset(_) => needs_number("offset"),
        Distribution::Scale(_) => needs_number("scale"),
        Distribution::Normal(_) => needs_number("normal"),
        Distribution::UniformInt([lo, hi]) => {
            if !matches!(old, V::Integer(_) | V::Float(_)) {
                Err(format!(
                    "`uniform_int` draws integers, but the scenario's value is {}",
                    describe(old)
                ))
            } else if lo > hi {
                Err(format!("uniform_int needs lo <= hi, got [{lo}, {hi}]"))
            } else {
                Ok(())
            }
        }
        Distribution::Choice(values) => {
            if values.is_empty() {
                return Err("choice needs at least one value".to_owned());
            }
            for (i, v) in values.iter().enumerate() {
                conform(old, v.clone()).map_err(|m| format!("choice[{i}]: {m}"))?;
            }
            Ok(())
        }
    }
}

/// The campaign's identity, for checking that shards and resumed runs belong together: the
/// same name, base scenario text, runs, seed, overrides and distributions.
pub fn fingerprint(c: &Campaign) -> serde_json::Value {
    let set: BTreeMap<String, String> = c
        .set
        .iter()
        .map(|(p, v)| (p.to_string(), v.to_string()))
        .collect();
    serde_json::json!({
        "name": c.name,
        "scenario_text": c.scenario_text,
        "runs": c.runs,
        "seed": c.seed,
        "min_success_rate": c.min_success_rate,
        "set": set,
        "vary": c.vary,
    })
}

/// The base scenario with `[set]` applied (what a run with no variation would be).
pub fn base_scenario(c: &Campaign) -> Result<Scenario, ScenarioError> {
    scenario_from_table(c.base.clone(), &c.scenario_path)
}
