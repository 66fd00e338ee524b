//! Convergence study of the solver settings (step `dt`, substeps) and of the compliant pads'
//! samples per cell: for each setting, the 5 s hold of a 100 g cylinder at mu 0.5 (slip, pad
//! force), the tactile barycentre against a fixture on the flat and the arc part of the
//! fingertip, and the paper's cylinder experiment (stop reason, steps, Qc drop, held). The
//! reference is the finest setting (0.5 ms, 3 x 3 samples a cell). Slow, so ignored by
//! default:
//!
//!     cargo test --release --test sim_convergence -- --ignored --nocapture
//!
//! It fails when the reference slips 0.5 mm, or when a setting at or below the shipped step
//! ([`CONVERGED_STEP_S`], one substep) slips 0.5 mm, moves the tactile barycentre by more
//! than [`BARYCENTRE_TOLERANCE_MM`] from the reference's on the flat part or on the arc, or
//! changes the cylinder experiment's outcome. Coarser steps are printed, not asserted.

use sdh2_testbed::backend::HandBackend;
use sdh2_testbed::cli::bench::run_on_sim;
use sdh2_testbed::hand::{Finger, JointVector};
use sdh2_testbed::kinematics::fk;
use sdh2_testbed::scenario::Scenario;
use sdh2_testbed::sim::{ObjectShape, PhysicsOptions, SimConfig, SimHand};
use sdh2_testbed::tactile::{ContactExtraction, Matrix, extract_contact};
use std::path::Path;

fn ok<T, E: std::fmt::Display>(r: Result<T, E>) -> T {
    r.unwrap_or_else(|e| panic!("{e}"))
}

const CLOSE_DEG: [f64; 7] = [90.0, 6.0, -6.0, -90.0, 0.0, 6.0, -6.0];

fn extraction(c: &SimConfig) -> ContactExtraction {
    ContactExtraction {
        threshold: c.tactile.threshold_counts,
        newtons_per_count: c.tactile.newtons_per_count,
        min_cells: 1,
    }
}

/// One setting of the study.
#[derive(Debug, Clone, Copy)]
struct Setting {
    dt_s: f64,
    substeps: usize,
    samples_per_cell: usize,
}

impl Setting {
    fn apply(&self, p: &mut PhysicsOptions) {
        p.dt_s = self.dt_s;
        p.substeps = self.substeps;
        p.fingertip_pad.samples_per_cell = self.samples_per_cell;
    }
}

