//! One row of `runs.csv`: a run's drawn conditions and its outcome, and the CSV form that
//! shards, resumed campaigns and merges read back exactly (numbers round-trip bit for bit).

use super::explain::{FirstEvent, FirstEventKind};
use crate::scenario::Unmet;
use crate::tactile::Imperfection;
use std::io::{Read, Write};
use std::path::Path;
use thiserror::Error;

/// How a run ended, as far as the campaign is concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum RunStatus {
    /// The run was carried out (whatever its outcome).
    Ok,
    /// The drawn conditions make an invalid scenario; nothing was run.
    Invalid,
    /// The backend failed during the run.
    Error,
}

impl RunStatus {
    /// Name in the CSV.
    pub fn name(self) -> &'static str {
        match self {
            RunStatus::Ok => "ok",
            RunStatus::Invalid => "invalid",
            RunStatus::Error => "error",
        }
    }

    fn parse(s: &str) -> Option<RunStatus> {
        [RunStatus::Ok, RunStatus::Invalid, RunStatus::Error]
            .into_iter()
            .find(|r| r.name() == s)
    }
}

/// The outcome of one carried-out run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Stop reason (snake_case, `time_limit` when cut off).
    pub stop_reason: String,
    /// The object left the grasp.
    pub object_dropped: bool,
    /// The scenario's expected outcome was met.
    pub expected_met: bool,
    /// Accepted manipulation steps.
    pub steps: u32,
    /// Qc at step 0 and at the last accepted step (none without a grasp).
    pub qc: Option<(f64, f64)>,
    /// The driving quality measure and every measure's final value.
    pub quality: QualityOutcome,
    /// Backend time of the run, s.
    pub sim_time_s: f64,
    /// The expectations the run did not meet (the `failure` column's sentences).
    pub unmet: Vec<Unmet>,
    /// For an unmet run, the first event that went wrong (`first_event_*` columns).
    pub first_event: Option<FirstEvent>,
}

/// The quality measures of one run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct QualityOutcome {
    /// The measure driving the run (`comfort` by default).
    pub measure: String,
    /// Its value at step 0 and at the last accepted step (none without a grasp).
    pub driving: Option<(f64, f64)>,
    /// [comfort, friction_margin, manipulability, joint_limit_distance] at the last accepted
    /// step (none without a grasp).
    pub finals: Option<[f64; 4]>,
}

impl QualityOutcome {
    /// (Q0 - QN) / Q0 of the driving measure, when there was a grasp and Q0 > 0.
    pub fn improvement_fraction(&self) -> Option<f64> {
        self.driving
            .filter(|(q0, _)| *q0 > 0.0)
            .map(|(q0, qn)| (q0 - qn) / q0)
    }
}

impl RunResult {
    /// (Qc0 - QcN) / Qc0, when there was a grasp and Qc0 > 0.
    pub fn qc_drop_fraction(&self) -> Option<f64> {
        self.qc
            .filter(|(q0, _)| *q0 > 0.0)
            .map(|(q0, qn)| (q0 - qn) / q0)
    }
}

/// One row of `runs.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Run index.
    pub run: u64,
    /// The run's seed.
    pub seed: u64,
    /// The drawn values, formatted, one per varied path.
    pub values: Vec<String>,
    /// ok / invalid / error.
    pub status: RunStatus,
    /// The outcome, for `ok` rows.
    pub result: Option<RunResult>,
    /// Wall-clock time of the run, s (the one column that differs between repeats).
    pub wall_s: f64,
    /// Why it failed: unmet expectations, the invalid draw, or the backend error.
    pub failure: String,
}

impl RunRow {
    /// The run met the scenario's expected outcome.
    pub fn met(&self) -> bool {
        self.result.as_ref().is_some_and(|r| r.expected_met)
    }
}

/// The fixed columns after `run`, `seed` and the varied paths.
pub const OUTCOME_COLUMNS: [&str; 26] = [
    "status",
    "stop_reason",
    "object_dropped",
    "expected_met",
    "steps",
    "qc_initial",
    "qc_final",
    "qc_drop_fraction",
    "quality_measure",
    "quality_initial",
    "quality_final",
    "final_comfort",
    "final_friction_margin",
    "final_manipulability",
    "final_joint_limit_distance",
    "sim_time_s",
    "wall_s",
    "failure",
    "first_event_step",
    "first_event",
    "first_event_pad",
    "first_event_force_n",
    "first_event_band_min_n",
    "first_event_band_max_n",
    "first_event_margin_deg",
    "first_event_imperfection",
];

