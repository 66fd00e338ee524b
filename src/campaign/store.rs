//! A campaign's output folder: `runs.csv` (one row per run, written in run order as runs
//! finish), `report.json`, and `campaign.json` (the [`Manifest`]: which campaign, shard and
//! backend the rows belong to, so that a resume and a merge refuse rows of another campaign).
//! Opening a folder resumes it; a merge combines the folders of a campaign's shards.

use super::report::{Report, Throughput};
use super::row::{RowAppender, RowsError, RunRow, read_rows, write_rows};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The manifest's file name.
pub const MANIFEST: &str = "campaign.json";
/// The rows' file name.
pub const ROWS: &str = "runs.csv";
/// The report's file name.
pub const REPORT: &str = "report.json";

/// One shard: the runs with run % count == index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// I.
    pub index: u64,
    /// N.
    pub count: u64,
}

impl Shard {
    /// Parse `I/N` with I < N.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not I/N (e.g. 0/4)"))?;
        let index: u64 = i
            .trim()
            .parse()
            .map_err(|_| format!("`{i}` in `{s}` is not a shard index"))?;
        let count: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("`{n}` in `{s}` is not a shard count"))?;
        if count == 0 || index >= count {
            return Err(format!("shard {index}/{count}: needs 0 <= I < N"));
        }
        Ok(Shard { index, count })
    }

    /// Run `run` belongs to this shard (every run does to no shard).
    pub fn holds(shard: Option<Shard>, run: u64) -> bool {
        shard.is_none_or(|s| run % s.count == s.index)
    }
}

/// `DIR/campaign.json`: what the rows in DIR belong to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The campaign's name.
    pub campaign: String,
    /// The campaign file, as given.
    pub campaign_file: String,
    /// The base scenario's name.
    pub scenario: String,
    /// The backend's name.
    pub backend: String,
    /// The shard, or none for all runs.
    pub shard: Option<Shard>,
    /// The header of `runs.csv`.
    pub columns: Vec<String>,
    /// The campaign's fingerprint ([`super::fingerprint`]).
    pub fingerprint: serde_json::Value,
    /// `[report] grid` of the campaign: the two varied paths of the heat map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid: Option<[String; 2]>,
}

impl Manifest {
    /// The varied paths: the columns between `run`, `seed` and the outcome.
    pub fn varied_paths(&self) -> Vec<String> {
        let n = self.columns.len();
        self.columns[2..n - super::row::OUTCOME_COLUMNS.len()].to_vec()
    }
}

/// Why an output folder cannot be used.
#[derive(Debug, Error)]
pub enum StoreError {
    /// A file or folder cannot be read.
    #[error("{path}: {detail}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        detail: String,
    },
    /// A file or folder cannot be written.
    #[error("{path}: cannot {what}: {detail}")]
    Write {
        /// The file or folder.
        path: String,
        /// "write" or "create the output folder".
        what: &'static str,
        /// Why.
        detail: String,
    },
    /// `runs.csv` exists where a new campaign (or a merge) was to start.
    #[error("{path} exists: {hint}")]
    Exists {
        /// The rows' file.
        path: String,
        /// What to do instead.
        hint: &'static str,
    },
    /// The folder holds the rows of another campaign, shard or backend.
    #[error(
        "{dir}: the rows there belong to another campaign, shard or backend ({campaign}, shard {shard}, {backend}); choose another --out"
    )]
    Foreign {
        /// The folder.
        dir: String,
        /// Its campaign.
        campaign: String,
        /// Its shard (`I/N` or `all`).
        shard: String,
        /// Its backend.
        backend: String,
    },
    /// Folders to merge hold different campaigns or backends.
    #[error("{first} and {other} hold different campaigns or backends ({which})")]
    Mixed {
        /// The first folder.
        first: String,
        /// The folder that differs.
        other: String,
        /// Both campaigns and backends: `A on sim vs B on sdh2`.
        which: String,
    },
    /// `runs.csv` cannot be read back.
    #[error(transparent)]
    Rows(#[from] RowsError),
    /// One run appears twice with different outcomes.
    #[error("{origin}: run {run} appears twice with different outcomes")]
    Duplicate {
        /// Where the rows came from.
        origin: String,
        /// The run.
        run: u64,
    },
}

