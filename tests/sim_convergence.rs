//! Convergence study of the solver settings (step `dt`, substeps): for each setting, the
//! 5 s hold of the default cylinder (slip, pad force), the tactile barycentre against a
//! fixture on the flat and the arc part of the fingertip, and the paper's cylinder experiment
//! (stop reason, steps, Qc drop, held). The reference is the finest setting. Slow, so
//! ignored by default:
//!
//!     cargo test --release --test sim_convergence -- --ignored --nocapture
//!
//! It fails when the finest setting slips a millimetre, or when a setting whose solver
//! substep is 1.25 ms or less (the scenarios run 5 ms x 4) slips a millimetre, moves the
//! tactile barycentre by 0.1 mm from the reference's or from the truth by 0.1 mm on the flat
//! part or on the arc, or changes the cylinder experiment's outcome. Coarser substeps are
//! printed, not asserted.

use sdh2_testbed::backend::HandBackend;
use sdh2_testbed::cli::bench::run_on_sim;
use sdh2_testbed::hand::{Finger, JointVector};
use sdh2_testbed::kinematics::fk;
use sdh2_testbed::scenario::Scenario;
use sdh2_testbed::sim::{ObjectShape, SimConfig, SimHand};
use sdh2_testbed::tactile::{ContactExtraction, MatrixLayout, extract_contact};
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

/// Close on the default cylinder, hold 5 s: (slip mm, f1 tactile force N, f1 cgx mm).
fn hold(dt_s: f64, substeps: usize) -> (f64, f64, f64) {
    let mut c = SimConfig::default();
    c.physics.dt_s = dt_s;
    c.physics.substeps = substeps;
    c.physics.twist_friction_radius_mm = 3.0;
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
    let layout = MatrixLayout::of(1).unwrap_or_else(|| panic!("matrix 1"));
    let f = extract_contact(&ok(hand.read_tactile()), &layout, &extraction(&c));
    (slip, f.force_n, f.cgx_mm)
}

/// f1 presses a fixed 5 mm ball touching its fingertip at `cgx`: read cgx minus the cgx of
/// the touching point by FK of the measured joints (mm).
fn barycentre_error(dt_s: f64, substeps: usize, q_deg: [f64; 2], cgx: f64) -> f64 {
    let (prox, dist) = (q_deg[0].to_radians(), q_deg[1].to_radians());
    let touch = ok(fk(Finger::F1, prox, dist, cgx));
    let centre = touch.point + touch.normal * 5.0;
    let mut c = SimConfig {
        gravity_m_s2: [0.0; 3],
        initial_joints_deg: [90.0, q_deg[0], q_deg[1], -90.0, 0.0, -30.0, 0.0],
        ..SimConfig::default()
    };
    c.physics.dt_s = dt_s;
    c.physics.substeps = substeps;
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
    let layout = MatrixLayout::of(1).unwrap_or_else(|| panic!("matrix 1"));
    extract_contact(&ok(hand.read_tactile()), &layout, &extraction(&c)).cgx_mm - truth
}

fn cylinder_run(dt_s: f64, substeps: usize) -> (String, u32, f64, bool) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cylinder.toml");
    let mut s = ok(Scenario::load(&path));
    s.world.physics.dt_s = dt_s;
    s.world.physics.substeps = substeps;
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

/// The largest solver substep (dt / substeps) that the study finds converged, s: the
/// shipped scenarios' 5 ms x 4 sits on it.
const CONVERGED_SUBSTEP_S: f64 = 0.00125;

#[test]
#[ignore = "slow: a convergence study; run with --ignored"]
fn solver_settings_converge() {
    // The finest first (the reference), the scenarios' setting (5 ms x 4) among them, and
    // settings with coarser substeps, reported but not asserted.
    let settings = [
        (0.0005, 4),
        (0.001, 4),
        (0.002, 4),
        (0.002, 2),
        (0.004, 4),
        (0.005, 4),
        (0.01, 8),
        (0.002, 1),
        (0.005, 2),
    ];
    let mut rows = Vec::new();
    for (dt, sub) in settings {
        let (slip, force, cgx) = hold(dt, sub);
        let flat = barycentre_error(dt, sub, [10.0, -10.0], 8.0);
        let arc = barycentre_error(dt, sub, [10.0, 15.0], 30.0);
        let (stop, steps, drop, held) = cylinder_run(dt, sub);
        println!(
            "dt {:.1} ms x {sub}: hold slip {slip:.4} mm, f1 {force:.3} N at cgx {cgx:.2} mm; barycentre error flat {flat:+.3} arc {arc:+.3} mm; cylinder: {stop} after {steps} steps, qc drop {drop:.3}, held {held}",
            dt * 1e3
        );
        rows.push((dt, sub, slip, flat, arc, stop, drop, held));
    }
    // Measured (2026-12-17, skin compressed along its own normal): slip over the 5 s hold
    // 0.34 mm at 0.5 ms x 4, 0.06-0.46 mm for every setting with substeps of 1.25 ms or less
    // (0.32 mm at 5 ms x 4), 2.3 mm at 2 ms x 1, and the object lost at 5 ms x 2. The
    // barycentre error is within 0.012 mm of the truth at every setting, flat and arc (the
    // arc's was -0.53..-0.59 mm while the skin moved with the pad plate along the link's x).
    // This covers the default cylinder only: near the edge of a campaign an outcome can also
    // move with dt itself (README, "Performance").
    let reference = rows[0].clone();
    assert!(reference.2 < 1.0, "reference slip {} mm", reference.2);
    for row in &rows {
        let (dt, sub, slip, flat, arc, stop, drop, held) = row.clone();
        if dt / sub as f64 > CONVERGED_SUBSTEP_S + 1e-9 {
            continue;
        }
        assert!(slip < 1.0, "slip {row:?}");
        assert!(
            (flat - reference.3).abs() < 0.1 && (arc - reference.4).abs() < 0.1,
            "barycentre moved with the step {row:?}"
        );
        // Both parts within 0.1 mm, a thirtieth of a 3.4 mm texel.
        assert!(flat.abs() < 0.1 && arc.abs() < 0.1, "barycentre {row:?}");
        assert!(held && stop == reference.5, "cylinder run {row:?}");
        assert!(drop > 0.9, "cylinder Qc drop {row:?}");
    }
}