/// Close on the default cylinder made 100 g at mu 0.5, hold 5 s: (slip mm, f1 tactile
/// force N, f1 cgx mm).
fn hold(set: Setting) -> (f64, f64, f64) {
    let mut c = SimConfig::default();
    set.apply(&mut c.physics);
    c.object.mass_kg = 0.1;
    c.object.friction = 0.5;
    let mut hand = ok(SimHand::new(&c));
    ok(hand.command_targets(&JointVector::from_deg(CLOSE_DEG)));
    ok(hand.advance(1.0));
    let start = hand.object_pose().position_mm;
    let mut slip: f64 = 0.0;
    for _ in 0..50 {
        ok(hand.advance(0.1));
        let p = hand.object_pose().position_mm;
        let d = (0..3)
            .map(|k| (p[k] - start[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        slip = slip.max(d);
    }
    let layout = Matrix::F1Distal.layout();
    let f = extract_contact(&ok(hand.read_tactile()), &layout, &extraction(&c));
    (slip, f.force_n, f.cgx_mm)
}

/// f1 presses a fixed 5 mm ball touching its fingertip at `cgx`: read cgx minus the cgx of
/// the touching point by FK of the measured joints (mm).
fn barycentre_error(set: Setting, q_deg: [f64; 2], cgx: f64) -> f64 {
    let (prox, dist) = (q_deg[0].to_radians(), q_deg[1].to_radians());
    let touch = ok(fk(Finger::F1, prox, dist, cgx));
    let centre = touch.point + touch.normal * 5.0;
    let mut c = SimConfig {
        gravity_m_s2: [0.0; 3],
        initial_joints_deg: [90.0, q_deg[0], q_deg[1], -90.0, 0.0, -30.0, 0.0],
        ..SimConfig::default()
    };
    set.apply(&mut c.physics);
    c.object.shape = ObjectShape::Sphere { radius_mm: 5.0 };
    c.object.position_mm = [centre.x, 0.0, centre.y];
    c.physics.object_release_force_n = 100.0;
    c.tactile.noise_std_counts = 0.0;
    c.tactile.frame_rate_hz = 500.0;
    let mut hand = ok(SimHand::new(&c));
    ok(hand.command_targets(&JointVector::from_deg([
        90.0,
        q_deg[0] + 3.0,
        q_deg[1],
        -90.0,
        0.0,
        -30.0,
        0.0,
    ])));
    ok(hand.advance(0.5));
    let q = ok(hand.read_joints()).planar();
    let (p1, d1) = q.finger(Finger::F1);
    // Closest surface point to the ball centre, by dense search along the pad.
    let truth = (0..=5000)
        .map(|i| f64::from(i) * 0.01)
        .map(|s| {
            (
                s,
                fk(Finger::F1, p1, d1, s).map_or(f64::INFINITY, |t| (t.point - centre).norm()),
            )
        })
        .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
        .0;
    let layout = Matrix::F1Distal.layout();
    extract_contact(&ok(hand.read_tactile()), &layout, &extraction(&c)).cgx_mm - truth
}

fn cylinder_run(set: Setting) -> (String, u32, f64, bool) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cylinder.toml");
    let mut s = ok(Scenario::load(&path));
    set.apply(&mut s.world.physics);
    let (summary, _) = ok(run_on_sim(&s, s.seed));
    let qc = &summary.qc;
    let drop = match (qc.first(), qc.last()) {
        (Some(a), Some(b)) if *a > 0.0 => (a - b) / a,
        _ => 0.0,
    };
    (
        summary.stop_reason,
        summary.steps,
        drop,
        !summary.object_dropped,
    )
}

/// The largest step the study finds converged at one substep, s: the shipped scenarios'.
const CONVERGED_STEP_S: f64 = 0.005;
/// The samples per cell the scenarios ship with.
const SHIPPED_SAMPLES: usize = 1;
/// How far a converged setting's tactile barycentre may sit from the reference's, mm (a
/// tenth of a 3.4 mm cell).
const BARYCENTRE_TOLERANCE_MM: f64 = 0.34;

#[test]
#[ignore = "slow: a convergence study; run with --ignored"]
fn solver_settings_converge() {
    let at = |dt_s: f64, substeps: usize, samples_per_cell: usize| Setting {
        dt_s,
        substeps,
        samples_per_cell,
    };
    // The finest first (the reference), the scenarios' setting among them, and coarser
    // settings, reported but not asserted.
    let settings = [
        at(0.0005, 1, 3),
        at(0.001, 1, 2),
        at(0.002, 1, 2),
        at(0.002, 1, 1),
        at(0.005, 4, 2),
        at(0.005, 1, 2),
        at(0.005, 1, 1),
        at(0.01, 1, 2),
        at(0.01, 1, 1),
        at(0.02, 1, 1),
    ];
    let mut rows = Vec::new();
    for set in settings {
        let (slip, force, cgx) = hold(set);
        let flat = barycentre_error(set, [10.0, -10.0], 8.0);
        let arc = barycentre_error(set, [10.0, 15.0], 30.0);
        let (stop, steps, drop, held) = cylinder_run(set);
        println!(
            "dt {:.1} ms x {}, {} samples a cell side: hold slip {slip:.4} mm, f1 {force:.3} N at cgx {cgx:.2} mm; barycentre error flat {flat:+.3} arc {arc:+.3} mm; cylinder: {stop} after {steps} steps, qc drop {drop:.3}, held {held}",
            set.dt_s * 1e3,
            set.substeps,
            set.samples_per_cell
        );
        rows.push((set, slip, flat, arc, stop, drop, held));
    }
    // Measured (2026-12-18, compliant pads): the 5 s hold slips 0.0000 mm at every setting
    // (the stick anchors hold; f1 9.4-9.5 N). The barycentre is within 0.05 mm of the
    // reference's with 2 or 3 samples a cell, 0.23 mm (flat) and 0.11 mm (arc) with one, at
    // every step. The cylinder run stops on a worsening after 196-232 steps with a Qc drop of
    // 0.983-0.993 up to 10 ms; at 20 ms it stops after 106 steps (0.889). The scenarios run
    // 5 ms x 1 with one sample a cell: 10 ms holds the cylinder, but the ellipsoid campaign
    // met 185 of 200 against 194 at 5 ms (object released at 3.0 N; README, "Physics").
    let reference = rows[0].clone();
    assert!(reference.1 < 0.5, "reference slip {} mm", reference.1);
    for row in &rows {
        let (set, slip, flat, arc, stop, drop, held) = row.clone();
        if set.dt_s > CONVERGED_STEP_S + 1e-9 || set.samples_per_cell < SHIPPED_SAMPLES {
            continue;
        }
        assert!(slip < 0.5, "slip {row:?}");
        assert!(
            (flat - reference.2).abs() < BARYCENTRE_TOLERANCE_MM
                && (arc - reference.3).abs() < BARYCENTRE_TOLERANCE_MM,
            "barycentre moved with the step {row:?}"
        );
        assert!(held && stop == reference.4, "cylinder run {row:?}");
        assert!(drop > 0.9, "cylinder Qc drop {row:?}");
    }
}
