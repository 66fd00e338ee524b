//! The rapier rebuild of MuJoCo's pinch (`bench/mujoco/pinch.xml`) holds its cylinder as
//! the MuJoCo scene does (2.5 N per pad there, 2.4..3.5 N here, no slip), and `sdh2 bench pinch` reports it
//! in one JSON line and refuses bad flags with exit status 2. Speed is not asserted here
//! (`sdh2 bench pinch` and `cargo bench --bench sim_realtime` measure it).

use sdh2_testbed::sim::{Pinch, PinchOptions, PinchPads, pinch_holds};
use std::process::Command;

fn scene(options: PinchOptions) -> Pinch {
    Pinch::new(options).unwrap_or_else(|| panic!("{options:?} must build"))
}

#[test]
fn the_pinch_holds_the_cylinder_with_mujocos_pad_forces() {
    for (pads, substeps, pgs_iterations) in [
        (PinchPads::Compliant, 1, 2),
        (PinchPads::Rigid, 1, 2),
        (PinchPads::Rigid, 8, 1),
    ] {
        let mut p = scene(PinchOptions {
            dt_s: 0.001,
            substeps,
            pgs_iterations,
            pads,
        });
        p.step(1000);
        let settled = p.state();
        p.step(5000);
        let end = p.state();
        eprintln!(
            "{pads:?}, substeps {substeps} x {pgs_iterations}: settled {settled:?}, after 5 s {end:?}"
        );
        assert!(pinch_holds(settled.object_z_mm, &end), "{end:?}");
        // The object has not fallen from its start (111.7 mm) while settling.
        assert!((settled.object_z_mm - 111.716).abs() < 2.0, "{settled:?}");
        for f in end.pad_forces_n {
            // MuJoCo: 2.50 N per pad. The compliant pads sink 0.6 mm into their rubber, so the
            // servos close further and press less: measured 2.24 N. rapier's rigid contacts
            // let the pads sink less than MuJoCo's soft ones (solref 5 ms, solimp 0.95..0.99
            // over 1 mm), so the servos stop with a larger position error and press harder:
            // measured 2.4..3.5 N.
            assert!((2.0..4.0).contains(&f), "pad force {f} N: {end:?}");
        }
    }
}

/// The compliant pads and the soft-servo fingers are stepped together, implicitly, so they
/// hold at 35 ms steps, beyond MuJoCo's coarsest holding step on the same scene (24 ms),
/// with the default sweeps: over 60 s the object holds by `mujoco_bench.py`'s rule and the
/// two pads' pressure fields carry the same force (measured 2.323 N each, equal to 1e-12;
/// 2.2885 N at 20 ms, 2.2292 N at 1 ms).
#[test]
fn the_compliant_pinch_holds_at_35_ms_steps_with_balanced_pads() {
    let mut p = scene(PinchOptions {
        dt_s: 0.035,
        ..PinchOptions::default()
    });
    p.step(29);
    let settled = p.state();
    for _ in 0..3 {
        p.step(571);
        let now = p.state();
        assert!(pinch_holds(settled.object_z_mm, &now), "{now:?}");
        let [a, b] = now.pad_forces_n;
        assert!(
            (2.0..4.0).contains(&a) && (2.0..4.0).contains(&b),
            "{now:?}"
        );
        assert!(
            (a - b).abs() < 0.01 * a.max(b),
            "the pads disagree: {now:?}"
        );
        // 35 ms and 1 ms agree on the grip: 2.32 against 2.23 N.
        assert!((a - 2.23).abs() < 0.15, "{now:?}");
    }
}

#[test]
fn the_hold_rule_fails_a_sunk_object_and_bad_options_are_refused() {
    let mut p = scene(PinchOptions::default());
    p.step(1000);
    let mut s = p.state();
    let z = s.object_z_mm;
    s.object_z_mm -= 3.0;
    assert!(!pinch_holds(z, &s));
    assert!(
        Pinch::new(PinchOptions {
            dt_s: 0.5,
            ..PinchOptions::default()
        })
        .is_none()
    );
    assert!(
        Pinch::new(PinchOptions {
            pgs_iterations: 0,
            ..PinchOptions::default()
        })
        .is_none()
    );
}

fn bench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sdh2"))
        .arg("bench")
        .arg("pinch")
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn bench_pinch_prints_one_json_line() {
    let out = bench(&["--steps", "500", "--repeats", "3", "--settle-s", "0.5"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    let line = stdout.lines().last().unwrap_or("");
    let v: serde_json::Value = serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"));
    assert_eq!(v["engine"], "rapier");
    assert_eq!(v["pads"], "compliant");
    assert_eq!(v["dt"], 0.001);
    assert_eq!(v["held"], true);
    // The defaults: 1 substep with 2 Gauss-Seidel sweeps.
    assert_eq!(v["substeps"], 1);
    assert_eq!(v["pgs_iterations"], 2);
    assert!(
        v["hold_dz_max_mm"].as_f64().is_some_and(|d| d < 2.0),
        "{line}"
    );
    assert!(v["steps_per_s"].as_f64().unwrap_or(0.0) > 0.0);
    let forces: Vec<f64> = v["pad_forces_n"]
        .as_array()
        .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
        .unwrap_or_default();
    assert_eq!(forces.len(), 2);
    assert!(forces.iter().all(|f| (2.0..4.0).contains(f)), "{forces:?}");
}

#[test]
fn bench_pinch_runs_the_rigid_pads_on_request() {
    let out = bench(&[
        "--pads",
        "rigid",
        "--steps",
        "500",
        "--repeats",
        "1",
        "--settle-s",
        "0.5",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    let line = stdout.lines().last().unwrap_or("");
    let v: serde_json::Value = serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"));
    assert_eq!(v["pads"], "rigid");
    assert_eq!(v["held"], true);
}

#[test]
fn bench_pinch_refuses_bad_flags_with_status_2() {
    for args in [
        &["--dt-ms", "0"][..],
        &["--dt-ms", "nan"],
        &["--steps", "0"],
        &["--substeps", "100"],
        &["--pgs-iterations", "0"],
        &["--pgs-iterations", "65"],
        &["--repeats", "-1"],
        &["--pads", "sprung"],
        &["--frobnicate"],
    ] {
        let out = bench(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    }
}
