//! `sdh2 bench`: physics speed figures printed as one JSON line.
//!
//! `sdh2 bench pinch` times the two-finger pinch of `bench/mujoco/pinch.xml` rebuilt in
//! rapier ([`crate::sim::Pinch`]) the way `mujoco_bench.py` times MuJoCo: settle, then
//! `--repeats` timed runs of `--steps` steps on one thread, median steps/s, and the same hold
//! check (`mujoco_bench.py`'s thresholds), made at the end of every timed run. Exit status 0
//! when the object was held at each of them, 1 when not.
//!
//! `sdh2 bench scenario FILE` runs a scenario on the simulator `--repeats` times (no
//! recording, no progress bar, tactile frames at the scenario's rate) and reports the median
//! real-time factor (simulated s per wall s). Exit status 0 when every run met the
//! scenario's expected outcome, 1 when not, 2 for a bad file, 3 when the simulator fails.

use super::{CliError, EXIT_FAILED, EXIT_OK};
use crate::backend::{SafeHand, SafetyLimits};
use crate::runner::{NoObserver, RunSummary, run};
use crate::scenario::Scenario;
use crate::sim::{Pinch, PinchOptions, PinchPads, SimHand, pinch_holds};
use crate::tactile::ContactExtraction;
use clap::{Args, Subcommand};
use serde_json::json;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Benchmarks.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Two SDH2 fingers pinching a 25 mm cylinder (the MuJoCo anchor scene, rebuilt in rapier).
    Pinch(PinchArgs),
    /// A scenario on the simulator, timed (median real-time factor over repeated runs).
    Scenario(ScenarioArgs),
}

/// `sdh2 bench scenario` options.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Timed runs (the median is reported).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub repeats: u64,
    /// Override the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
}

/// `sdh2 bench pinch` options.
#[derive(Debug, Args)]
pub struct PinchArgs {
    /// Physics step, ms.
    #[arg(long, default_value = "1", value_parser = dt_ms)]
    pub dt_ms: f64,
    /// Solver substeps per step.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=64))]
    pub substeps: u64,
    /// Gauss-Seidel sweeps per substep.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=64))]
    pub pgs_iterations: u64,
    /// Steps per timed run.
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    pub steps: u64,
    /// Timed runs (the median is reported).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub repeats: u64,
    /// Simulated settling time before timing, s.
    #[arg(long, default_value = "1", value_parser = settle_s)]
    pub settle_s: f64,
    /// Fingertip pads.
    #[arg(long, value_enum, default_value_t = PadsArg::Compliant)]
    pub pads: PadsArg,
}

/// `sdh2 bench pinch --pads`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PadsArg {
    /// The hand's compliant pads (elastic-foundation layer on the DSACON32m cells).
    Compliant,
    /// pinch.xml's rigid convex pads with rapier's point contacts.
    Rigid,
}

impl From<PadsArg> for PinchPads {
    fn from(p: PadsArg) -> PinchPads {
        match p {
            PadsArg::Compliant => PinchPads::Compliant,
            PadsArg::Rigid => PinchPads::Rigid,
        }
    }
}

fn dt_ms(s: &str) -> Result<f64, String> {
    let v = super::finite_f64(s)?;
    if (0.01..=100.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} ms is outside 0.01..100 ms"))
    }
}

fn settle_s(s: &str) -> Result<f64, String> {
    let v = super::finite_f64(s)?;
    if (0.0..=100.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} s is outside 0..100 s"))
    }
}

fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

