//! The simulated SDH2's servos and fingertip pads against their stated parameters: free-space
//! tracking, a blocked finger bounded by its motor-current limit, and the pad's force against
//! its compression.
//!
//! Run with `cargo test --release --test sim_actuators`.

use sdh2_testbed::backend::{GroundTruth, HandBackend};
use sdh2_testbed::hand::{Axis, Finger, JointVector};
use sdh2_testbed::sim::{MotorOptions, PadOptions, SimConfig, SimHand};
use sdh2_testbed::tactile::Matrix;

fn ok<T, E: std::fmt::Display>(r: Result<T, E>) -> T {
    r.unwrap_or_else(|e| panic!("{e}"))
}

/// The open pose of the shipped scenarios: f1 and f2 at (-25, 35) deg, thumb parked.
const OPEN_DEG: [f64; 7] = [90.0, -25.0, 35.0, -90.0, 0.0, -25.0, 35.0];
const PLANAR: [Axis; 4] = [
    Axis::F1Proximal,
    Axis::F1Distal,
    Axis::F2Proximal,
    Axis::F2Distal,
];

/// The fingers with gravity and the object far away.
fn free_space() -> SimConfig {
    let mut c = SimConfig {
        initial_joints_deg: OPEN_DEG,
        ..SimConfig::default()
    };
    c.object.position_mm = [33.0, 0.0, 600.0];
    c
}

/// A frictionless cylinder (r = 26 mm) held as a fixture that never lets go, in front of the
/// open fingers, no gravity: forces on the pads are normal forces only.
fn fixture() -> SimConfig {
    let mut c = SimConfig {
        initial_joints_deg: OPEN_DEG,
        gravity_m_s2: [0.0; 3],
        ..SimConfig::default()
    };
    c.physics.object_release_force_n = 100.0;
    c.object.friction = 0.0;
    c.object.position_mm = [42.0, 0.0, 116.0];
    c
}

fn deg(hand: &mut SimHand, a: Axis) -> f64 {
    ok(hand.read_joints()).get(a).to_degrees()
}

#[test]
fn servos_reach_free_space_targets_within_0_2_deg_and_settle_within_0_3_s() {
    // The controller's step sizes: 0.5 deg (independent finger) up to 3 deg (the follower's
    // largest step), in both directions, all four opposed-finger axes at once.
    for step in [0.5, -0.5, 3.0, -3.0] {
        let c = free_space();
        let mut hand = ok(SimHand::new(&c));
        ok(hand.command_targets(&JointVector::from_deg(OPEN_DEG)));
        ok(hand.advance(0.5));
        let mut target = OPEN_DEG;
        for a in PLANAR {
            target[a.index()] += step;
        }
        ok(hand.command_targets(&JointVector::from_deg(target)));
        ok(hand.advance(0.3));
        let at: Vec<f64> = PLANAR.iter().map(|&a| deg(&mut hand, a)).collect();
        ok(hand.advance(0.1));
        for (i, &a) in PLANAR.iter().enumerate() {
            let err = at[i] - target[a.index()];
            assert!(
                err.abs() <= 0.2,
                "step {step}: {a:?} is {err:.3} deg off its target after 0.3 s"
            );
            let drift = deg(&mut hand, a) - at[i];
            assert!(
                drift.abs() <= 0.02,
                "step {step}: {a:?} still moving after 0.3 s ({drift:.4} deg in 0.1 s)"
            );
        }
    }
}

/// Torque of f1's pad forces about its proximal axis (the world origin, along y), N*m.
fn f1_proximal_torque_nm(hand: &SimHand) -> f64 {
    hand.ground_truth_contacts()
        .iter()
        .filter(|c| c.matrix.finger() == Some(Finger::F1))
        .map(|c| {
            // The object pushes the pad against the contact normal (pad -> object).
            let f = c.normal.map(|n| -n * c.force_n);
            let p = c.point_mm.map(|x| x / 1000.0);
            // (p x f)_y = p_z f_x - p_x f_z
            p[2] * f[0] - p[0] * f[2]
        })
        .sum()
}

fn f1_force_n(hand: &SimHand) -> f64 {
    hand.ground_truth_contacts()
        .iter()
        .filter(|c| c.matrix.finger() == Some(Finger::F1))
        .map(|c| c.force_n)
        .sum()
}

/// Push f1 into the fixture with its proximal target `deep_deg` beyond the open pose.
fn blocked(current_a: f64, deep_deg: f64) -> SimHand {
    let mut c = fixture();
    c.physics.current_limit_a = current_a;
    let mut hand = ok(SimHand::new(&c));
    let mut q = OPEN_DEG;
    q[Axis::F1Proximal.index()] += deep_deg;
    ok(hand.command_targets(&JointVector::from_deg(q)));
    ok(hand.advance(1.5));
    hand
}

