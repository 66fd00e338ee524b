//! Real-time factor of the simulated SDH2: the two-finger cylinder grasp held against gravity,
//! with a full tactile frame (patch model, noise, threshold, 12-bit) produced every physics
//! step. Run with `cargo bench --bench sim_realtime`; the real-time factor is printed at the
//! end (simulated seconds per wall second), next to criterion's time per 0.1 simulated s.

use criterion::{Criterion, criterion_group, criterion_main};
use sdh2_testbed::backend::HandBackend;
use sdh2_testbed::hand::JointVector;
use sdh2_testbed::sim::{SimConfig, SimHand};
use std::hint::black_box;
use std::time::Instant;

const SIM_CHUNK_S: f64 = 0.1;

fn grasped(dt_s: f64, substeps: usize) -> Option<SimHand> {
    let mut c = SimConfig::default();
    c.physics.dt_s = dt_s;
    c.physics.substeps = substeps;
    c.tactile.frame_rate_hz = 1.0 / dt_s; // a new frame every step
    let mut hand = SimHand::new(&c).ok()?;
    hand.command_targets(&JointVector::from_deg([
        90.0, 6.0, -6.0, -90.0, 0.0, 6.0, -6.0,
    ]))
    .ok()?;
    hand.advance(1.0).ok()?;
    hand.object_released().then_some(hand)
}

fn bench(c: &mut Criterion) {
    let mut report = Vec::new();
    for (dt_s, substeps) in [(0.002, 4), (0.001, 4), (0.001, 8)] {
        let Some(mut hand) = grasped(dt_s, substeps) else {
            eprintln!("sim_realtime: the grasp failed for dt {dt_s} s, {substeps} substeps");
            continue;
        };
        let name = format!(
            "cylinder_grasp_0.1s_dt{}ms_{}substeps",
            dt_s * 1000.0,
            substeps
        );
        c.bench_function(&name, |b| b.iter(|| black_box(hand.advance(SIM_CHUNK_S))));
        let t0 = Instant::now();
        let sim_s = 5.0;
        if hand.advance(sim_s).is_ok() {
            report.push((dt_s, substeps, sim_s / t0.elapsed().as_secs_f64()));
        }
    }
    for (dt_s, substeps, rtf) in report {
        eprintln!(
            "sim_realtime: dt {} ms, {substeps} substeps, frames every step: real-time factor {rtf:.0}",
            dt_s * 1000.0
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
