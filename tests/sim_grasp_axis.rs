//! Two faults a physics change once brought and nothing caught: over the shipped cylinder run
//! the cylinder must not turn about the grasp axis (it once crept 72 degrees and stood on
//! end: the twist friction stopped the spin each step but let gravity's steady torque move
//! it), and the fingertip pads must read the force of a contact line that spans the whole pad
//! (they once read 58 % of it whenever rapier put the line's solver point at a pad edge).
//!
//! Run with `cargo test --release --test sim_grasp_axis`.

use sdh2_testbed::cli::backends::open_backend;
use sdh2_testbed::controller::StepRecord;
use sdh2_testbed::runner::{RunObserver, TickInfo, run};
use sdh2_testbed::scenario::Scenario;
use sdh2_testbed::tactile::Matrix;
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// What the run did to the cylinder and its pads, sampled at every accepted step.
#[derive(Default)]
struct Watch {
    /// Angle between the cylinder's axis and its start direction (y0), deg.
    tilt_deg: f64,
    /// Solver normal force per fingertip pad (matrices 1 and 5) at the last tick, N.
    solver_n: [f64; 2],
    /// Largest tilt seen at an accepted step, deg.
    max_tilt_deg: f64,
    /// Tactile force over solver force, per pad and accepted step.
    ratios: Vec<f64>,
}

impl RunObserver for Watch {
    fn on_tick(&mut self, t: &TickInfo<'_>) {
        if let Some(o) = t.object {
            let [x, _, z, _] = o.orientation_xyzw;
            // The body's y axis in the world: the second column of its rotation matrix.
            let axis_y = 1.0 - 2.0 * (x * x + z * z);
            self.tilt_deg = axis_y.clamp(-1.0, 1.0).acos().to_degrees();
        }
        self.solver_n = [Matrix::F1Distal, Matrix::F2Distal].map(|m| {
            t.ground_truth
                .iter()
                .filter(|c| c.matrix == m)
                .map(|c| c.force_n)
                .sum()
        });
    }

    fn on_step(&mut self, r: &StepRecord) {
        self.max_tilt_deg = self.max_tilt_deg.max(self.tilt_deg);
        for (tactile, solver) in r.pad_force_n.iter().zip(self.solver_n) {
            if solver > 1.0 {
                self.ratios.push(tactile / solver);
            }
        }
    }
}

/// Seeds of the runs: the scenario's own first, then 1-10 without it. Over the shipped run
/// the tilt depends on the path the controller takes, so one seed says little (on the skin
/// that moved with the pad plate, seed 7 tilted 3.4 deg and seed 3 7.4 deg); every seed is
/// bounded, not the median.
const SEEDS: [u64; 10] = [7, 1, 2, 3, 4, 5, 6, 8, 9, 10];

// Measured 2026-12-18 on the compliant pads over the ten seeds (this test prints them):
// largest tilt 0.0 deg on every seed (to 0.1 deg; on the sprung pads 1.7-9.0 deg, median
// 6.8); tactile force over the patch's force (its rubber past the sensing area and its
// friction included): median 0.940, 5th percentile 0.813. Rule (tests/README.md): tilts get
// 3 deg above the measured worst; ratios 0.05 outside the measured value.
/// Worst seed 0.0 deg, plus 3.
const MAX_TILT_DEG: f64 = 3.0;
/// Median 0.0 deg, plus 3.
const MAX_MEDIAN_TILT_DEG: f64 = 3.0;
/// Median ratio 0.940, +-0.05 (within 0.89-0.99; the patch's force is at least the read one).
const MEDIAN_RATIO: std::ops::RangeInclusive<f64> = 0.89..=0.99;
/// 5th percentile 0.813, less 0.05.
const MIN_P5_RATIO: f64 = 0.76;

#[test]
fn the_cylinder_stays_level_and_the_pads_read_the_whole_contact_line() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cylinder.toml");
    let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut tilts = Vec::new();
    let mut r = Vec::new();
    for seed in SEEDS {
        let (mut hand, extraction) = open_backend(&s, seed, None).unwrap_or_else(|e| panic!("{e}"));
        let mut watch = Watch::default();
        let out = run(
            &s,
            &mut hand,
            &extraction,
            &mut watch,
            &AtomicBool::new(false),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert!(!out.object_dropped, "seed {seed}");
        assert!(
            watch.ratios.len() > 100,
            "seed {seed}: {} steps",
            watch.ratios.len()
        );
        tilts.push(watch.max_tilt_deg);
        r.extend(watch.ratios);
    }
    r.sort_by(f64::total_cmp);
    let (lo, median) = (r[r.len() / 20], r[r.len() / 2]);
    let mut sorted = tilts.clone();
    sorted.sort_by(f64::total_cmp);
    let median_tilt = sorted[sorted.len() / 2];
    eprintln!(
        "max tilt per seed {tilts:.1?} deg (median {median_tilt:.1}); tactile/solver force: 5 % {lo:.3}, median {median:.3}, over {} pad readings",
        r.len()
    );
    // The pads' patches hold gravity's torque about the pad normals (twist friction up to
    // mu times the integral of p r) and, once the contacts sit on the curved part of the pads,
    // about the pads' length axes, by the line of loaded samples across each pad's width.
    // Every seed is held to the bound (tests/README.md), the median too.
    let worst_tilt = sorted[sorted.len() - 1];
    assert!(
        worst_tilt <= MAX_TILT_DEG,
        "a seed tilted {worst_tilt:.1} deg, bound {MAX_TILT_DEG}: tilts {tilts:.1?} deg"
    );
    assert!(
        median_tilt <= MAX_MEDIAN_TILT_DEG,
        "median tilt {median_tilt:.1} deg, bound {MAX_MEDIAN_TILT_DEG}: tilts {tilts:.1?} deg"
    );
    // The pad image carries the solver's normal force less what falls where the collider has
    // no cell (the masked corners of rows 0-4, where the real fingertip narrows, and the pad
    // beyond the sensing rows) and the thresholded quantisation: measured median 0.95, 5th
    // percentile 0.78 (one hull per pad: 0.82 and 0.72). The old skin window, centred on a
    // solver point at a pad edge, read 0.58 of it.
    assert!(MEDIAN_RATIO.contains(&median), "median ratio {median:.3}");
    assert!(lo >= MIN_P5_RATIO, "5th percentile {lo:.3}");
}