#[test]
fn a_blocked_finger_pushes_with_its_current_limited_torque_and_no_more() {
    let rated = MotorOptions::SDH2_PROXIMAL.max_torque_nm;
    for current_a in [0.25, 0.5] {
        let limit = rated * current_a;
        let hand = blocked(current_a, 40.0);
        let tau = f1_proximal_torque_nm(&hand).abs();
        assert!(
            (tau - limit).abs() <= 0.1 * limit,
            "{current_a} A: pad forces give {tau:.3} N*m about the proximal axis, limit {limit:.3}"
        );
        // Commanding the finger further in does not raise the force: it is a force source.
        let deeper = blocked(current_a, 60.0);
        let (f, g) = (f1_force_n(&hand), f1_force_n(&deeper));
        assert!(f > 0.5, "{current_a} A: no contact force ({f} N)");
        assert!(
            (f - g).abs() <= 0.05 * f,
            "{current_a} A: {f:.3} N at +40 deg, {g:.3} N at +60 deg"
        );
    }
}

fn pad_force(hand: &SimHand, matrix: Matrix) -> f64 {
    hand.ground_truth_contacts()
        .iter()
        .filter(|c| c.matrix == matrix)
        .map(|c| c.force_n)
        .sum()
}

/// The fingertip pad is an elastic foundation: pressed by a cylinder across its width, its
/// force grows as the indentation to the power 3/2 (a line contact on a Winkler layer,
/// F = k_a w (4/3) sqrt(2 R_eff) d^(3/2)), and no stiffer than the layer calibrated to
/// `PadOptions::stiffness_n_per_mm` allows (the cylinder's 15 mm radius against the
/// reference 26 mm on the flat: the default cylinder meets the arc, so R_eff is smaller).
#[test]
fn fingertip_pad_force_follows_the_elastic_foundation() {
    let k = PadOptions::SDH2.stiffness_n_per_mm;
    let mut seen = Vec::new();
    // Close each finger in 0.1 deg steps until its distal pad touches the fixture, then
    // squeeze by growing amounts; read the pads' normal force on each distal pad against
    // that pad's deepest indentation.
    let c = fixture();
    let mut touch = OPEN_DEG;
    {
        let mut hand = ok(SimHand::new(&c));
        for (a, m) in [
            (Axis::F1Proximal, Matrix::F1Distal),
            (Axis::F2Proximal, Matrix::F2Distal),
        ] {
            for _ in 0..400 {
                if pad_force(&hand, m) > 0.05 {
                    break;
                }
                touch[a.index()] += 0.1;
                ok(hand.command_targets(&JointVector::from_deg(touch)));
                ok(hand.advance(0.05));
            }
        }
    }
    for extra_deg in [0.2, 0.4, 0.7] {
        let mut hand = ok(SimHand::new(&c));
        let mut q = touch;
        for a in [Axis::F1Proximal, Axis::F2Proximal] {
            q[a.index()] += extra_deg;
        }
        ok(hand.command_targets(&JointVector::from_deg(q)));
        ok(hand.advance(1.5));
        let compression = hand.pad_compression_mm();
        for matrix in [Matrix::F1Distal, Matrix::F2Distal] {
            let force = pad_force(&hand, matrix);
            if force > 0.2 {
                seen.push((matrix, compression[matrix.index()], force));
            }
        }
    }
    assert!(seen.len() >= 4, "too few loaded pads: {seen:?}");
    for m in [Matrix::F1Distal, Matrix::F2Distal] {
        let mine: Vec<_> = seen.iter().filter(|s| s.0 == m).collect();
        // From the lightest to the heaviest press. Measured 1.47 (f1) and 1.57 (f2): 1.5
        // exactly for a continuous layer; the samples a cell apart and the arc move it. A
        // linear spring gives 1, a point contact (a ball) 2.
        let (Some(&&(_, x0, f0)), Some(&&(_, x1, f1))) = (mine.first(), mine.last()) else {
            panic!("matrix {m} never loaded: {seen:?}");
        };
        let exponent = (f1 / f0).ln() / (x1 / x0).ln();
        assert!(
            (1.35..1.75).contains(&exponent),
            "matrix {m}: force exponent {exponent:.2} ({seen:?})"
        );
        // The reference contact's law, F = 1.5 k d^(3/2) / sqrt(d_ref) at d_ref = 1.75 mm:
        // a 15 mm cylinder on the arc is softer than the 26 mm one on the flat.
        for &&(_, x, f) in &mine {
            let reference = k / 1.5 * 1.75f64.powf(-0.5) * x.powf(1.5) * 1.5;
            assert!(
                f < reference,
                "matrix {m}: {f:.3} N at {x:.3} mm, reference {reference:.3} N"
            );
        }
    }
    // The loads differ, so this is a slope, not one point.
    let (lo, hi) = seen
        .iter()
        .fold((f64::MAX, 0.0f64), |(lo, hi), s| (lo.min(s.2), hi.max(s.2)));
    assert!(hi > 1.5 * lo, "{seen:?}");
}
