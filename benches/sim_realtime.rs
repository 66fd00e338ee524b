//! Real-time factor of the simulated SDH2: the two-finger cylinder grasp held against gravity,
//! with a full tactile frame (the pads' pressure field per cell, noise, threshold, 12-bit) produced every
//! physics step, plus the default 30 frames/s for comparison, and the same hold of an
//! exact ellipsoid (semi-axes 15 x 25 x 20 mm) at the scenarios' setting. Run with
//! `cargo bench --bench sim_realtime`; the real-time factor (simulated seconds per wall
//! second, over 5 simulated s) is printed at the end, next to criterion's time per 0.1
//! simulated s. Also the MuJoCo anchor scene ([`Pinch`]): on the compliant pads, 1000 steps
//! of 1 ms and 100 steps of 35 ms (its coarsest holding step) per iteration, and on the rigid
//! pads 1000 steps of 1 ms;
//! `sdh2 bench pinch` gives the same figure as steps/s for the side-by-side comparison.
//! A scene that cannot be built, a grasp that does not hold, or a step that fails panics
//! with the reason: the bench exits non-zero rather than skip or time an error.

use criterion::{Criterion, criterion_group, criterion_main};
use sdh2_testbed::backend::HandBackend;
use sdh2_testbed::hand::JointVector;
use sdh2_testbed::sim::{ObjectShape, Pinch, PinchOptions, PinchPads, SimConfig, SimHand};
use std::hint::black_box;
use std::time::Instant;

const SIM_CHUNK_S: f64 = 0.1;

/// The grasp every case times: both fingers closed on the object for 1 simulated s. Panics
/// with the reason if the scene cannot be built or the grasp does not hold, so a broken scene
/// fails the bench instead of being skipped.
fn grasped(dt_s: f64, substeps: usize, frame_rate_hz: f64, shape: Option<ObjectShape>) -> SimHand {
    let what = format!("dt {dt_s} s, {substeps} substeps, shape {shape:?}");
    let mut c = SimConfig::default();
    if let Some(shape) = shape {
        c.object.shape = shape;
    }
    c.physics.dt_s = dt_s;
    c.physics.substeps = substeps;
    c.tactile.frame_rate_hz = frame_rate_hz;
    let mut hand = SimHand::new(&c).unwrap_or_else(|e| panic!("sim_realtime: scene ({what}): {e}"));
    hand.command_targets(&JointVector::from_deg([
        90.0, 6.0, -6.0, -90.0, 0.0, 6.0, -6.0,
    ]))
    .unwrap_or_else(|e| panic!("sim_realtime: close ({what}): {e}"));
    hand.advance(1.0)
        .unwrap_or_else(|e| panic!("sim_realtime: grasp ({what}): {e}"));
    assert!(
        hand.object_released(),
        "sim_realtime: the grasp ({what}) does not hold the object"
    );
    hand
}

fn bench(c: &mut Criterion) {
    let mut report = Vec::new();
    let options = PinchOptions::default();
    let mut pinch = Pinch::new(options)
        .unwrap_or_else(|| panic!("sim_realtime: the pinch scene refuses {options:?}"));
    pinch.step(1000);
    c.bench_function("pinch_1000_steps_dt1ms", |b| {
        b.iter(|| pinch.step(black_box(1000)))
    });
    // The compliant pinch at its coarsest holding step, and the rigid pads at 1 ms.
    for (name, options) in [
        (
            "pinch_100_steps_dt35ms",
            PinchOptions {
                dt_s: 0.035,
                ..PinchOptions::default()
            },
        ),
        (
            "pinch_rigid_1000_steps_dt1ms",
            PinchOptions {
                pads: PinchPads::Rigid,
                ..PinchOptions::default()
            },
        ),
    ] {
        let mut p = Pinch::new(options)
            .unwrap_or_else(|| panic!("sim_realtime: the pinch scene refuses {options:?}"));
        let n = (1.0 / options.dt_s).round() as u64;
        p.step(n);
        let steps = if options.dt_s > 0.01 { 100 } else { 1000 };
        c.bench_function(name, |b| b.iter(|| p.step(black_box(steps))));
    }
    // The scenarios' setting (5 ms x 4) first, then finer ones.
    let ellipsoid = ObjectShape::Ellipsoid {
        semi_axes_mm: [15.0, 25.0, 20.0],
    };
    let cases = [
        (0.005, 4, false, None),
        (0.005, 4, true, None),
        (0.002, 4, true, None),
        (0.001, 4, true, None),
        (0.002, 4, false, None),
        (0.005, 4, false, Some(ellipsoid)),
    ];
    for (dt_s, substeps, every_step, shape) in cases {
        let rate_hz = if every_step { 1.0 / dt_s } else { 30.0 };
        let frames = if every_step {
            "frames_every_step"
        } else {
            "frames_30hz"
        };
        let object = if shape.is_some() {
            "ellipsoid"
        } else {
            "cylinder"
        };
        let mut hand = grasped(dt_s, substeps, rate_hz, shape);
        let name = format!(
            "{object}_grasp_0.1s_dt{}ms_{substeps}substeps_{frames}",
            dt_s * 1000.0
        );
        c.bench_function(&name, |b| {
            b.iter(|| {
                hand.advance(black_box(SIM_CHUNK_S))
                    .unwrap_or_else(|e| panic!("sim_realtime: {name}: {e}"))
            })
        });
        let t0 = Instant::now();
        let sim_s = 5.0;
        hand.advance(sim_s)
            .unwrap_or_else(|e| panic!("sim_realtime: {name}, 5 s hold: {e}"));
        report.push((name, sim_s / t0.elapsed().as_secs_f64()));
    }
    for (name, rtf) in report {
        eprintln!("sim_realtime: {name}: real-time factor {rtf:.0}");
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
