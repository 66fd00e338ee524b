//! `sdh2 run`: one scenario, headless, on the simulator or the real hand.

use super::backends::HardwareArgs;
use super::recording::{self, McapObserver, RecordingObserver};
use super::{CliError, EXIT_FAILED, EXIT_OK};
use crate::backend::BackendKind;
use crate::record::Recorder;
use crate::record::mcap::McapRecorder;
use crate::runner::{ProgressObserver, RunSummary, run};
use crate::scenario::Scenario;
use clap::Args;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// `sdh2 run` arguments.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Backend to run on (default: the scenario's own, normally `sim`).
    #[arg(long, value_enum)]
    pub backend: Option<BackendKind>,
    /// Seed of every random process (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Write the run's summary as JSON to this file.
    #[arg(long, value_name = "PATH")]
    pub summary: Option<PathBuf>,
    /// Write the paper's figures (Qc and joints against the step) into this directory.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// How to reach the real hand (`--backend sdh2`).
    #[command(flatten, next_help_heading = "Real hand (--backend sdh2)")]
    pub hardware: HardwareArgs,
    /// Rerun recording (rerun's own flags; with none of them nothing is recorded).
    #[command(flatten, next_help_heading = "Rerun recording")]
    pub rerun: recording::RerunArgs,
    /// Also write the run as an MCAP file with ROS 2 message types (the schunk_sdh node's
    /// topics, `/tf`, the testbed's `/sdh2/...`), stamped on the run's clock.
    #[arg(long, value_name = "FILE.mcap")]
    pub mcap: Option<PathBuf>,
}

fn cannot_write(path: &Path, what: &str, e: std::io::Error) -> CliError {
    CliError::BadInput(format!("{}: cannot write the {what}: {e}", path.display()))
}

/// Run the scenario; returns the exit status (0 met, 1 not met) after printing the summary.
pub fn execute(args: &RunArgs, cancel: Arc<AtomicBool>) -> Result<u8, CliError> {
    let scenario = Scenario::load(&args.scenario).map_err(|e| CliError::BadInput(e.to_string()))?;
    let seed = args.seed.unwrap_or(scenario.seed);
    let kind = args.backend.unwrap_or(scenario.backend);
    // Validate everything that can be bad input before touching a backend.
    let hw_config = match kind {
        BackendKind::Sdh2 => Some(args.hardware.config()?),
        BackendKind::Sim => None,
    };
    if kind == BackendKind::Sdh2 && !scenario.world.tactile.imperfections.is_none() {
        eprintln!(
            "note: {}: [world.tactile.imperfections] is set; the real hand's pads have their own, \
             so --backend sdh2 ignores it",
            args.scenario.display()
        );
    }
    // Open every output before the run, so that a bad path costs no run.
    let mut summary_file = match &args.summary {
        Some(p) => Some(std::fs::File::create(p).map_err(|e| cannot_write(p, "summary", e))?),
        None => None,
    };
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir).map_err(|e| cannot_write(dir, "figures", e))?;
    }
    let mut recorder = Recorder::open(args.rerun.sink(), &scenario.name, seed)
        .map_err(|e| CliError::BadInput(format!("rerun: {e}")))?;
    if let Some(r) = recorder.as_mut() {
        r.log_setup(&recording::scene(&scenario))
            .map_err(|e| CliError::BadInput(format!("rerun: {e}")))?;
    }
    let mut mcap = match &args.mcap {
        Some(p) => Some(
            McapRecorder::create(p, &crate::model::urdf_path())
                .map_err(|e| CliError::BadInput(e.to_string()))?,
        ),
        None => None,
    };
    let (mut backend, extraction) =
        super::backends::open_backend(&scenario, seed, hw_config.as_ref())
            .map_err(CliError::Backend)?;
    let mut progress =
        ProgressObserver::new(scenario.control.max_time_s, std::io::stderr().is_terminal());
    let mut rec = recorder.as_mut().map(RecordingObserver::new);
    let mut mcap_observer = mcap.as_mut().map(McapObserver::new);
    let outcome = run(
        &scenario,
        &mut backend,
        &extraction,
        &mut (&mut progress, (&mut rec, &mut mcap_observer)),
        &cancel,
    );
    let record_error = rec.and_then(|r| r.error.into_inner());
    let mcap_error = mcap_observer.and_then(|m| m.error.into_inner());
    let outcome =
        outcome.map_err(|e| CliError::Backend(format!("{} backend: {e}", kind.name())))?;
    if let Some(e) = record_error {
        return Err(CliError::Backend(format!(
            "rerun: the recording is incomplete: {e}"
        )));
    }
    if let Some(r) = recorder {
        r.finish()
            .map_err(|e| CliError::Backend(format!("rerun: {e}")))?;
    }
    // The MCAP file's failure is reported after the summary, so that the run's result is
    // never lost with it.
    let mcap_result = match (mcap_error, mcap) {
        (Some(e), _) => Err(e),
        (None, Some(m)) => m.finish().map(Some),
        (None, None) => Ok(None),
    };
    let summary = RunSummary::new(&scenario, kind.name(), seed, &outcome);
    print!("{}", summary.human());
    if let (Some(path), Some(file)) = (&args.summary, summary_file.as_mut()) {
        use std::io::Write;
        serde_json::to_writer_pretty(&mut *file, &summary)
            .map_err(|e| cannot_write(path, "summary", std::io::Error::other(e)))?;
        file.flush().map_err(|e| cannot_write(path, "summary", e))?;
    }
    if let Some(dir) = &args.plot {
        let files = crate::plot::write_figures(&outcome.records, dir, &scenario.name)
            .map_err(|e| CliError::BadInput(e.to_string()))?;
        for f in files {
            println!("  figure: {}", f.display());
        }
    }
    match mcap_result {
        Err(e) => {
            return Err(CliError::Backend(format!(
                "the MCAP export is incomplete: {e}"
            )));
        }
        Ok(Some(counts)) => {
            if let Some(p) = &args.mcap {
                let n: u64 = counts.values().sum();
                println!("  mcap: {} ({n} messages)", p.display());
            }
        }
        Ok(None) => {}
    }
    Ok(if summary.expected_met {
        EXIT_OK
    } else {
        EXIT_FAILED
    })
}