fn cannot_write(path: &Path, e: impl std::fmt::Display) -> StoreError {
    StoreError::Write {
        path: path.display().to_string(),
        what: "write",
        detail: e.to_string(),
    }
}

fn create_dir(dir: &Path) -> Result<(), StoreError> {
    std::fs::create_dir_all(dir).map_err(|e| StoreError::Write {
        path: dir.display().to_string(),
        what: "create the output folder",
        detail: e.to_string(),
    })
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, StoreError> {
    let read = |detail: String| StoreError::Read {
        path: path.display().to_string(),
        detail,
    };
    let text = std::fs::read_to_string(path).map_err(|e| read(format!("cannot read: {e}")))?;
    serde_json::from_str(&text).map_err(|e| read(e.to_string()))
}

fn write_json<T: Serialize>(path: &Path, v: &T) -> Result<(), StoreError> {
    let text = serde_json::to_string_pretty(v).map_err(|e| cannot_write(path, e))?;
    std::fs::write(path, text + "\n").map_err(|e| cannot_write(path, e))
}

fn read_rows_of(path: &Path, columns: &[String]) -> Result<(Vec<RunRow>, bool), StoreError> {
    Ok(read_rows(path, columns)?)
}

/// Sorted by run index; a run that appears twice must be the same row but for `wall_s`.
fn dedup(mut rows: Vec<RunRow>, origin: &str) -> Result<Vec<RunRow>, StoreError> {
    rows.sort_by_key(|r| r.run);
    let mut out: Vec<RunRow> = Vec::with_capacity(rows.len());
    for r in rows {
        match out.last() {
            Some(prev) if prev.run == r.run => {
                let same = RunRow {
                    wall_s: prev.wall_s,
                    ..r.clone()
                } == *prev;
                if !same {
                    return Err(StoreError::Duplicate {
                        origin: origin.to_owned(),
                        run: r.run,
                    });
                }
            }
            _ => out.push(r),
        }
    }
    Ok(out)
}

/// Write `runs.csv` and `report.json` into `dir`; the paths written.
pub fn write_outputs(
    dir: &Path,
    manifest: &Manifest,
    rows: &[RunRow],
    report: &Report,
) -> Result<[PathBuf; 2], StoreError> {
    let rows_path = dir.join(ROWS);
    write_rows(&rows_path, &manifest.columns, rows).map_err(|e| cannot_write(&rows_path, e))?;
    write_json(&dir.join(REPORT), report)?;
    Ok([rows_path, dir.join(REPORT)])
}

/// An output folder opened for a campaign (new, or resumed).
#[derive(Debug)]
pub struct Store {
    dir: PathBuf,
    manifest: Manifest,
    done: Vec<RunRow>,
}

/// What opening a folder found.
#[derive(Debug)]
pub struct Opened {
    /// The store.
    pub store: Store,
    /// A last row of `runs.csv` was cut off and dropped (that run is carried out again).
    pub truncated: bool,
}

impl Store {
    /// Open `dir` for the campaign `manifest` describes: create it, or with `resume` take the
    /// rows already there (refusing another campaign's, shard's or backend's) and rewrite
    /// them without a cut-off tail; then write the manifest.
    pub fn open(dir: &Path, manifest: Manifest, resume: bool) -> Result<Opened, StoreError> {
        create_dir(dir)?;
        let rows_path = dir.join(ROWS);
        let manifest_path = dir.join(MANIFEST);
        let mut done: Vec<RunRow> = Vec::new();
        let mut truncated = false;
        if rows_path.exists() {
            if !resume {
                return Err(StoreError::Exists {
                    path: rows_path.display().to_string(),
                    hint: "pass --resume to continue that campaign, or choose another --out",
                });
            }
            let old: Manifest = read_json(&manifest_path)?;
            if old.fingerprint != manifest.fingerprint
                || old.shard != manifest.shard
                || old.backend != manifest.backend
            {
                return Err(StoreError::Foreign {
                    dir: dir.display().to_string(),
                    campaign: old.campaign,
                    shard: old
                        .shard
                        .map_or_else(|| "all".to_owned(), |s| format!("{}/{}", s.index, s.count)),
                    backend: old.backend,
                });
            }
            let (rows, cut) = read_rows_of(&rows_path, &manifest.columns)?;
            truncated = cut;
            done = dedup(rows, &rows_path.display().to_string())?;
            // Rewrite without a cut-off tail before appending.
            write_rows(&rows_path, &manifest.columns, &done)
                .map_err(|e| cannot_write(&rows_path, e))?;
        }
        write_json(&manifest_path, &manifest)?;
        Ok(Opened {
            store: Store {
                dir: dir.to_owned(),
                manifest,
                done,
            },
            truncated,
        })
    }

    /// The manifest.
    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    /// The rows file.
    pub fn rows_path(&self) -> PathBuf {
        self.dir.join(ROWS)
    }

    /// The runs already in the folder when it was opened.
    pub fn done(&self) -> &[RunRow] {
        &self.done
    }

    /// Of runs `0..runs`, those of this folder's shard that it does not hold yet.
    pub fn todo(&self, runs: u64) -> Vec<u64> {
        let done: BTreeSet<u64> = self.done.iter().map(|r| r.run).collect();
        (0..runs)
            .filter(|&r| Shard::holds(self.manifest.shard, r) && !done.contains(&r))
            .collect()
    }

    /// A writer that appends rows to `runs.csv` in the order of `todo`.
    pub fn appender<'a>(&self, todo: &'a [u64]) -> Result<InOrder<'a>, StoreError> {
        let path = self.rows_path();
        Ok(InOrder {
            rows: RowAppender::open(&path, &self.manifest.columns)
                .map_err(|e| cannot_write(&path, e))?,
            order: todo,
            next: 0,
            waiting: BTreeMap::new(),
        })
    }

    /// Read every row back (in run order, each run once).
    pub fn rows(&self) -> Result<Vec<RunRow>, StoreError> {
        let path = self.rows_path();
        let (rows, _) = read_rows_of(&path, &self.manifest.columns)?;
        dedup(rows, &path.display().to_string())
    }

    /// Write the rows and their report; the paths written.
    pub fn write(&self, rows: &[RunRow], report: &Report) -> Result<[PathBuf; 2], StoreError> {
        write_outputs(&self.dir, &self.manifest, rows, report)
    }
}

