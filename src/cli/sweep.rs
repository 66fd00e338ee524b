//! `sdh2 sweep`: run a campaign (in parallel, or one shard of it), resume it, merge shards.
//!
//! Output folder: `runs.csv` (one row per run, written in run order as runs finish),
//! `report.json`, the figures,
//! and `campaign.json`, which says which campaign, shard and backend the rows belong to so
//! that `--resume` and `sweep merge` refuse rows of another campaign.

use super::backends::HardwareArgs;
use super::backends::{Sdh2Factory, SimFactory};
use super::{CliError, EXIT_BACKEND, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK};
use crate::backend::BackendKind;
use crate::campaign::{
    BackendFactory, Campaign, Halt, Report, RowAppender, RunRow, RunStatus, Throughput,
    execute_runs, fingerprint, header, peak_rss_mib, read_rows, write_rows,
};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// `sdh2 sweep` arguments.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// `merge`: combine shard outputs.
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The campaign file (TOML).
    #[arg(required = true)]
    pub campaign: Option<PathBuf>,
    /// Output folder (runs.csv, report.json, figures).
    #[arg(long, value_name = "DIR", required = true)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores). The hardware backend always runs one at a time.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub jobs: Option<u16>,
    /// Run only the rows with run % N == I (one shard of an array job), written as I/N.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Plan this many runs instead of the file's `runs` (run i draws the same conditions
    /// whatever the count, so `--runs 20` previews the first 20 rows of the full campaign).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub runs: Option<u64>,
    /// Skip the runs already in DIR/runs.csv and carry out the rest.
    #[arg(long)]
    pub resume: bool,
    /// Carry out run RUN alone: write DIR/run-RUN.toml (the base scenario with `[set]`, that
    /// run's draws and its seed), run it and print its row. `sdh2 run DIR/run-RUN.toml`
    /// then reproduces the row.
    #[arg(long, value_name = "RUN", conflicts_with_all = ["shard", "resume"])]
    pub only: Option<u64>,
    /// Backend of every run.
    #[arg(long, value_enum, default_value = "sim")]
    pub backend: BackendKind,
    /// How to reach the real hand (`--backend sdh2`); every run is a new connection.
    #[command(flatten, next_help_heading = "Real hand (--backend sdh2)")]
    pub hardware: HardwareArgs,
}

/// `sdh2 sweep` subcommands.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Merge the output folders of a campaign's shards into one.
    Merge(MergeArgs),
}

/// `sdh2 sweep merge` arguments.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Shard output folders.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// The merged output folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// One shard: rows with run % count == index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// I.
    pub index: u64,
    /// N.
    pub count: u64,
}

/// Parse `I/N` with I < N.
pub fn parse_shard(s: &str) -> Result<Shard, String> {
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

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::BadInput(e.to_string())
}

/// `DIR/campaign.json`: what the rows in DIR belong to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Manifest {
    campaign: String,
    campaign_file: String,
    scenario: String,
    backend: String,
    shard: Option<Shard>,
    columns: Vec<String>,
    fingerprint: serde_json::Value,
    /// `[report] grid` of the campaign: the two varied paths of the heat map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    grid: Option<[String; 2]>,
}

const MANIFEST: &str = "campaign.json";
const ROWS: &str = "runs.csv";
const REPORT: &str = "report.json";

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| bad(format!("{}: cannot read: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| bad(format!("{}: {e}", path.display())))
}

fn write_json<T: Serialize>(path: &Path, v: &T) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(v).map_err(bad)?;
    std::fs::write(path, text + "\n")
        .map_err(|e| bad(format!("{}: cannot write: {e}", path.display())))
}

/// Sorted by run index; a run that appears twice must be the same row but for `wall_s`.
fn dedup(mut rows: Vec<RunRow>, origin: &str) -> Result<Vec<RunRow>, CliError> {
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
                    return Err(bad(format!(
                        "{origin}: run {} appears twice with different outcomes",
                        r.run
                    )));
                }
            }
            _ => out.push(r),
        }
    }
    Ok(out)
}

fn write_outputs(
    dir: &Path,
    manifest: &Manifest,
    rows: &[RunRow],
    report: &Report,
) -> Result<Vec<PathBuf>, CliError> {
    let rows_path = dir.join(ROWS);
    write_rows(&rows_path, &manifest.columns, rows)
        .map_err(|e| bad(format!("{}: cannot write: {e}", rows_path.display())))?;
    write_json(&dir.join(REPORT), report)?;
    let paths: Vec<String> = manifest.columns
        [2..manifest.columns.len() - crate::campaign::OUTCOME_COLUMNS.len()]
        .to_vec();
    let figures =
        crate::plot::write_campaign_figures(rows, &paths, dir, &manifest.campaign).map_err(bad)?;
    let mut files = vec![rows_path, dir.join(REPORT)];
    files.extend(figures);
    if let Some([x, y]) = &manifest.grid {
        let column = |p: &String| paths.iter().position(|q| q == p);
        if let (Some(i), Some(j)) = (column(x), column(y)) {
            files.push(
                crate::plot::write_grid_figure(rows, (i, x), (j, y), dir, &manifest.campaign)
                    .map_err(bad)?,
            );
        }
    }
    Ok(files)
}

