//! Carrying out a campaign's runs, in parallel on a rayon pool of `jobs` threads. Each run is
//! planned from the campaign seed and its index alone and runs on its own backend, so the
//! rows do not depend on the job count, the order of completion or the sharding.

use super::explain::first_event;
use super::row::{QualityOutcome, RunResult, RunRow, RunStatus};
use super::sample::{format_value, plan_run};
use super::spec::Campaign;
use crate::backend::HandBackend;
use crate::runner::{NoObserver, RunSummary, run};
use crate::scenario::{Scenario, Unmet};
use crate::tactile::ContactExtraction;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// A backend could not be opened for a run.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenFailure {
    /// Why.
    pub message: String,
    /// Nothing can run (a hand that does not answer): the campaign stops starting runs.
    pub fatal: bool,
}

/// Opens a fresh backend for each run. Campaigns reach the simulator or the hand only
/// through this, so `campaign` never depends on `sim` or `hw`.
pub trait BackendFactory: Sync {
    /// Backend name for the rows and the report.
    fn name(&self) -> &'static str;
    /// Whether several runs may use the backend at once (the simulator: yes; one real or
    /// virtual hand: no, the runs are then carried out one after the other).
    fn parallel(&self) -> bool;
    /// A backend and its contact extraction, set up for `scenario`.
    fn open(
        &self,
        scenario: &Scenario,
    ) -> Result<(Box<dyn HandBackend>, ContactExtraction), OpenFailure>;
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_owned())
}

/// Carry out run `index` of `c` on a backend from `factory` and make its row.
/// Returns the row and whether the failure (if any) was fatal for the campaign.
pub fn execute_run(c: &Campaign, index: u64, factory: &dyn BackendFactory) -> (RunRow, bool) {
    let start = Instant::now();
    let plan = plan_run(c, index);
    let mut row = RunRow {
        run: index,
        seed: plan.seed,
        values: plan.values.iter().map(format_value).collect(),
        status: RunStatus::Ok,
        result: None,
        wall_s: 0.0,
        failure: String::new(),
    };
    let mut fatal = false;
    match plan.scenario {
        Err(why) => {
            row.status = RunStatus::Invalid;
            row.failure = one_line(&why);
        }
        Ok(scenario) => match factory.open(&scenario) {
            Err(e) => {
                row.status = RunStatus::Error;
                row.failure = one_line(&format!("run {index}: {}", e.message));
                fatal = e.fatal;
            }
            Ok((mut backend, extraction)) => {
                let never = AtomicBool::new(false);
                let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    run(
                        &scenario,
                        &mut backend,
                        &extraction,
                        &mut NoObserver,
                        &never,
                    )
                }));
                match outcome {
                    Ok(Ok(outcome)) => {
                        let s = RunSummary::new(&scenario, factory.name(), plan.seed, &outcome);
                        let sentences: Vec<String> =
                            s.failures.iter().map(Unmet::to_string).collect();
                        row.failure = one_line(&sentences.join("; "));
                        row.result = Some(RunResult {
                            stop_reason: s.stop_reason,
                            object_dropped: s.object_dropped,
                            expected_met: s.expected_met,
                            steps: s.steps,
                            qc: s.qc.first().zip(s.qc.last()).map(|(a, b)| (*a, *b)),
                            quality: QualityOutcome {
                                measure: s.quality_measure.clone(),
                                driving: s
                                    .quality
                                    .first()
                                    .zip(s.quality.last())
                                    .map(|(a, b)| (*a, *b)),
                                finals: outcome.records.last().map(|r| r.quality.measures),
                            },
                            sim_time_s: s.sim_time_s,
                            unmet: s.failures.clone(),
                            first_event: (!s.expected_met)
                                .then(|| {
                                    let p = &scenario.controller;
                                    first_event(
                                        &outcome.records,
                                        [p.min_force_n, p.max_force_n],
                                        scenario.world.object.friction,
                                        &outcome.imperfections,
                                    )
                                })
                                .flatten(),
                        });
                    }
                    Ok(Err(e)) => {
                        row.status = RunStatus::Error;
                        row.failure =
                            one_line(&format!("run {index}: {} backend: {e}", factory.name()));
                    }
                    Err(p) => {
                        row.status = RunStatus::Error;
                        row.failure = one_line(&format!(
                            "run {index}: internal error (panic): {}",
                            panic_text(p.as_ref())
                        ));
                    }
                }
            }
        },
    }
    row.wall_s = start.elapsed().as_secs_f64();
    (row, fatal)
}

/// Why a campaign stopped before carrying out every requested run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Halt {
    /// Every requested run was carried out.
    Completed,
    /// `cancel` was set (Ctrl-C): runs under way finished, no new one started.
    Interrupted,
    /// A backend failure made further runs pointless.
    BackendFailed,
}

/// Carry out `runs` (run indices) of `c` on `jobs` threads, handing each finished row to
/// `on_row` as soon as it is done (in completion order). A set `cancel` lets the runs under
/// way finish and starts no new one.
pub fn execute_runs(
    c: &Campaign,
    runs: &[u64],
    factory: &dyn BackendFactory,
    jobs: usize,
    cancel: &AtomicBool,
    on_row: &(dyn Fn(RunRow) + Sync),
) -> Result<Halt, rayon::ThreadPoolBuildError> {
    let jobs = if factory.parallel() { jobs.max(1) } else { 1 };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let failed = AtomicBool::new(false);
    let done = std::sync::atomic::AtomicUsize::new(0);
    pool.install(|| {
        runs.par_iter().with_max_len(1).for_each(|&i| {
            if cancel.load(Ordering::Relaxed) || failed.load(Ordering::Relaxed) {
                return;
            }
            let (row, fatal) = execute_run(c, i, factory);
            if fatal {
                failed.store(true, Ordering::Relaxed);
            }
            on_row(row);
            done.fetch_add(1, Ordering::Relaxed);
        });
    });
    Ok(if failed.load(Ordering::Relaxed) {
        Halt::BackendFailed
    } else if done.load(Ordering::Relaxed) < runs.len() {
        Halt::Interrupted
    } else {
        Halt::Completed
    })
}