/// The header of `runs.csv` for these varied paths.
pub fn header(paths: &[String]) -> Vec<String> {
    let mut h = vec!["run".to_owned(), "seed".to_owned()];
    h.extend(paths.iter().cloned());
    h.extend(OUTCOME_COLUMNS.iter().map(|s| (*s).to_owned()));
    h
}

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map_or_else(String::new, |x| x.to_string())
}

impl RunRow {
    /// The row's fields in header order.
    pub fn fields(&self) -> Vec<String> {
        let r = self.result.as_ref();
        let mut f = vec![self.run.to_string(), self.seed.to_string()];
        f.extend(self.values.iter().cloned());
        f.push(self.status.name().to_owned());
        f.push(opt(r.map(|r| r.stop_reason.clone())));
        f.push(opt(r.map(|r| r.object_dropped)));
        f.push(self.met().to_string());
        f.push(opt(r.map(|r| r.steps)));
        f.push(opt(r.and_then(|r| r.qc).map(|q| q.0)));
        f.push(opt(r.and_then(|r| r.qc).map(|q| q.1)));
        f.push(opt(r.and_then(RunResult::qc_drop_fraction)));
        f.push(opt(r.map(|r| r.quality.measure.clone())));
        f.push(opt(r.and_then(|r| r.quality.driving).map(|q| q.0)));
        f.push(opt(r.and_then(|r| r.quality.driving).map(|q| q.1)));
        for i in 0..4 {
            f.push(opt(r.and_then(|r| r.quality.finals).map(|m| m[i])));
        }
        f.push(opt(r.map(|r| r.sim_time_s)));
        f.push(self.wall_s.to_string());
        f.push(self.failure.clone());
        let e = r.and_then(|r| r.first_event.as_ref());
        f.push(opt(e.map(|e| e.step)));
        f.push(opt(e.map(|e| e.kind.name())));
        f.push(opt(e.map(|e| format!("f{}", e.pad))));
        f.push(opt(e.map(|e| e.force_n)));
        f.push(opt(e.map(|e| e.band_n[0])));
        f.push(opt(e.map(|e| e.band_n[1])));
        f.push(opt(e.map(|e| e.margin_deg)));
        f.push(opt(e
            .and_then(|e| e.imperfection)
            .map(|(k, v)| format!("{} {v}", k.name()))));
        f
    }
}

/// `runs.csv` could not be read back.
#[derive(Debug, Error)]
pub enum RowsError {
    /// The file cannot be opened or read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Not this campaign's CSV, or a malformed row.
    #[error("{path}:{line}: {problem}")]
    Bad {
        /// The file.
        path: String,
        /// 1-based line.
        line: u64,
        /// What is wrong.
        problem: String,
    },
}

/// The `first_event_*` columns from column `o` on (all empty = none).
fn parse_first_event(rec: &csv::StringRecord, o: usize) -> Result<Option<FirstEvent>, String> {
    let get = |i: usize| rec.get(o + i).unwrap_or("");
    if get(0).is_empty() {
        return Ok(None);
    }
    let num = |i: usize, name: &str| -> Result<f64, String> {
        get(i)
            .parse::<f64>()
            .map_err(|_| format!("{name} `{}` is not a number", get(i)))
    };
    let step = get(0)
        .parse()
        .map_err(|_| format!("first_event_step `{}` is not a step", get(0)))?;
    let kind = FirstEventKind::parse(get(1))
        .ok_or_else(|| format!("first_event `{}` is not a known event", get(1)))?;
    let pad = match get(2) {
        "f1" => 1,
        "f2" => 2,
        s => return Err(format!("first_event_pad `{s}` is not f1/f2")),
    };
    let imperfection = match get(7) {
        "" => None,
        s => {
            let (name, counts) = s
                .split_once(' ')
                .ok_or_else(|| format!("first_event_imperfection `{s}` is not NAME COUNTS"))?;
            let k = Imperfection::parse(name)
                .ok_or_else(|| format!("first_event_imperfection `{name}` is not known"))?;
            let v = counts
                .parse::<f64>()
                .map_err(|_| format!("first_event_imperfection `{counts}` is not a number"))?;
            Some((k, v))
        }
    };
    Ok(Some(FirstEvent {
        step,
        kind,
        pad,
        force_n: num(3, "first_event_force_n")?,
        band_n: [
            num(4, "first_event_band_min_n")?,
            num(5, "first_event_band_max_n")?,
        ],
        margin_deg: num(6, "first_event_margin_deg")?,
        imperfection,
    }))
}

