//! The compliant fingertip pads in the simulated hand: the tactile image is the pressure
//! field that pushes the object.
//!
//! Run with `cargo test --release --test sim_pads`.

use sdh2_testbed::backend::HandBackend;
use sdh2_testbed::hand::{Axis, JointVector};
use sdh2_testbed::sim::{SimConfig, SimHand};
use sdh2_testbed::tactile::{ContactExtraction, Matrix, extract_contact};

fn ok<T, E: std::fmt::Display>(r: Result<T, E>) -> T {
    r.unwrap_or_else(|e| panic!("{e}"))
}

const OPEN_DEG: [f64; 7] = [90.0, -25.0, 35.0, -90.0, 0.0, -25.0, 35.0];

/// The shipped cylinder (r = 26 mm, where the scenario puts it) held as a fixture, no
/// gravity, the image without noise or threshold.
fn fixture() -> SimConfig {
    let mut c = SimConfig {
        initial_joints_deg: OPEN_DEG,
        gravity_m_s2: [0.0; 3],
        ..SimConfig::default()
    };
    c.physics.dt_s = 0.005;
    c.physics.object_release_force_n = 100.0;
    c.object.position_mm = [38.0, 0.0, 116.0];
    c.tactile.noise_std_counts = 0.0;
    c.tactile.threshold_counts = 0;
    c
}

#[test]

fn the_image_reads_the_force_the_compliant_pads_apply_to_1_percent() {
    let extraction = ContactExtraction {
        threshold: 0,
        newtons_per_count: fixture().tactile.newtons_per_count,
        min_cells: 1,
    };
    let mut checked = 0;
    for squeeze_deg in [14.0, 16.0, 18.0, 20.0] {
        let mut hand = ok(SimHand::new(&fixture()));
        let mut q = OPEN_DEG;
        for a in [Axis::F1Proximal, Axis::F2Proximal] {
            q[a.index()] += squeeze_deg;
        }
        ok(hand.command_targets(&JointVector::from_deg(q)));
        ok(hand.advance(1.5));
        // A frame is published at 30 Hz from the step's forces; step to one.
        let frame = ok(hand.read_tactile());
        let forces = hand.compliant_pad_forces_n();
        for m in [Matrix::F1Distal, Matrix::F2Distal] {
            let layout = m.layout();
            let read = extract_contact(&frame, &layout, &extraction).force_n;
            let (sensed, unsensed) = forces[m.index()];
            eprintln!(
                "squeeze {squeeze_deg}: matrix {m}: sensed {sensed:.4} N, unsensed {unsensed:.4} N, read {read:.4} N"
            );
            if sensed < 0.2 {
                continue;
            }
            checked += 1;
            assert!(
                (read - sensed).abs() <= 0.01 * sensed,
                "squeeze {squeeze_deg} deg, matrix {m}: the sensing area applies {sensed:.4} N (the rubber beyond it {unsensed:.4} N), its image reads {read:.4} N"
            );
        }
    }
    assert!(checked >= 4, "too few loaded pads ({checked})");
}