/// Appends rows to `runs.csv` in run order: a row that finishes before an earlier run waits
/// in memory until that run's row is written (at most `jobs - 1` rows wait).
pub struct InOrder<'a> {
    rows: RowAppender,
    order: &'a [u64],
    next: usize,
    waiting: BTreeMap<u64, RunRow>,
}

impl InOrder<'_> {
    /// Take a finished row; write it and every waiting row whose turn has come.
    pub fn push(&mut self, row: RunRow) -> std::io::Result<()> {
        self.waiting.insert(row.run, row);
        while let Some(row) = self
            .order
            .get(self.next)
            .and_then(|r| self.waiting.remove(r))
        {
            self.rows.append(&row)?;
            self.next += 1;
        }
        Ok(())
    }

    /// Write the rows still waiting for an earlier run that never came (interrupted, failed).
    pub fn flush_waiting(&mut self) -> std::io::Result<()> {
        for (_, row) in std::mem::take(&mut self.waiting) {
            self.rows.append(&row)?;
        }
        Ok(())
    }
}

/// The merge of shard folders.
#[derive(Debug)]
pub struct Merged {
    /// The merged folder's manifest (no shard).
    pub manifest: Manifest,
    /// Every run once, in run order.
    pub rows: Vec<RunRow>,
    /// Their report.
    pub report: Report,
    /// `runs.csv` and `report.json` of the merged folder.
    pub files: [PathBuf; 2],
    /// Warnings and notes for the user, in the order they arose.
    pub notes: Vec<String>,
}

