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
        self.solver_n = [1, 5].map(|m| {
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

#[test]
fn the_cylinder_stays_level_and_the_pads_read_the_whole_contact_line() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cylinder.toml");
    let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let (mut hand, extraction) = open_backend(&s, s.seed, None).unwrap_or_else(|e| panic!("{e}"));
    let mut watch = Watch::default();
    let out = run(
        &s,
        &mut hand,
        &extraction,
        &mut watch,
        &AtomicBool::new(false),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(!out.object_dropped);
    assert!(watch.ratios.len() > 100, "{} steps", watch.ratios.len());
    let mut r = watch.ratios.clone();
    r.sort_by(f64::total_cmp);
    let (lo, median) = (r[r.len() / 20], r[r.len() / 2]);
    eprintln!(
        "max tilt {:.2} deg; tactile/solver force: 5 % {lo:.3}, median {median:.3}, over {} pad readings",
        watch.max_tilt_deg,
        r.len()
    );
    // Static twist friction (mu N r = 0.7 * ~3.5 N * 3 mm, about 7 N mm per pad) holds
    // gravity's torque about the pad normals. Once the contacts sit on the curved part of the
    // pads, their normals no longer point along the grasp axis and gravity also tips the
    // cylinder about the pad's length axis. A pad that is one hull resists that with a single
    // solver point, which it cannot: the cylinder turned 27 deg over the run (38 deg with the
    // axis drives). Cut into three strips (`PadOptions::strips`) each pad holds the line at
    // three points across its width: measured 0.97 deg.
    assert!(
        watch.max_tilt_deg < 5.0,
        "tilt {:.1} deg",
        watch.max_tilt_deg
    );
    // The pad image carries the solver's normal force less what falls where the collider has
    // no cell (the masked corners of rows 0-4, where the real fingertip narrows, and the pad
    // beyond the sensing rows) and the thresholded quantisation: measured median 0.95, 5th
    // percentile 0.78 (one hull per pad: 0.82 and 0.72). The old skin window, centred on a
    // solver point at a pad edge, read 0.58 of it.
    assert!((0.75..=1.05).contains(&median), "median ratio {median:.3}");
    assert!(lo >= 0.65, "5th percentile {lo:.3}");
}