fn print_outputs(report: &Report, files: &[PathBuf]) {
    print!("{}", report.human());
    for f in files {
        println!("  output:  {}", f.display());
    }
}

fn verdict(report: &Report) -> u8 {
    if report.error > 0 {
        EXIT_BACKEND
    } else if report.below_threshold() {
        EXIT_FAILED
    } else {
        EXIT_OK
    }
}

/// Run `sdh2 sweep` (or `sweep merge`); returns the exit status.
pub fn execute(args: &SweepArgs, cancel: Arc<AtomicBool>) -> Result<u8, CliError> {
    if let Some(SweepCommand::Merge(m)) = &args.command {
        return merge(m);
    }
    let (Some(campaign_path), Some(dir)) = (&args.campaign, &args.out) else {
        return Err(bad("sdh2 sweep needs CAMPAIGN.toml and --out DIR"));
    };
    let mut campaign = Campaign::load(campaign_path).map_err(bad)?;
    if let Some(n) = args.runs {
        campaign.runs = n;
    }
    let base = crate::campaign::base_scenario(&campaign).map_err(bad)?;
    let factory: Box<dyn BackendFactory> = match args.backend {
        BackendKind::Sim => Box::new(SimFactory),
        BackendKind::Sdh2 => Box::new(Sdh2Factory {
            config: args.hardware.options().validate().map_err(bad)?,
        }),
    };
    if args.backend == BackendKind::Sdh2 {
        // The world of a real or virtual hand is not the client's to change.
        let world = campaign
            .set
            .iter()
            .map(|(p, _)| p.to_string())
            .chain(campaign.vary.iter().map(|v| v.path.to_string()))
            .find(|p| p.starts_with("world."));
        if let Some(p) = world {
            return Err(bad(format!(
                "{}: the campaign changes `{p}`, which the sdh2 backend cannot apply (the world is the hand's, or the emulator's `--scenario`); vary controller or control fields only",
                campaign_path.display()
            )));
        }
    }
    let paths: Vec<String> = campaign.vary.iter().map(|v| v.path.to_string()).collect();
    if let Some(run) = args.only {
        return only(&campaign, campaign_path, dir, run, factory.as_ref(), &paths);
    }
    let manifest = Manifest {
        campaign: campaign.name.clone(),
        campaign_file: campaign_path.display().to_string(),
        scenario: base.name.clone(),
        backend: factory.name().to_owned(),
        shard: args.shard,
        columns: header(&paths),
        fingerprint: fingerprint(&campaign),
        grid: campaign.grid.clone(),
    };
    std::fs::create_dir_all(dir).map_err(|e| {
        bad(format!(
            "{}: cannot create the output folder: {e}",
            dir.display()
        ))
    })?;
    let rows_path = dir.join(ROWS);
    let manifest_path = dir.join(MANIFEST);
    let mut done: Vec<RunRow> = Vec::new();
    if rows_path.exists() {
        if !args.resume {
            return Err(bad(format!(
                "{} exists: pass --resume to continue that campaign, or choose another --out",
                rows_path.display()
            )));
        }
        let old: Manifest = read_json(&manifest_path)?;
        if old.fingerprint != manifest.fingerprint
            || old.shard != manifest.shard
            || old.backend != manifest.backend
        {
            return Err(bad(format!(
                "{}: the rows there belong to another campaign, shard or backend ({}, shard {}, {}); choose another --out",
                dir.display(),
                old.campaign,
                old.shard
                    .map_or_else(|| "all".to_owned(), |s| format!("{}/{}", s.index, s.count)),
                old.backend
            )));
        }
        let (rows, truncated) = read_rows(&rows_path, &manifest.columns).map_err(bad)?;
        if truncated {
            eprintln!(
                "sdh2 sweep: {}: dropped a last row that was cut off; that run is carried out again",
                rows_path.display()
            );
        }
        done = dedup(rows, &rows_path.display().to_string())?;
        // Rewrite without a cut-off tail before appending.
        write_rows(&rows_path, &manifest.columns, &done)
            .map_err(|e| bad(format!("{}: cannot write: {e}", rows_path.display())))?;
    }
    write_json(&manifest_path, &manifest)?;
    let in_shard = |r: u64| args.shard.is_none_or(|s| r % s.count == s.index);
    let done_set: std::collections::BTreeSet<u64> = done.iter().map(|r| r.run).collect();
    let todo: Vec<u64> = (0..campaign.runs)
        .filter(|&r| in_shard(r) && !done_set.contains(&r))
        .collect();
    let planned = (0..campaign.runs).filter(|&r| in_shard(r)).count() as u64;
    let jobs = args.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    let jobs = if factory.parallel() { jobs } else { 1 };
    if !done.is_empty() {
        eprintln!(
            "sdh2 sweep: resuming: {} of {planned} runs already in {}, {} to go",
            done.len(),
            rows_path.display(),
            todo.len()
        );
    }

    let appender = Mutex::new(InOrder {
        rows: RowAppender::open(&rows_path, &manifest.columns)
            .map_err(|e| bad(format!("{}: cannot write: {e}", rows_path.display())))?,
        order: &todo,
        next: 0,
        waiting: BTreeMap::new(),
    });
    let write_error: Mutex<Option<String>> = Mutex::new(None);
    let failed = |e: String| {
        if let Ok(mut w) = write_error.lock() {
            w.get_or_insert(e);
        }
        cancel.store(true, Ordering::Relaxed);
    };
    let cannot_write = |e: std::io::Error| format!("{}: cannot write: {e}", rows_path.display());
    let bar = progress_bar(todo.len() as u64);
    let start = Instant::now();
    let on_row = |row: RunRow| {
        let result = appender
            .lock()
            .map_err(|_| "a writer thread failed".to_owned())
            .and_then(|mut a| a.push(row).map_err(cannot_write));
        if let Err(e) = result {
            failed(e);
        }
        bar.inc(1);
    };
    let halt = execute_runs(&campaign, &todo, factory.as_ref(), jobs, &cancel, &on_row)
        .map_err(|e| CliError::Backend(format!("cannot start {jobs} worker threads: {e}")))?;
    let elapsed_s = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    // Rows still waiting for an earlier run that never came (interrupted, failed).
    match appender.into_inner() {
        Ok(mut a) => {
            if let Err(e) = a.flush_waiting() {
                failed(cannot_write(e));
            }
        }
        Err(_) => failed("a writer thread failed".to_owned()),
    }
    if let Some(e) = write_error.into_inner().ok().flatten() {
        return Err(bad(e));
    }

    let (rows, _) = read_rows(&rows_path, &manifest.columns).map_err(bad)?;
    let rows = dedup(rows, &rows_path.display().to_string())?;
    let executed = rows.len().saturating_sub(done.len()) as u64;
    let throughput = Throughput::new(executed, elapsed_s, jobs, peak_rss_mib());
    let report = Report::new(
        &campaign.name,
        &base.name,
        factory.name(),
        planned,
        campaign.min_success_rate,
        &rows,
        throughput,
    );
    let files = write_outputs(dir, &manifest, &rows, &report)?;
    print_outputs(&report, &files);
    match halt {
        Halt::Completed => Ok(verdict(&report)),
        Halt::Interrupted => {
            eprintln!(
                "sdh2 sweep: interrupted with {} of {planned} runs done; every finished row is in {}; run again with --resume to finish",
                rows.len(),
                rows_path.display()
            );
            Ok(EXIT_INTERRUPTED)
        }
        Halt::BackendFailed => {
            let why = rows
                .iter()
                .rev()
                .find(|r| r.status == RunStatus::Error)
                .map_or_else(String::new, |r| r.failure.clone());
            Err(CliError::Backend(format!(
                "stopped after a backend failure ({} of {planned} runs done): {why}",
                rows.len()
            )))
        }
    }
}

