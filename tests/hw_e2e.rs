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

#[test]
fn cylinder_over_the_protocol_matches_the_sim_run() {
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
    let max_diff = |n: usize| {
        qh.iter()
            .zip(&qs)
            .take(n)
            .map(|(h, s)| (h - s).abs() / qs[0].abs())
            .fold(0.0, f64::max)
    };
    eprintln!(
        "E2E steps sim {} hw {}; max per-step |dQc| / Qc0: {:.1}% over the first {EARLY_STEPS} steps, {:.1}% overall; sim lag {:.3} s; stop sim {} hw {}",
        qs.len(),
        qh.len(),
        100.0 * max_diff(EARLY_STEPS),
        100.0 * max_diff(usize::MAX),
        report.max_sim_lag_s,
        sim["stop_detail"],
        hw["stop_detail"]
    );
    let gain = |q: &[f64]| q[0] - q[q.len() - 1];
    eprintln!(
        "E2E share of the sim run's Qc gain: {:.2}",
        gain(&qh) / gain(&qs)
    );
    eprintln!("hardware run:\n{hw_stdout}");
    assert_eq!(
        hw["stop_reason"], sim["stop_reason"],
        "sim {} vs hw {}",
        sim["stop_detail"], hw["stop_detail"]
    );
    // Step by step on the common prefix: every controller step moves the joints by the same
    // bounded amount on both backends, so Qc after step k is comparable.
    for (k, (h, s)) in qh.iter().zip(&qs).enumerate() {
        let share = if k < EARLY_STEPS {
            EARLY_TOLERANCE_OF_INITIAL_QC
        } else {
            TOLERANCE_OF_INITIAL_QC
        };
        let tol = share * qs[0].abs();
        assert!(
            (h - s).abs() <= tol,
            "Qc after step {k}: hw {h} vs sim {s} (tol {tol})"
        );
    }
    // Where the stop fires on the flat tail of the curve is up to noise, but the hardware run
    // must get a good part of the way: a stop within a few steps means stale or wrong data.
    assert!(
        gain(&qh) >= MIN_SHARE_OF_SIM_GAIN * gain(&qs),
        "hw improved Qc by {} only, sim by {}",
        gain(&qh),
        gain(&qs)
    );
}

/// Steps compared with the tight tolerance: the steep part of the curve.
const EARLY_STEPS: usize = 100;

/// Allowed per-step Qc difference over the first [`EARLY_STEPS`] steps, as a fraction of the
/// sim run's initial Qc.
///
/// Why there is a tolerance at all: the protocol run is not lock-stepped with the physics. The
/// virtual hand steps the same rapier world in wall-clock time, so each 10 ms control tick
/// sees 10 ms +- scheduling jitter of physics; tactile frames arrive at 30 fps with an
/// arbitrary phase, so a contact barycenter can be up to one frame (33 ms) older than on the
/// sim backend, and the tactile noise is drawn at other instants. Angles travel as f32
/// degrees (1e-5 deg, negligible). Where the closing fingers first touch the cylinder
/// therefore shifts a little, and the contacts then roll a little differently: the two
/// curves drift apart slowly. Measured over ten runs on an idle 2-core machine: at most 7.6 %
/// of the initial Qc over the first 100 steps (median 3.1 %). 10 % is loose enough for that
/// and tight enough
/// to catch a wrong axis, unit, sign, pad or stale frame, each of which moves Qc by far more
/// (a swapped pad or sign ends the grasp or sends Qc up within a few steps).
const EARLY_TOLERANCE_OF_INITIAL_QC: f64 = 0.10;

/// Allowed per-step Qc difference after [`EARLY_STEPS`]: the drift keeps growing on the flat
/// tail, where a grasp-force correction (Eq. 18) fires at a different step on each backend.
/// Measured over fifteen runs: at most 9.3 % of the initial Qc (median 6.1 %). 15 % is about
/// a sixth of the improvement the cylinder run achieves.
const TOLERANCE_OF_INITIAL_QC: f64 = 0.15;

/// The hardware run must achieve at least this share of the sim run's Qc improvement.
///
/// The stop rule fires at the first worsening of Qc. Once the per-step improvement is small,
/// tactile noise (drawn at other instants than on the sim backend) decides the step at which
/// that happens: over fifteen runs the hardware run stopped anywhere between step 62 and
/// step 210 (the sim run: 167), with at least 43 % of the sim run's improvement. That is the
/// controller's noise sensitivity, not the link's; stale or wrong data stops the run within
/// a few steps, which this share still catches.
const MIN_SHARE_OF_SIM_GAIN: f64 = 0.3;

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