fn parse_row(rec: &csv::StringRecord, n_values: usize) -> Result<RunRow, String> {
    let get = |i: usize| rec.get(i).unwrap_or("");
    let num = |i: usize, name: &str| -> Result<Option<f64>, String> {
        let s = get(i);
        if s.is_empty() {
            return Ok(None);
        }
        s.parse::<f64>()
            .map(Some)
            .map_err(|_| format!("{name} `{s}` is not a number"))
    };
    let flag = |i: usize, name: &str| -> Result<bool, String> {
        match get(i) {
            "true" => Ok(true),
            "false" => Ok(false),
            s => Err(format!("{name} `{s}` is not true/false")),
        }
    };
    let run = get(0)
        .parse()
        .map_err(|_| format!("run `{}` is not an index", get(0)))?;
    let seed = get(1)
        .parse()
        .map_err(|_| format!("seed `{}` is not a seed", get(1)))?;
    let values = (0..n_values).map(|i| get(2 + i).to_owned()).collect();
    let o = 2 + n_values;
    let status = RunStatus::parse(get(o))
        .ok_or_else(|| format!("status `{}` is not ok/invalid/error", get(o)))?;
    let met = flag(o + 3, "expected_met")?;
    let result = if status == RunStatus::Ok {
        let steps = get(o + 4)
            .parse()
            .map_err(|_| format!("steps `{}` is not a count", get(o + 4)))?;
        let qc = match (num(o + 5, "qc_initial")?, num(o + 6, "qc_final")?) {
            (Some(a), Some(b)) => Some((a, b)),
            _ => None,
        };
        let driving = match (
            num(o + 9, "quality_initial")?,
            num(o + 10, "quality_final")?,
        ) {
            (Some(a), Some(b)) => Some((a, b)),
            _ => None,
        };
        let mut finals = [0.0; 4];
        let mut have = 0;
        for (i, name) in OUTCOME_COLUMNS[11..15].iter().enumerate() {
            if let Some(v) = num(o + 11 + i, name)? {
                finals[i] = v;
                have += 1;
            }
        }
        Some(RunResult {
            stop_reason: get(o + 1).to_owned(),
            object_dropped: flag(o + 2, "object_dropped")?,
            expected_met: met,
            steps,
            qc,
            quality: QualityOutcome {
                measure: get(o + 8).to_owned(),
                driving,
                finals: (have == 4).then_some(finals),
            },
            sim_time_s: num(o + 15, "sim_time_s")?.unwrap_or(0.0),
            unmet: get(o + 17)
                .split("; ")
                .filter(|f| !f.is_empty())
                .map(|f| {
                    Unmet::parse(f)
                        .ok_or_else(|| format!("failure `{f}` is not an unmet expectation"))
                })
                .collect::<Result<_, _>>()?,
            first_event: parse_first_event(rec, o + 18)?,
        })
    } else {
        None
    };
    Ok(RunRow {
        run,
        seed,
        values,
        status,
        result,
        wall_s: num(o + 16, "wall_s")?.unwrap_or(0.0),
        failure: get(o + 17).to_owned(),
    })
}

/// Read the rows of a `runs.csv` whose header must be `expected_header`. A last line cut
/// short (a campaign killed while writing) is dropped, and reported as `truncated`.
pub fn read_rows(
    path: &Path,
    expected_header: &[String],
) -> Result<(Vec<RunRow>, bool), RowsError> {
    let name = path.display().to_string();
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_string(&mut text))
        .map_err(|source| RowsError::Io {
            path: name.clone(),
            source,
        })?;
    let bad = |line: u64, problem: String| RowsError::Bad {
        path: name.clone(),
        line,
        problem,
    };
    let mut truncated = false;
    if !text.is_empty() && !text.ends_with('\n') {
        // Every row is written with its newline; an unterminated tail is a cut-off write.
        let cut = text.rfind('\n').map_or(0, |i| i + 1);
        text.truncate(cut);
        truncated = true;
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let found: Vec<String> = reader
        .headers()
        .map_err(|e| bad(1, e.to_string()))?
        .iter()
        .map(str::to_owned)
        .collect();
    if found != expected_header {
        return Err(bad(
            1,
            format!(
                "the header is not this campaign's: expected `{}`, found `{}`",
                expected_header.join(","),
                found.join(",")
            ),
        ));
    }
    let n_values = expected_header.len() - 2 - OUTCOME_COLUMNS.len();
    let mut rows = Vec::new();
    for (i, rec) in reader.records().enumerate() {
        let line = i as u64 + 2;
        let rec = rec.map_err(|e| bad(line, e.to_string()))?;
        rows.push(parse_row(&rec, n_values).map_err(|p| bad(line, p))?);
    }
    Ok((rows, truncated))
}

