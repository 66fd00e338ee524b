//! `sdh2 sweep`: run a campaign (in parallel, or one shard of it), resume it, merge shards.
//!
//! The output folder (`runs.csv`, `report.json`, `campaign.json`) is `campaign::Store`'s;
//! this command parses the flags, opens the backend, runs the campaign, adds the figures and
//! prints the report.

use super::backends::HardwareArgs;
use super::backends::{Sdh2Factory, SimFactory};
use super::{CliError, EXIT_BACKEND, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK};
use crate::backend::BackendKind;
use crate::campaign::{
    BackendFactory, Campaign, Halt, Manifest, Report, RunRow, RunStatus, Shard, Store, Throughput,
    execute_runs, fingerprint, header, peak_rss_mib,
};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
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

/// Parse `I/N` with I < N (the `--shard` flag).
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    Shard::parse(s)
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::BadInput(e.to_string())
}

/// The campaign's figures beside its rows; every output file, rows and report first.
fn with_figures(
    dir: &Path,
    manifest: &Manifest,
    rows: &[RunRow],
    written: [PathBuf; 2],
) -> Result<Vec<PathBuf>, CliError> {
    let paths = manifest.varied_paths();
    let figures =
        crate::plot::write_campaign_figures(rows, &paths, dir, &manifest.campaign).map_err(bad)?;
    let mut files = written.to_vec();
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
            config: args.hardware.config()?,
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
    let opened = Store::open(dir, manifest, args.resume).map_err(bad)?;
    let store = opened.store;
    let rows_path = store.rows_path();
    if opened.truncated {
        eprintln!(
            "sdh2 sweep: {}: dropped a last row that was cut off; that run is carried out again",
            rows_path.display()
        );
    }
    let todo = store.todo(campaign.runs);
    let planned = (0..campaign.runs)
        .filter(|&r| Shard::holds(args.shard, r))
        .count() as u64;
    let jobs = args.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    let jobs = if factory.parallel() { jobs } else { 1 };
    if !store.done().is_empty() {
        eprintln!(
            "sdh2 sweep: resuming: {} of {planned} runs already in {}, {} to go",
            store.done().len(),
            rows_path.display(),
            todo.len()
        );
    }

    let appender = Mutex::new(store.appender(&todo).map_err(bad)?);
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

    let rows = store.rows().map_err(bad)?;
    let executed = rows.len().saturating_sub(store.done().len()) as u64;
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
    let written = store.write(&rows, &report).map_err(bad)?;
    let files = with_figures(dir, store.manifest(), &rows, written)?;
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
    let merged = crate::campaign::merge(&m.dirs, &m.out).map_err(bad)?;
    for note in &merged.notes {
        eprintln!("sdh2 sweep merge: {note}");
    }
    let files = with_figures(&m.out, &merged.manifest, &merged.rows, merged.files)?;
    print_outputs(&merged.report, &files);
    Ok(verdict(&merged.report))
}
