//! parry has no exact ellipsoid: the simulator uses a convex hull with vertices `facet_deg`
//! apart. This shows what the resolution does to the barycenter trace: f1 presses an
//! ellipsoid fixture that is slowly pitched about y0, so the contact rolls along the pad.
//! The pad image comes from the exact ellipsoid (the skin model); the hull only places the
//! solver contact and carries the force. With the contacts right (an ellipsoid's world is in
//! millimetres, see `sim::units`) a 10 deg hull gives the same smooth trace as a 2 deg one.
//! In metres, where parry misplaced contacts on the pad's arc, the 10 deg hull's trace jumped
//! twice as far per frame as the 2 deg one's, which this test used to assert as the effect of
//! the facets.
//!
//! Run with `cargo test --release --test sim_ellipsoid -- --nocapture` to see the numbers.

use sdh2_testbed::backend::HandBackend;
use sdh2_testbed::hand::{Finger, JointVector};
use sdh2_testbed::kinematics::fk;
use sdh2_testbed::sim::{ObjectShape, SimConfig, SimHand};
use sdh2_testbed::tactile::{ContactExtraction, MatrixLayout, extract_contact};

fn ok<T, E: std::fmt::Display>(r: Result<T, E>) -> T {
    r.unwrap_or_else(|e| panic!("{e}"))
}

/// The cgx trace (one value per tactile frame) while the fixture pitches from -15 to +15 deg.
fn trace(facet_deg: f64) -> Vec<f64> {
    let semi = [15.0, 25.0, 20.0];
    let q: [f64; 7] = [90.0, 10.0, -10.0, -90.0, 0.0, -30.0, 0.0];
    let touch = ok(fk(Finger::F1, q[1].to_radians(), q[2].to_radians(), 10.0));
    let centre = touch.point + touch.normal * semi[0];
    let mut c = SimConfig {
        gravity_m_s2: [0.0; 3],
        initial_joints_deg: q,
        ..SimConfig::default()
    };
    c.object.shape = ObjectShape::Ellipsoid {
        semi_axes_mm: semi,
        facet_deg,
    };
    c.object.position_mm = [centre.x, 0.0, centre.y];
    c.physics.object_release_force_n = 100.0;
    // Frictionless, so that the trace shows geometry only: with friction the pitching fixture
    // drags the compliant fingertip along (stick-slip), which hides the facets.
    c.object.friction = 0.0;
    c.tactile.noise_std_counts = 0.0;
    let ex = ContactExtraction {
        threshold: c.tactile.threshold_counts,
        newtons_per_count: c.tactile.newtons_per_count,
        min_cells: 1,
    };
    let m = MatrixLayout::of(1).unwrap_or_else(|| unreachable!());
    let mut hand = ok(SimHand::new(&c));
    let mut press = q;
    // 0.5 deg past the touch: the stiff servos squeeze the pad by about 1 mm (with the soft
    // servos of before, 3 deg gave a similar force).
    press[1] += 0.5;
    ok(hand.command_targets(&JointVector::from_deg(press)));
    let pitch = |t: f64| -15.0 + 30.0 * t;
    ok(hand.move_fixture(c.object.position_mm, [0.0, pitch(0.0), 0.0]));
    ok(hand.advance(0.3));
    let mut out = Vec::new();
    let steps = 500; // 1 s of pitching at 2 ms steps
    let mut last_stamp = u32::MAX;
    for k in 1..=steps {
        ok(hand.move_fixture(
            c.object.position_mm,
            [0.0, pitch(f64::from(k) / f64::from(steps)), 0.0],
        ));
        ok(hand.advance(c.physics.dt_s));
        let f = ok(hand.read_tactile());
        if f.timestamp_ms != last_stamp {
            last_stamp = f.timestamp_ms;
            let pc = extract_contact(&f, &m, &ex);
            // A facet edge passing under the pad can part the contact for a frame.
            if pc.in_contact {
                out.push(pc.cgx_mm);
            }
        }
    }
    out
}

/// Largest deviation of the trace from its least-squares straight line, mm.
fn roughness(t: &[f64]) -> f64 {
    let n = t.len() as f64;
    let xs: Vec<f64> = (0..t.len()).map(|i| i as f64).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / n, t.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(t).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    let b = sxy / sxx;
    xs.iter()
        .zip(t)
        .map(|(x, y)| (y - (my + b * (x - mx))).abs())
        .fold(0.0, f64::max)
}

fn max_step(t: &[f64]) -> f64 {
    t.windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn ellipsoid_barycenter_traces_are_smooth_at_any_hull_resolution() {
    let coarse = trace(10.0);
    let fine = trace(2.0);
    let span = |t: &[f64]| {
        t.iter().cloned().fold(f64::MIN, f64::max) - t.iter().cloned().fold(f64::MAX, f64::min)
    };
    for (name, t) in [("10 deg", &coarse), ("2 deg", &fine)] {
        eprintln!(
            "facet {name}: {} frames, cgx span {:.2} mm, largest frame-to-frame step {:.3} mm, largest deviation from a line {:.3} mm",
            t.len(),
            span(t),
            max_step(t),
            roughness(t)
        );
    }
    assert!(
        fine.len() >= 28 && coarse.len() >= 20,
        "frames in contact: {} fine, {} coarse",
        fine.len(),
        coarse.len()
    );
    assert!(span(&fine) > 1.0, "the contact must roll along the pad");
    for (name, t) in [("10 deg", &coarse), ("2 deg", &fine)] {
        // Under a tenth of a texel per frame, and no bump off the trace's line.
        assert!(
            max_step(t) < 0.35,
            "{name} facets: step {} in {t:?}",
            max_step(t)
        );
        assert!(
            roughness(t) < 0.3,
            "{name} facets: {} off a line",
            roughness(t)
        );
    }
    assert!(
        (span(&coarse) - span(&fine)).abs() < 0.3,
        "the contact rolls {} mm on the 10 deg hull, {} mm on the 2 deg one",
        span(&coarse),
        span(&fine)
    );
}