/// `sdh2 sweep CAMPAIGN --only RUN --out DIR`.
fn only(
    campaign: &Campaign,
    campaign_path: &Path,
    dir: &Path,
    run: u64,
    factory: &dyn BackendFactory,
    paths: &[String],
) -> Result<u8, CliError> {
    if run >= campaign.runs {
        return Err(bad(format!(
            "--only {run}: {} plans runs 0..{} (use --runs to plan more)",
            campaign_path.display(),
            campaign.runs
        )));
    }
    let plan = crate::campaign::plan_run(campaign, run);
    let body = toml::to_string(&plan.table)
        .map_err(|e| bad(format!("run {run}: cannot write its scenario as TOML: {e}")))?;
    std::fs::create_dir_all(dir).map_err(|e| {
        bad(format!(
            "{}: cannot create the output folder: {e}",
            dir.display()
        ))
    })?;
    let file = dir.join(format!("run-{run}.toml"));
    let drawn: Vec<String> = campaign
        .vary
        .iter()
        .zip(&plan.values)
        .map(|(v, x)| format!("#   {} = {}", v.path, crate::campaign::format_value(x)))
        .collect();
    let text = format!(
        "# Run {run} of campaign `{}` ({}): its base scenario {} with the campaign's [set],\n# this run's draws and its seed {}:\n{}\n# Reproduce: sdh2 run {} --save run.rrd\n\n{body}",
        campaign.name,
        campaign_path.display(),
        campaign.scenario_path.display(),
        plan.seed,
        drawn.join("\n"),
        file.display(),
    );
    std::fs::write(&file, text)
        .map_err(|e| bad(format!("{}: cannot write: {e}", file.display())))?;
    let (row, _) = crate::campaign::execute_run(campaign, run, factory);
    let mut w = csv::Writer::from_writer(std::io::stdout());
    w.write_record(header(paths))
        .and_then(|()| w.write_record(row.fields()))
        .and_then(|()| w.flush().map_err(csv::Error::from))
        .map_err(|e| CliError::Backend(format!("cannot print the row: {e}")))?;
    println!("  scenario: {}", file.display());
    match row.status {
        RunStatus::Error => Err(CliError::Backend(row.failure)),
        RunStatus::Invalid => Err(bad(row.failure)),
        RunStatus::Ok if row.met() => Ok(EXIT_OK),
        RunStatus::Ok => Ok(EXIT_FAILED),
    }
}

