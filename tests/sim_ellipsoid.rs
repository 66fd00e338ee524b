//! The rolling contact on an exact ellipsoid: f1 presses an ellipsoid fixture that is slowly
//! pitched about y0, so the contact rolls along the pad. The barycentre read from each
//! tactile frame must follow, smoothly, the pad point where the ellipsoid reaches deepest,
//! found here by a dense search along the pad (FK of the measured joints) on the ellipsoid's
//! closed form. (With the former convex hulls this test compared a 10 deg hull's trace with
//! a 2 deg one's.)
//!
//! Run with `cargo test --release --test sim_ellipsoid -- --nocapture` to see the numbers.

use sdh2_testbed::backend::HandBackend;
use sdh2_testbed::hand::{Finger, JointVector};
use sdh2_testbed::kinematics::fk;
use sdh2_testbed::sim::{ObjectShape, SimConfig, SimHand};
use sdh2_testbed::tactile::{ContactExtraction, Matrix, extract_contact};

fn ok<T, E: std::fmt::Display>(r: Result<T, E>) -> T {
    r.unwrap_or_else(|e| panic!("{e}"))
}

/// Exact signed distance (mm, negative inside) of a point `q` (object frame) to the
/// ellipsoid `semi`. The closest surface point is `q_i a_i^2 / (a_i^2 + t)` for the root t of
/// `sum (a_i q_i / (a_i^2 + t))^2 = 1`, which decreases in t: t > 0 outside, between
/// `-min a_i^2` (over the axes where q_i != 0) and 0 inside. Bisection.
fn ellipsoid_sdf(semi: [f64; 3], q: [f64; 3]) -> f64 {
    let f = |t: f64| {
        (0..3)
            .map(|i| (semi[i] * q[i] / (semi[i] * semi[i] + t)).powi(2))
            .sum::<f64>()
            - 1.0
    };
    let inside = f(0.0) < 0.0;
    let (mut lo, mut hi) = if inside {
        let amin = (0..3)
            .filter(|&i| q[i] != 0.0)
            .map(|i| semi[i] * semi[i])
            .fold(f64::INFINITY, f64::min);
        (-amin, 0.0)
    } else {
        let r = (0..3).map(|i| (semi[i] * q[i]).powi(2)).sum::<f64>().sqrt();
        (0.0, r)
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    let t = 0.5 * (lo + hi);
    let d = (0..3)
        .map(|i| (q[i] - q[i] * semi[i] * semi[i] / (semi[i] * semi[i] + t)).powi(2))
        .sum::<f64>()
        .sqrt();
    if inside { -d } else { d }
}

/// The (read, true) cgx pairs, one per tactile frame in contact, while the fixture pitches
/// from -15 to +15 deg.
fn trace() -> Vec<(f64, f64)> {
    let semi = [15.0, 25.0, 20.0];
    let q: [f64; 7] = [90.0, 10.0, -10.0, -90.0, 0.0, -30.0, 0.0];
    let touch = ok(fk(Finger::F1, q[1].to_radians(), q[2].to_radians(), 10.0));
    let centre = touch.point + touch.normal * semi[0];
    let mut c = SimConfig {
        gravity_m_s2: [0.0; 3],
        initial_joints_deg: q,
        ..SimConfig::default()
    };
    c.object.shape = ObjectShape::Ellipsoid { semi_axes_mm: semi };
    c.object.position_mm = [centre.x, 0.0, centre.y];
    c.physics.object_release_force_n = 100.0;
    // Frictionless, so that the trace shows geometry only: with friction the pitching fixture
    // drags the compliant fingertip along (stick-slip).
    c.object.friction = 0.0;
    c.tactile.noise_std_counts = 0.0;
    let ex = ContactExtraction {
        threshold: c.tactile.threshold_counts,
        newtons_per_count: c.tactile.newtons_per_count,
        min_cells: 1,
    };
    let m = Matrix::F1Distal.layout();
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
        let pitch_deg = pitch(f64::from(k) / f64::from(steps));
        ok(hand.move_fixture(c.object.position_mm, [0.0, pitch_deg, 0.0]));
        ok(hand.advance(c.physics.dt_s));
        let f = ok(hand.read_tactile());
        if f.timestamp_ms != last_stamp {
            last_stamp = f.timestamp_ms;
            let pc = extract_contact(&f, &m, &ex);
            if pc.in_contact {
                let q = ok(hand.read_joints()).planar();
                let (p1, d1) = q.finger(Finger::F1);
                // World to object frame: undo the pitch about y.
                let (sn, cs) = pitch_deg.to_radians().sin_cos();
                let depth = |s: f64| {
                    fk(Finger::F1, p1, d1, s).map_or(f64::INFINITY, |t| {
                        let (x, z) = (t.point.x - centre.x, t.point.y - centre.y);
                        ellipsoid_sdf(semi, [cs * x - sn * z, 0.0, sn * x + cs * z])
                    })
                };
                let truth = (0..=5000)
                    .map(|i| f64::from(i) * 0.01)
                    .map(|s| (s, depth(s)))
                    .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
                    .0;
                out.push((pc.cgx_mm, truth));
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
fn the_barycenter_follows_the_rolling_contact_on_an_exact_ellipsoid() {
    // The truth's distance: exact on the axes, inside and out, and off them.
    let semi = [15.0, 25.0, 20.0];
    assert!((ellipsoid_sdf(semi, [16.0, 0.0, 0.0]) - 1.0).abs() < 1e-9);
    assert!((ellipsoid_sdf(semi, [0.0, 0.0, 19.0]) + 1.0).abs() < 1e-9);
    assert!((ellipsoid_sdf(semi, [14.0, 0.0, 0.0]) + 1.0).abs() < 1e-9);
    // A point 2 mm out along the normal at (15 cos 0.5, 0, 20 sin 0.5).
    let (x, z) = (15.0 * 0.5f64.cos(), 20.0 * 0.5f64.sin());
    let n = [x / 225.0, 0.0, z / 400.0];
    let len = (n[0] * n[0] + n[2] * n[2]).sqrt();
    let out = [x + 2.0 * n[0] / len, 0.0, z + 2.0 * n[2] / len];
    assert!((ellipsoid_sdf(semi, out) - 2.0).abs() < 1e-9);
    let pairs = trace();
    let read: Vec<f64> = pairs.iter().map(|p| p.0).collect();
    let truth: Vec<f64> = pairs.iter().map(|p| p.1).collect();
    let span = |t: &[f64]| {
        t.iter().cloned().fold(f64::MIN, f64::max) - t.iter().cloned().fold(f64::MAX, f64::min)
    };
    let worst = pairs.iter().map(|(r, t)| (r - t).abs()).fold(0.0, f64::max);
    eprintln!(
        "{} frames, cgx span {:.2} mm (true {:.2}), largest frame-to-frame step {:.3} mm, largest deviation from a line {:.3} mm, largest error {worst:.3} mm",
        read.len(),
        span(&read),
        span(&truth),
        max_step(&read),
        roughness(&read)
    );
    assert!(read.len() >= 28, "frames in contact: {}", read.len());
    assert!(span(&truth) > 1.0, "the contact must roll along the pad");
    // Under a tenth of a texel per frame, and no bump off the trace's line.
    assert!(
        max_step(&read) < 0.35,
        "step {} in {read:?}",
        max_step(&read)
    );
    assert!(roughness(&read) < 0.3, "{} off a line", roughness(&read));
    // Where the geometry says (0.15 mm measured), and rolling as far.
    assert!(worst < 0.3, "read {read:?}, true {truth:?}");
    assert!(
        (span(&read) - span(&truth)).abs() < 0.3,
        "rolls {} mm, the geometry says {} mm",
        span(&read),
        span(&truth)
    );
}
