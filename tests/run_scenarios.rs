//! Every shipped scenario runs headless on the simulator through `sdh2 run` and meets the
//! expected outcome written in the file; the paper's three experiments meet the done
//! criteria; runs are reproducible.

use std::path::{Path, PathBuf};
use std::process::Command;

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"))
}

fn run(name: &str, extra: &[&str]) -> (i32, serde_json::Value, String) {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let summary = dir.path().join("summary.json");
    let out = Command::new(env!("CARGO_BIN_EXE_sdh2"))
        .arg("run")
        .arg(scenario(name))
        .arg("--summary")
        .arg(&summary)
        .args(extra)
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(&summary).unwrap_or_else(|e| {
        panic!(
            "{name}: no summary ({e}); stderr: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    let v: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
    (
        out.status.code().unwrap_or(-1),
        v,
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
        .unwrap_or_default()
}

/// What the paper's done criteria measure on one run's summary.
#[derive(Debug, Clone, Copy)]
struct Criteria {
    /// (Qc0 - Qc_end) / Qc0.
    qc_drop: f64,
    /// Largest |sensed - commanded| contact distance at an accepted step, mm.
    gap_mm: f64,
    /// Qc of the initial grasp.
    qc0: f64,
}

/// Check the shape of one run's summary (structure, not bounds) and measure the criteria.
fn measure(name: &str, v: &serde_json::Value, out: &str) -> Criteria {
    assert_eq!(v["scenario"], name);
    assert_eq!(v["backend"], "sim");
    assert_eq!(v["object_dropped"], false, "{out}");
    let qc = floats(&v["qc"]);
    let steps = v["steps"].as_u64().unwrap_or(0) as usize;
    assert_eq!(qc.len(), steps + 1);
    assert!(steps >= 8, "{name}: only {steps} steps");
    for w in qc.windows(2) {
        assert!(w[1] <= w[0], "{name}: Qc rose {} -> {}", w[0], w[1]);
    }
    let joints = v["joints_deg"].as_array().cloned().unwrap_or_default();
    assert_eq!(joints.len(), steps + 1);
    let size = |j: &serde_json::Value| floats(j).iter().map(|x| x.abs()).sum::<f64>();
    assert!(
        size(&joints[steps]) < size(&joints[0]),
        "{name}: joints did not move toward 0"
    );
    for key in [
        "grasp_force_n",
        "cgx_mm",
        "distance_mm",
        "commanded_distance_mm",
    ] {
        assert_eq!(v[key].as_array().map(Vec::len), Some(steps + 1), "{key}");
    }
    assert!(v["sim_time_s"].as_f64().unwrap_or(0.0) > 0.0);
    let (d, dc) = (
        floats(&v["distance_mm"]),
        floats(&v["commanded_distance_mm"]),
    );
    let gap_mm = d
        .iter()
        .zip(&dc)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    Criteria {
        qc_drop: (qc[0] - qc[steps]) / qc[0],
        gap_mm,
        qc0: qc[0],
    }
}

/// Bounds of the paper's criteria for one scenario: the worst value over seeds 1-10 (see
/// `measure_the_paper_criteria_over_ten_seeds`) plus the margin stated beside each.
struct Bounds {
    min_qc_drop: f64,
    max_gap_mm: f64,
}

/// The done criteria of the paper's experiments, checked here independently of the
/// expectation the scenario file carries, on the scenario's own seed.
fn paper_criteria(name: &str, bounds: &Bounds) {
    let (code, v, out) = run(name, &[]);
    assert_eq!(code, 0, "{name} did not meet its expected outcome:\n{out}");
    let c = measure(name, &v, &out);
    assert!(
        c.qc_drop >= bounds.min_qc_drop,
        "{name}: Qc fell by {:.1}% only, at least {:.1}% expected",
        100.0 * c.qc_drop,
        100.0 * bounds.min_qc_drop
    );
    // Like the paper's experiments, the joints start far from the centre of their range.
    assert!(
        (0.07..=0.12).contains(&c.qc0),
        "{name}: the initial grasp has Qc {:.4}, expected 0.07-0.12",
        c.qc0
    );
    // Stiff servos: what the encoders report stays close to what was commanded.
    assert!(
        c.gap_mm <= bounds.max_gap_mm,
        "{name}: commanded and sensed contact distances differ by {:.3} mm at an accepted step (bound {} mm)",
        c.gap_mm,
        bounds.max_gap_mm
    );
}

// Measured 2026-12-18 over seeds 1-10 with
// `cargo test --release --test run_scenarios -- --ignored --nocapture measure_`.
// Rule (tests/README.md): the Qc drop floor is the worst drop minus 0.02, rounded down to two
// decimals; the gap bound is 1.5 x the worst gap, rounded up to 0.05 mm.
/// Measured worst (compliant pads): Qc drop 0.9832, gap 0.0982 mm.
const CYLINDER: Bounds = Bounds {
    min_qc_drop: 0.96,
    max_gap_mm: 0.15,
};
/// Measured worst: Qc drop 0.9685, gap 0.0986 mm.
const ELLIPSOID: Bounds = Bounds {
    min_qc_drop: 0.94,
    max_gap_mm: 0.15,
};
/// Measured worst: Qc drop 0.9882, gap 0.1054 mm. (The floor was 0.35, from a model whose
/// two-curvature runs stopped early.)
const TWO_CURVATURE: Bounds = Bounds {
    min_qc_drop: 0.96,
    max_gap_mm: 0.2,
};

#[test]
fn cylinder_meets_the_paper_criteria() {
    paper_criteria("cylinder", &CYLINDER);
}

#[test]
fn ellipsoid_meets_the_paper_criteria() {
    paper_criteria("ellipsoid", &ELLIPSOID);
}

#[test]
fn two_curvature_meets_the_paper_criteria() {
    paper_criteria("two_curvature", &TWO_CURVATURE);
}

/// Prints, per paper scenario, the worst Qc drop and sensed/commanded gap over seeds 1-10:
/// the measurements behind the bounds above (tests/README.md). Re-run after a physics change:
/// `cargo test --release --test run_scenarios -- --ignored --nocapture measure_`.
#[test]
#[ignore = "measurement for tests/README.md: 30 scenario runs"]
fn measure_the_paper_criteria_over_ten_seeds() {
    for name in ["cylinder", "ellipsoid", "two_curvature"] {
        let mut all = Vec::new();
        for seed in 1..=10u64 {
            let (code, v, out) = run(name, &["--seed", &seed.to_string()]);
            assert_eq!(code, 0, "{name} seed {seed}:\n{out}");
            all.push(measure(name, &v, &out));
        }
        let worst_drop = all.iter().map(|c| c.qc_drop).fold(f64::INFINITY, f64::min);
        let worst_gap = all.iter().map(|c| c.gap_mm).fold(0.0, f64::max);
        let qc0 = all.iter().map(|c| c.qc0);
        let (lo, hi) = qc0.fold((f64::INFINITY, 0.0f64), |(lo, hi), q| {
            (lo.min(q), hi.max(q))
        });
        println!(
            "bounds: {name}: Qc drop worst {worst_drop:.4}; gap worst {worst_gap:.4} mm; Qc0 {lo:.4}-{hi:.4} over seeds 1-10"
        );
    }
}

#[test]
fn variants_end_on_their_own_stop_reasons() {
    for (name, reasons, dropped) in [
        ("cylinder_friction_limit", vec!["friction_limit"], false),
        (
            "cylinder_weak_grasp",
            vec!["grasp_failed", "contact_lost"],
            true,
        ),
        ("cylinder_stop_request", vec!["stop_requested"], false),
    ] {
        let (code, v, out) = run(name, &[]);
        assert_eq!(code, 0, "{name}:\n{out}");
        let r = v["stop_reason"].as_str().unwrap_or("");
        assert!(reasons.contains(&r), "{name}: {r}");
        assert_eq!(v["object_dropped"], dropped, "{name}");
    }
}

#[test]
fn the_object_survives_a_scripted_push() {
    let (code, v, out) = run("cylinder_push", &[]);
    assert_eq!(code, 0, "{out}");
    assert_eq!(v["object_dropped"], false);
    let events: Vec<String> = v["events"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|e| e.as_str().map(str::to_owned))
                .collect()
        })
        .unwrap_or_default();
    assert!(events.iter().any(|e| e.contains("impulse")), "{events:?}");
    assert!(
        events.iter().any(|e| e.contains("controller.mu = 0.45")),
        "{events:?}"
    );
    assert!(v["steps"].as_u64().unwrap_or(0) > 12);
}

#[test]
fn same_scenario_and_seed_give_the_same_run() {
    let (_, a, _) = run("cylinder_stop_request", &["--seed", "11"]);
    let (_, b, _) = run("cylinder_stop_request", &["--seed", "11"]);
    assert_eq!(a, b);
    assert_eq!(a["seed"], 11);
}

#[test]
fn a_failed_expectation_exits_1() {
    // The stop-request variant cannot meet the cylinder's expectation of a 75% Qc drop:
    // write a copy with that expectation and check the exit status.
    let text = std::fs::read_to_string(scenario("cylinder_stop_request"))
        .unwrap_or_else(|e| panic!("{e}"));
    let text = text.replace(
        "max_steps = 10\n",
        "max_steps = 10\nmin_qc_drop_fraction = 0.9\n",
    );
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let path = dir.path().join("strict.toml");
    std::fs::write(&path, text).unwrap_or_else(|e| panic!("{e}"));
    let out = Command::new(env!("CARGO_BIN_EXE_sdh2"))
        .arg("run")
        .arg(&path)
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("NOT MET"));
}