/// Appends rows to `runs.csv` in run order: a row that finishes before an earlier run waits
/// in memory until that run's row is written (at most `jobs - 1` rows wait).
struct InOrder<'a> {
    rows: RowAppender,
    order: &'a [u64],
    next: usize,
    waiting: BTreeMap<u64, RunRow>,
}

impl InOrder<'_> {
    fn push(&mut self, row: RunRow) -> std::io::Result<()> {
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

    fn flush_waiting(&mut self) -> std::io::Result<()> {
        for (_, row) in std::mem::take(&mut self.waiting) {
            self.rows.append(&row)?;
        }
        Ok(())
    }
}

fn progress_bar(len: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} runs, {per_sec}, ETA {eta}",
    ) {
        bar.set_style(style);
    }
    bar
}

fn merge(m: &MergeArgs) -> Result<u8, CliError> {
    let mut manifests: Vec<(PathBuf, Manifest)> = Vec::new();
    for d in &m.dirs {
        manifests.push((d.clone(), read_json(&d.join(MANIFEST))?));
    }
    let (first_dir, first) = &manifests[0];
    for (d, mf) in &manifests[1..] {
        if mf.fingerprint != first.fingerprint || mf.backend != first.backend {
            return Err(bad(format!(
                "{} and {} hold different campaigns or backends ({} on {} vs {} on {})",
                first_dir.display(),
                d.display(),
                first.campaign,
                first.backend,
                mf.campaign,
                mf.backend
            )));
        }
    }
    let mut rows = Vec::new();
    let mut elapsed_s = 0.0;
    let mut executed = 0;
    let mut jobs = 1;
    let mut rss: Option<f64> = None;
    for (d, _) in &manifests {
        let (r, truncated) = read_rows(&d.join(ROWS), &first.columns).map_err(bad)?;
        if truncated {
            eprintln!(
                "sdh2 sweep merge: {}: dropped a last row that was cut off",
                d.join(ROWS).display()
            );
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
    let out_rows = m.out.join(ROWS);
    if out_rows.exists() {
        return Err(bad(format!(
            "{} exists: choose an empty --out for the merge",
            out_rows.display()
        )));
    }
    std::fs::create_dir_all(&m.out).map_err(|e| {
        bad(format!(
            "{}: cannot create the output folder: {e}",
            m.out.display()
        ))
    })?;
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
        let present: std::collections::BTreeSet<u64> = rows.iter().map(|r| r.run).collect();
        let missing: Vec<u64> = (0..runs).filter(|r| !present.contains(r)).collect();
        eprintln!(
            "sdh2 sweep merge: warning: {} of {runs} runs are missing (first: {:?}); the report covers the rows present",
            missing.len(),
            &missing[..missing.len().min(10)]
        );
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
    write_json(&m.out.join(MANIFEST), &manifest)?;
    let files = write_outputs(&m.out, &manifest, &rows, &report)?;
    print_outputs(&report, &files);
    let shard_counts: BTreeMap<u64, usize> = manifests
        .iter()
        .filter_map(|(_, mf)| mf.shard.map(|s| s.count))
        .fold(BTreeMap::new(), |mut m, n| {
            *m.entry(n).or_insert(0) += 1;
            m
        });
    if shard_counts.len() > 1 {
        eprintln!(
            "sdh2 sweep merge: note: the folders come from different shard counts ({shard_counts:?})"
        );
    }
    Ok(verdict(&report))
}
