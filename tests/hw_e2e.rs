//! End to end through the real protocol: `sdh2 run scenarios/cylinder.toml --backend sdh2
//! --tcp 127.0.0.1 ...` against the virtual SDH2 (backed by the same rapier world) must end
//! with the sim run's stop reason, and its Qc curve must stay close to the sim run's.

use sdh2_testbed::emulator::{EmulateOptions, EmulatorConfig, spawn};
use std::path::{Path, PathBuf};
use std::process::Command;

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cylinder.toml")
}

fn summary(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn qc(v: &serde_json::Value) -> Vec<f64> {
    v["qc"]
        .as_array()
        .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
        .unwrap_or_default()
}

fn sdh2(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sdh2"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("sdh2: {e}"))
}

/// What one protocol run does against the sim run of the same scenario.
struct Parity {
    /// Largest per-step |Qc hw - Qc sim| / Qc0 over the first [`EARLY_STEPS`] steps.
    early: f64,
    /// The same after [`EARLY_STEPS`] (0 if the common prefix is shorter).
    late: f64,
    /// The hardware run's Qc gain as a share of the sim run's.
    share: f64,
    steps_sim: usize,
    steps_hw: usize,
    stop_sim: serde_json::Value,
    stop_hw: serde_json::Value,
    detail_sim: serde_json::Value,
    detail_hw: serde_json::Value,
}

/// Runs the shipped cylinder on the sim backend and over the protocol against the virtual
/// SDH2, asserts what concerns the link (a verdict, no command out of limit, no target step
/// beyond the scenario's, stop and power-off at the end) and returns the two Qc curves'
/// comparison.
fn protocol_vs_sim() -> Parity {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    // Both runs use the shipped cylinder with the controller's contact-loss guard on (re-sense
    // once before believing an empty pad): over the protocol a single tactile read at a step
    // can come back without the contact while the object is still held (seen in 1 of 3 runs,
    // always near step 30, "object: held"), which this test is not about.
    let text = std::fs::read_to_string(scenario()).unwrap_or_else(|e| panic!("{e}"));
    assert!(text.contains("contact_loss_resenses = 0\n"));
    let scen = dir.path().join("cylinder.toml");
    std::fs::write(
        &scen,
        text.replace("contact_loss_resenses = 0\n", "contact_loss_resenses = 1\n"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let scen_s = scen.to_string_lossy().into_owned();
    let sim_json = dir.path().join("sim.json");
    let out = sdh2(&[
        "run",
        &scen_s,
        "--backend",
        "sim",
        "--summary",
        &sim_json.to_string_lossy(),
    ]);
    let sim_status = out.status.code();
    assert!(
        matches!(sim_status, Some(0 | 1)),
        "sim run: {}",
        String::from_utf8_lossy(&out.stderr)
    );

    let emulate = EmulateOptions::loopback(Some(scen.clone()));
    let hand = emulate.build_hand().unwrap_or_else(|e| panic!("{e}"));
    let emu = spawn(EmulatorConfig::default(), hand).unwrap_or_else(|e| panic!("{e}"));
    let hw_json = dir.path().join("hw.json");
    let (sp, dp) = (
        emu.sdh_addr.port().to_string(),
        emu.dsa_addr.port().to_string(),
    );
    let out = sdh2(&[
        "run",
        &scen_s,
        "--backend",
        "sdh2",
        "--tcp",
        "127.0.0.1",
        "--sdh-port",
        &sp,
        "--dsa-port",
        &dp,
        "--summary",
        &hw_json.to_string_lossy(),
    ]);
    let report = emu.shutdown();
    // A verdict, not a link fault (3). The verdict itself may differ from the sim run's: see
    // the tolerance notes below.
    let hw_stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "hardware run: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(report.out_of_limit.is_empty(), "{:?}", report.out_of_limit);
    let step_bound = sdh2_testbed::scenario::Scenario::load(&scen)
        .map(|s| s.control.max_target_step_deg)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        report.max_target_step_deg <= step_bound + 1e-3,
        "a target {} deg from the previous one reached the hand (bound {step_bound})",
        report.max_target_step_deg
    );
    assert!(
        report.ended_with_stop_and_power_off(),
        "{:?}",
        report.last_commands(3)
    );

    let (sim, hw) = (summary(&sim_json), summary(&hw_json));
    let (qs, qh) = (qc(&sim), qc(&hw));
    assert!(
        !qs.is_empty() && !qh.is_empty(),
        "empty Qc curves: {qs:?} {qh:?}"
    );
    let diff = |k: usize| (qh[k] - qs[k]).abs() / qs[0].abs();
    let common = qh.len().min(qs.len());
    let early = (0..common.min(EARLY_STEPS)).map(diff).fold(0.0, f64::max);
    let late = (EARLY_STEPS.min(common)..common)
        .map(diff)
        .fold(0.0, f64::max);
    let gain = |q: &[f64]| q[0] - q[q.len() - 1];
    let p = Parity {
        early,
        late,
        share: gain(&qh) / gain(&qs),
        steps_sim: qs.len(),
        steps_hw: qh.len(),
        stop_sim: sim["stop_reason"].clone(),
        stop_hw: hw["stop_reason"].clone(),
        detail_sim: sim["stop_detail"].clone(),
        detail_hw: hw["stop_detail"].clone(),
    };
    eprintln!(
        "E2E steps sim {} hw {}; max per-step |dQc| / Qc0: {:.1}% over the first {EARLY_STEPS} steps, {:.1}% after; share of the sim run's Qc gain {:.2}; sim lag {:.3} s; stop sim {} hw {}",
        p.steps_sim,
        p.steps_hw,
        100.0 * p.early,
        100.0 * p.late,
        p.share,
        report.max_sim_lag_s,
        p.detail_sim,
        p.detail_hw
    );
    eprintln!("hardware run:\n{hw_stdout}");
    p
}

#[test]
fn cylinder_over_the_protocol_matches_the_sim_run() {
    let p = protocol_vs_sim();
    assert_eq!(
        p.stop_hw, p.stop_sim,
        "sim {} vs hw {}",
        p.detail_sim, p.detail_hw
    );
    // Step by step on the common prefix: every controller step moves the joints by the same
    // bounded amount on both backends, so Qc after step k is comparable.
    assert!(
        p.early <= EARLY_TOLERANCE_OF_INITIAL_QC,
        "Qc over the first {EARLY_STEPS} steps: hw and sim differ by up to {:.1}% of Qc0 (bound {:.1}%)",
        100.0 * p.early,
        100.0 * EARLY_TOLERANCE_OF_INITIAL_QC
    );
    assert!(
        p.late <= TOLERANCE_OF_INITIAL_QC,
        "Qc after step {EARLY_STEPS}: hw and sim differ by up to {:.1}% of Qc0 (bound {:.1}%)",
        100.0 * p.late,
        100.0 * TOLERANCE_OF_INITIAL_QC
    );
    // Where the stop fires on the flat tail of the curve is up to noise, but the hardware run
    // must get most of the way: a stop within a few steps means stale or wrong data.
    assert!(
        p.share >= MIN_SHARE_OF_SIM_GAIN,
        "hw achieved {:.2} of the sim run's Qc gain only (floor {MIN_SHARE_OF_SIM_GAIN})",
        p.share
    );
}

/// Prints each run's parity figures and the worst over ten protocol runs: the measurements
/// behind the three bounds below (tests/README.md). Wall-clock bound (about 45 s a run).
/// `cargo test --release --test hw_e2e -- --ignored --nocapture measure_`.
#[test]
#[ignore = "measurement for tests/README.md: ten protocol runs, about 8 min"]
fn measure_the_protocol_parity_over_ten_runs() {
    let runs: Vec<Parity> = (1..=10)
        .map(|i| {
            let p = protocol_vs_sim();
            println!(
                "run {i:2}: early {:.2}% late {:.2}% share {:.3} steps sim {} hw {} stop sim {} hw {}",
                100.0 * p.early,
                100.0 * p.late,
                p.share,
                p.steps_sim,
                p.steps_hw,
                p.stop_sim,
                p.stop_hw
            );
            p
        })
        .collect();
    let early = runs.iter().map(|p| p.early).fold(0.0, f64::max);
    let late = runs.iter().map(|p| p.late).fold(0.0, f64::max);
    let share = runs.iter().map(|p| p.share).fold(f64::INFINITY, f64::min);
    let same_stop = runs.iter().filter(|p| p.stop_hw == p.stop_sim).count();
    println!(
        "worst of {}: early {:.2}% late {:.2}% share {:.3}; same stop reason {same_stop}",
        runs.len(),
        100.0 * early,
        100.0 * late,
        share
    );
}

/// Steps compared with the tight tolerance: the steep part of the curve.
const EARLY_STEPS: usize = 100;

// The three bounds below follow the rule of tests/README.md: a Qc difference bound is twice
// the worst measured, rounded up to a whole percent (the protocol run is not deterministic, so
// the margin is that of a wall-clock quantity on a loaded CI machine); the share floor is the
// worst less 0.05, rounded down. Measured 2026-12-18 on the compliant pads over ten protocol
// runs on a loaded two-core machine (load 3) with
// `cargo test --release --test hw_e2e -- --ignored --nocapture measure_`: per-step difference
// 3.08-3.55 % of Qc0 over the first 100 steps, 2.88-3.42 % after; share of the sim run's gain
// 0.996-1.002; the same stop reason in 10 of 10 (quality_worsened; hw stopped after 217-233
// steps, sim after 221).

/// Allowed per-step Qc difference over the first [`EARLY_STEPS`] steps, as a fraction of the
/// sim run's initial Qc. Measured worst 3.55 %; bound 2 x 3.55 % = 7.1 %, rounded up. (It was
/// 10 %, against a worst of 7.6 % before the compliant pads.)
///
/// Why there is a tolerance at all: the protocol run is not lock-stepped with the physics. The
/// virtual hand steps the same rapier world in wall-clock time, so each 10 ms control tick
/// sees 10 ms +- scheduling jitter of physics; tactile frames arrive at 30 fps with an
/// arbitrary phase, so a contact barycenter can be up to one frame (33 ms) older than on the
/// sim backend, and the tactile noise is drawn at other instants. Angles travel as f32
/// degrees (1e-5 deg, negligible). Where the closing fingers first touch the cylinder
/// therefore shifts a little, and the contacts then roll a little differently. A wrong axis,
/// unit, sign, pad or stale frame moves Qc by far more (a swapped pad or sign ends the grasp
/// or sends Qc up within a few steps).
const EARLY_TOLERANCE_OF_INITIAL_QC: f64 = 0.08;

/// Allowed per-step Qc difference after [`EARLY_STEPS`], where a grasp-force correction
/// (Eq. 18) may fire at a different step on each backend. Measured worst 3.42 %; bound
/// 2 x 3.42 % = 6.8 %, rounded up. (It was 15 %, against 9.3 % before the compliant pads.)
const TOLERANCE_OF_INITIAL_QC: f64 = 0.07;

/// The hardware run must achieve at least this share of the sim run's Qc improvement.
///
/// The stop rule fires at the first worsening of Qc; once the per-step improvement is small,
/// tactile noise (drawn at other instants than on the sim backend) decides the step at which
/// that happens, but on the flat tail of the curve that moves the gain by well under 1 %.
/// Measured worst 0.996; floor 0.996 - 0.05, rounded down. (It was 0.3, when the runs of an
/// older model stopped anywhere between steps 62 and 210 with 43 % of the gain at least.)
/// Stale or wrong data stops the run within a few steps, far below this floor.
const MIN_SHARE_OF_SIM_GAIN: f64 = 0.94;

/// `sdh2 run --backend sdh2` against a virtual hand that develops a fault: the run ends
/// with exit status 3 and a clear message, and the hand's last commands are stop and
/// power-off. (The physics-free hand keeps this fast; every fault kind is covered in-process
/// by `hw_faults.rs`.)
#[test]
fn link_faults_end_sdh2_run_with_exit_status_3() {
    use sdh2_testbed::emulator::{FaultChannel, FaultKind, FaultPlan, KinematicHand};
    use sdh2_testbed::hand::JointVector;
    let scen_s = scenario().to_string_lossy().into_owned();
    for (kind, channel) in [
        (FaultKind::Stall, FaultChannel::Sdh),
        (FaultKind::CorruptBytes, FaultChannel::Dsa),
    ] {
        let q0 = JointVector::from_deg([90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0]);
        let fault = Some(FaultPlan {
            kind,
            channel,
            after: 60,
            count: None,
            seed: 2,
        });
        let emu = spawn(
            EmulatorConfig {
                fault,
                ..EmulatorConfig::default()
            },
            Box::new(KinematicHand::new(q0)),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let (sp, dp) = (
            emu.sdh_addr.port().to_string(),
            emu.dsa_addr.port().to_string(),
        );
        let out = sdh2(&[
            "run",
            &scen_s,
            "--backend",
            "sdh2",
            "--tcp",
            "127.0.0.1",
            "--sdh-port",
            &sp,
            "--dsa-port",
            &dp,
            "--read-timeout-ms",
            "200",
        ]);
        let report = emu.shutdown();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{}: {stderr}", kind.name());
        assert!(
            stderr.contains("controller"),
            "{}: message names the controller: {stderr}",
            kind.name()
        );
        assert!(
            report.ended_with_stop_and_power_off(),
            "{}: {:?}",
            kind.name(),
            report.last_commands(3)
        );
        assert!(report.out_of_limit.is_empty());
    }
}

#[test]
fn conflicting_hardware_flags_are_bad_input() {
    let scen_s = scenario().to_string_lossy().into_owned();
    let out = sdh2(&[
        "run",
        &scen_s,
        "--backend",
        "sdh2",
        "--tcp",
        "127.0.0.1",
        "--port",
        "/dev/ttyS0",
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = sdh2(&["run", &scen_s, "--backend", "sdh2"]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