/// Merge the output folders `dirs` of a campaign's shards into `out` (which must hold no
/// `runs.csv`): rows, report, manifest.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Merged, StoreError> {
    let mut manifests: Vec<(PathBuf, Manifest)> = Vec::new();
    for d in dirs {
        manifests.push((d.clone(), read_json(&d.join(MANIFEST))?));
    }
    let Some((first_dir, first)) = manifests.first() else {
        return Err(StoreError::Read {
            path: out.display().to_string(),
            detail: "no shard folders to merge".to_owned(),
        });
    };
    for (d, mf) in &manifests[1..] {
        if mf.fingerprint != first.fingerprint || mf.backend != first.backend {
            return Err(StoreError::Mixed {
                first: first_dir.display().to_string(),
                other: d.display().to_string(),
                which: format!(
                    "{} on {} vs {} on {}",
                    first.campaign, first.backend, mf.campaign, mf.backend
                ),
            });
        }
    }
    let mut notes = Vec::new();
    let mut rows = Vec::new();
    let mut elapsed_s = 0.0;
    let mut executed = 0;
    let mut jobs = 1;
    let mut rss: Option<f64> = None;
    for (d, _) in &manifests {
        let (r, truncated) = read_rows_of(&d.join(ROWS), &first.columns)?;
        if truncated {
            notes.push(format!(
                "{}: dropped a last row that was cut off",
                d.join(ROWS).display()
            ));
        }
        rows.extend(r);
        if let Ok(rep) = read_json::<Report>(&d.join(REPORT)) {
            elapsed_s += rep.throughput.elapsed_s;
            executed += rep.throughput.runs_executed;
            jobs = jobs.max(rep.throughput.jobs);
            rss = match (rss, rep.throughput.peak_rss_mib) {
                (Some(a), Some(b)) => Some(a.max(b)),
                (a, b) => a.or(b),
            };
        }
    }
    let rows = dedup(rows, "the merged folders")?;
    let out_rows = out.join(ROWS);
    if out_rows.exists() {
        return Err(StoreError::Exists {
            path: out_rows.display().to_string(),
            hint: "choose an empty --out for the merge",
        });
    }
    create_dir(out)?;
    let runs = first
        .fingerprint
        .get("runs")
        .and_then(serde_json::Value::as_u64)
        .unwrap_or(rows.len() as u64);
    let min_rate = first
        .fingerprint
        .get("min_success_rate")
        .and_then(serde_json::Value::as_f64);
    if (rows.len() as u64) < runs {
        let present: BTreeSet<u64> = rows.iter().map(|r| r.run).collect();
        let missing: Vec<u64> = (0..runs).filter(|r| !present.contains(r)).collect();
        notes.push(format!(
            "warning: {} of {runs} runs are missing (first: {:?}); the report covers the rows present",
            missing.len(),
            &missing[..missing.len().min(10)]
        ));
    }
    let throughput = Throughput::new(executed, elapsed_s, jobs, rss);
    let report = Report::new(
        &first.campaign,
        &first.scenario,
        &first.backend,
        runs,
        min_rate,
        &rows,
        throughput,
    );
    let manifest = Manifest {
        shard: None,
        ..first.clone()
    };
    write_json(&out.join(MANIFEST), &manifest)?;
    let files = write_outputs(out, &manifest, &rows, &report)?;
    let shard_counts: BTreeMap<u64, usize> = manifests
        .iter()
        .filter_map(|(_, mf)| mf.shard.map(|s| s.count))
        .fold(BTreeMap::new(), |mut m, n| {
            *m.entry(n).or_insert(0) += 1;
            m
        });
    if shard_counts.len() > 1 {
        notes.push(format!(
            "note: the folders come from different shard counts ({shard_counts:?})"
        ));
    }
    Ok(Merged {
        manifest,
        rows,
        report,
        files,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_hold_their_runs() {
        let s = Shard::parse("1/4").ok();
        assert_eq!(s, Some(Shard { index: 1, count: 4 }));
        assert!(Shard::holds(s, 5) && !Shard::holds(s, 6));
        assert!(Shard::holds(None, 6));
        assert!(Shard::parse("4/4").is_err());
        assert!(Shard::parse("x").is_err());
    }
}