/// Run the pinch bench; returns the JSON line and whether the object was held.
pub fn pinch(args: &PinchArgs) -> (serde_json::Value, bool) {
    let options = PinchOptions {
        dt_s: args.dt_ms / 1000.0,
        substeps: args.substeps as usize,
        pgs_iterations: args.pgs_iterations as usize,
        pads: args.pads.into(),
    };
    let Some(mut scene) = Pinch::new(options) else {
        unreachable!("the flag parsers keep dt, substeps and sweeps in range")
    };
    scene.step((args.settle_s / options.dt_s).round() as u64);
    let settled = scene.state();
    let mut rates = Vec::with_capacity(args.repeats as usize);
    // Held over the whole run: checked at the end of every timed run, not only the last.
    let mut held = true;
    let mut max_dz_mm: f64 = 0.0;
    for _ in 0..args.repeats {
        let t0 = Instant::now();
        scene.step(args.steps);
        rates.push(args.steps as f64 / t0.elapsed().as_secs_f64());
        let now = scene.state();
        held &= pinch_holds(settled.object_z_mm, &now);
        max_dz_mm = max_dz_mm.max((now.object_z_mm - settled.object_z_mm).abs());
    }
    let end = scene.state();
    let (lo, hi) = rates
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &r| (l.min(r), h.max(r)));
    let sps = median(&mut rates);
    let round = |v: f64, d: i32| (v * 10f64.powi(d)).round() / 10f64.powi(d);
    let line = json!({
        "engine": "rapier",
        "version": "0.36",
        "pads": match args.pads {
            PadsArg::Compliant => "compliant",
            PadsArg::Rigid => "rigid",
        },
        "dt": options.dt_s,
        "substeps": options.substeps,
        "pgs_iterations": options.pgs_iterations,
        "steps_per_s": round(sps, 1),
        "steps_per_s_min": round(lo, 1),
        "steps_per_s_max": round(hi, 1),
        "real_time_factor": round(sps * options.dt_s, 1),
        "nstep": args.steps,
        "repeats": args.repeats,
        "held": held,
        "pad_forces_n": end.pad_forces_n.map(|f| round(f, 4)),
        "settled_pad_forces_n": settled.pad_forces_n.map(|f| round(f, 4)),
        "hold_dz_mm": round(end.object_z_mm - settled.object_z_mm, 5),
        "hold_dz_max_mm": round(max_dz_mm, 5),
        "object_speed_mm_s": end.object_speed_mm_s,
        "sim_time_s": round(end.time_s, 3),
        "threads": 1,
    });
    (line, held)
}

/// Run a scenario on the simulator with the given seed, as `sdh2 run` does (safety wrapper,
/// the scenario's tactile calibration) but without observers; the summary and the wall time
/// in s. The error is the simulator's, as text.
pub fn run_on_sim(scenario: &Scenario, seed: u64) -> Result<(RunSummary, f64), String> {
    let config = scenario.world.sim_config(seed);
    let hand = SimHand::new(&config).map_err(|e| format!("simulator: {e}"))?;
    let mut hand = SafeHand::new(
        hand,
        SafetyLimits::sdh2(scenario.control.max_target_step_deg),
    );
    let extraction = ContactExtraction {
        threshold: config.tactile.threshold_counts,
        newtons_per_count: config.tactile.newtons_per_count,
        min_cells: 1,
    };
    let t0 = Instant::now();
    let outcome = run(
        scenario,
        &mut hand,
        &extraction,
        &mut NoObserver,
        &AtomicBool::new(false),
    )
    .map_err(|e| format!("sim backend: {e}"))?;
    let wall_s = t0.elapsed().as_secs_f64();
    Ok((RunSummary::new(scenario, "sim", seed, &outcome), wall_s))
}

fn scenario(args: &ScenarioArgs) -> Result<(serde_json::Value, bool), CliError> {
    let s = Scenario::load(&args.scenario).map_err(CliError::bad_input)?;
    let seed = args.seed.unwrap_or(s.seed);
    let mut rates = Vec::with_capacity(args.repeats as usize);
    let mut last = None;
    let mut all_met = true;
    for _ in 0..args.repeats {
        let (summary, wall_s) = run_on_sim(&s, seed).map_err(CliError::Backend)?;
        rates.push(summary.sim_time_s / wall_s);
        all_met &= summary.expected_met;
        last = Some(summary);
    }
    let Some(summary) = last else {
        unreachable!("at least one repeat")
    };
    let (lo, hi) = rates
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &r| (l.min(r), h.max(r)));
    let rtf = median(&mut rates);
    let p = &s.world.physics;
    let line = json!({
        "engine": "rapier",
        "scenario": s.name,
        "seed": seed,
        "dt": p.dt_s,
        "substeps": p.substeps,
        "frame_rate_hz": s.world.tactile.frame_rate_hz,
        "sim_time_s": summary.sim_time_s,
        "real_time_factor": (rtf * 10.0).round() / 10.0,
        "real_time_factor_min": (lo * 10.0).round() / 10.0,
        "real_time_factor_max": (hi * 10.0).round() / 10.0,
        "repeats": args.repeats,
        "stop_reason": summary.stop_reason,
        "steps": summary.steps,
        "object_dropped": summary.object_dropped,
        "expected_met": all_met,
    });
    Ok((line, all_met))
}

/// `sdh2 bench ...`: print the JSON line; exit 0 when the scene behaved (object held,
/// expected outcome met), else 1.
pub fn execute(command: &BenchCommand) -> Result<u8, CliError> {
    let (line, ok) = match command {
        BenchCommand::Pinch(args) => pinch(args),
        BenchCommand::Scenario(args) => scenario(args)?,
    };
    println!("{line}");
    Ok(if ok { EXIT_OK } else { EXIT_FAILED })
}
