//! One manipulation step of the controller: sensed FK of both contacts, Qc, and the plan
//! (force regulation, independent step, expected contacts, follower IK, friction test).
//! Target: under 2 microseconds, also with the online gradient estimator.

use criterion::{Criterion, criterion_group, criterion_main};
use sdh2_testbed::controller::{
    Controller, ControllerParams, GradientSource, MeasureKind, Observation, QualityParams,
    StepInput, alternating_independent, plan_step,
};
use sdh2_testbed::grasp::{BaseMeasure, Weights, comfort_index};
use sdh2_testbed::hand::{Finger, JointVector, PlanarJoints};
use sdh2_testbed::kinematics::fk;
use sdh2_testbed::tactile::PadContact;
use std::hint::black_box;

fn step(p: &ControllerParams, q: PlanarJoints, cgx: [f64; 2], k: u32) -> f64 {
    let (a, b) = q.finger(Finger::F1);
    let (c, d) = q.finger(Finger::F2);
    let p1 = fk(Finger::F1, a, b, cgx[0]).map(|c| c.point);
    let p2 = fk(Finger::F2, c, d, cgx[1]).map(|c| c.point);
    let dist = match (p1, p2) {
        (Ok(x), Ok(y)) => (x - y).norm(),
        _ => return f64::NAN,
    };
    let qc = comfort_index(&q);
    let input = StepInput {
        k,
        independent: alternating_independent(k, 0),
        joints: q,
        cgx_mm: cgx,
        grasp_force_n: 2.0,
        distance_mm: dist,
    };
    match plan_step(p, &input) {
        Ok(plan) => qc + plan.distance_mm,
        Err(_) => qc,
    }
}

fn bench(c: &mut Criterion) {
    let p = ControllerParams::default();
    let q = PlanarJoints::from_deg([30.0, -5.0, 28.0, -3.0]);
    c.bench_function("controller_step_fk_ik_friction_qc", |b| {
        let mut k = 0u32;
        b.iter(|| {
            k = k.wrapping_add(1);
            step(black_box(&p), black_box(q), black_box([12.0, 14.0]), k)
        })
    });
    // The whole state machine tick that senses and plans a step (settle bound 1 tick).
    let params = ControllerParams {
        settle: sdh2_testbed::controller::SettleParams {
            min_ticks: 0,
            max_ticks: 1,
            tolerance_deg: 0.01,
        },
        open_deg: [30.0, -5.0, 28.0, -3.0],
        max_steps: 1_000_000,
        qc_tolerance: 1.0,
        ..ControllerParams::default()
    };
    let pad = |cgx_mm| PadContact {
        in_contact: true,
        cgx_mm,
        cgy_mm: 0.0,
        force_n: 2.0,
        area_mm2: 11.56,
        cells: 1,
    };
    let obs = Observation {
        joints: JointVector::ZERO.with_planar(q),
        pads: [pad(12.0), pad(14.0)],
    };
    c.bench_function("controller_update_sensing_tick", |b| {
        b.iter_batched(
            || {
                let mut ctl = Controller::new(params.clone()).unwrap_or_else(|e| panic!("{e}"));
                ctl.update(&obs); // opened
                ctl.update(&obs); // grasped -> settling
                ctl
            },
            |mut ctl| ctl.update(black_box(&obs)),
            criterion::BatchSize::SmallInput,
        )
    });
    // The same tick driven by a measure without a closed form, with the online gradient:
    // all four built-in measures, one RLS update and the planned step along the estimate.
    // The tick is taken after a few steps, so that the estimator has samples.
    let online = ControllerParams {
        quality: QualityParams::new(
            MeasureKind::Weighted,
            Some(
                Weights::from_pairs(&[
                    (BaseMeasure::Comfort, 1.0),
                    (BaseMeasure::FrictionMargin, 0.5),
                    (BaseMeasure::Manipulability, 0.5),
                ])
                .unwrap_or_else(|e| panic!("{e}")),
            ),
            GradientSource::Online,
        )
        .unwrap_or_else(|e| panic!("{e}")),
        ..params.clone()
    };
    c.bench_function("controller_update_sensing_tick_online_gradient", |b| {
        b.iter_batched(
            || {
                let mut ctl = Controller::new(online.clone()).unwrap_or_else(|e| panic!("{e}"));
                ctl.update(&obs); // opened
                ctl.update(&obs); // grasped -> settling
                for i in 0..4 {
                    // Sensing ticks at other joints: the estimator has samples, and the
                    // measured tick's step from the last one is an RLS update.
                    let t = f64::from(i + 1) * 0.3;
                    let qi = PlanarJoints::from_deg([30.0 + t, -5.0 - t, 28.0 + 0.5 * t, -3.0]);
                    ctl.update(&Observation {
                        joints: JointVector::ZERO.with_planar(qi),
                        ..obs
                    });
                }
                ctl
            },
            |mut ctl| ctl.update(black_box(&obs)),
            criterion::BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