/// Write `rows` (sorted by run index) with `header` to `path`, replacing it atomically.
pub fn write_rows(path: &Path, header: &[String], rows: &[RunRow]) -> std::io::Result<()> {
    let tmp = path.with_extension("csv.tmp");
    {
        let mut w = csv::Writer::from_writer(std::io::BufWriter::new(std::fs::File::create(&tmp)?));
        w.write_record(header).map_err(std::io::Error::other)?;
        for r in rows {
            w.write_record(r.fields()).map_err(std::io::Error::other)?;
        }
        let mut inner = w
            .into_inner()
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        inner.flush()?;
        inner.get_ref().sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// Appends rows to `runs.csv` as runs finish, flushing each, so that an interrupted campaign
/// keeps every finished row.
pub struct RowAppender {
    writer: csv::Writer<std::fs::File>,
}

impl RowAppender {
    /// Open `path` for appending; a new or empty file gets `header` first.
    pub fn open(path: &Path, header: &[String]) -> std::io::Result<RowAppender> {
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)?;
        let empty = file.metadata()?.len() == 0;
        let mut writer = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(file);
        if empty {
            writer.write_record(header).map_err(std::io::Error::other)?;
            writer.flush()?;
        }
        Ok(RowAppender { writer })
    }

    /// Append one row and flush it to the file.
    pub fn append(&mut self, row: &RunRow) -> std::io::Result<()> {
        self.writer
            .write_record(row.fields())
            .map_err(std::io::Error::other)?;
        self.writer.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(run: u64) -> RunRow {
        RunRow {
            run,
            seed: 12345678901234567890,
            values: vec!["0.1".into(), "a, \"quoted\" value".into()],
            status: RunStatus::Ok,
            result: Some(RunResult {
                stop_reason: "quality_worsened".into(),
                object_dropped: false,
                expected_met: true,
                steps: 17,
                qc: Some((0.0421337, 1.0 / 3.0)),
                quality: QualityOutcome {
                    measure: "manipulability".into(),
                    driving: Some((0.5, 0.1 + 0.2)),
                    finals: Some([0.04, 1.0 / 7.0, 0.1 + 0.2, 0.25]),
                },
                sim_time_s: 25.05,
                unmet: Vec::new(),
                first_event: None,
            }),
            wall_s: 0.5,
            failure: String::new(),
        }
    }

    #[test]
    fn rows_round_trip_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("runs.csv");
        let h = header(&["x".into(), "y".into()]);
        let mut invalid = row(1);
        invalid.status = RunStatus::Invalid;
        invalid.result = None;
        invalid.failure = "run 1: bad\nmass".into();
        let mut unmet = row(2);
        if let Some(r) = unmet.result.as_mut() {
            r.expected_met = false;
            r.unmet = crate::scenario::unmet_examples();
            let sentences: Vec<String> = r.unmet.iter().map(Unmet::to_string).collect();
            unmet.failure = sentences.join("; ");
            r.first_event = Some(FirstEvent {
                step: 4,
                kind: FirstEventKind::ForceBelowBand,
                pad: 2,
                force_n: 0.1 + 0.2,
                band_n: [3.0, 5.0],
                margin_deg: -1.0 / 7.0,
                imperfection: Some((Imperfection::DeadCells, 1234.5678)),
            });
        }
        let rows = vec![row(0), invalid, unmet];
        write_rows(&p, &h, &rows).unwrap();
        let (back, truncated) = read_rows(&p, &h).unwrap();
        assert!(!truncated);
        assert_eq!(back, rows);
    }

    #[test]
    fn a_cut_off_last_row_is_dropped_and_a_foreign_header_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("runs.csv");
        let h = header(&["x".into(), "y".into()]);
        let mut a = RowAppender::open(&p, &h).unwrap();
        a.append(&row(0)).unwrap();
        a.append(&row(1)).unwrap();
        drop(a);
        let text = std::fs::read_to_string(&p).unwrap();
        std::fs::write(&p, &text[..text.len() - 5]).unwrap();
        let (back, truncated) = read_rows(&p, &h).unwrap();
        assert!(truncated);
        assert_eq!(back, vec![row(0)]);
        let err = read_rows(&p, &header(&["z".into()])).unwrap_err();
        assert!(err.to_string().contains("header"), "{err}");
    }
}
