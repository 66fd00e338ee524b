//! One manipulation step of the controller: sensed FK of both contacts, Qc, and the plan
//! (force regulation, independent step, expected contacts, follower IK, friction test).
//! Target: under 2 microseconds, also with the online gradient estimator.

use criterion::{Criterion, criterion_group, criterion_main};
use sdh2_testbed::controller::{
    Controller, ControllerParams, Event, GradientSource, MeasureKind, Observation, QualityParams,
    StepInput, alternating_independent, plan_step,
};
use sdh2_testbed::grasp::{BaseMeasure, Weights, comfort_index};
use sdh2_testbed::hand::{Finger, JointVector, PlanarJoints};
use sdh2_testbed::kinematics::fk;
use sdh2_testbed::tactile::PadContact;
use std::hint::black_box;

/// Panics with the error if FK or the plan fails: the bench times the successful step only
/// (the pose and contacts below are one the plan accepts).
fn step(p: &ControllerParams, q: PlanarJoints, cgx: [f64; 2], k: u32) -> f64 {
    let (a, b) = q.finger(Finger::F1);
    let (c, d) = q.finger(Finger::F2);
    let p1 = fk(Finger::F1, a, b, cgx[0]).unwrap_or_else(|e| panic!("fk f1: {e}"));
    let p2 = fk(Finger::F2, c, d, cgx[1]).unwrap_or_else(|e| panic!("fk f2: {e}"));
    let dist = (p1.point - p2.point).norm();
    let qc = comfort_index(&q);
    let input = StepInput {
        k,
        independent: alternating_independent(k, 0),
        joints: q,
        cgx_mm: cgx,
        grasp_force_n: 3.97,
        distance_mm: dist,
    };
    let plan = plan_step(p, &input).unwrap_or_else(|e| panic!("plan_step at k = {k}: {e:?}"));
    qc + plan.distance_mm
}

fn bench(c: &mut Criterion) {
    let p = ControllerParams::default();
    // Step 1 of the shipped cylinder run (`sdh2 run scenarios/cylinder.toml --summary`):
    // a pose and contacts the plan accepts. (The pose used before, [30, -5, 28, -3] deg with
    // cgx 12 / 14 mm, failed the friction test, so the bench timed the error path.)
    let q = PlanarJoints::from_deg([-10.727, 34.448, -16.331, 35.042]);
    let cgx = [27.736, 25.945];
    for k in 0..2 {
        step(&p, q, cgx, k);
    }
    c.bench_function("controller_step_fk_ik_friction_qc", |b| {
        let mut k = 0u32;
        b.iter(|| {
            k = k.wrapping_add(1);
            step(black_box(&p), black_box(q), black_box(cgx), k)
        })
    });
    // The whole state machine tick that senses and plans a step (settle bound 1 tick).
    let params = ControllerParams {
        settle: sdh2_testbed::controller::SettleParams {
            min_ticks: 0,
            max_ticks: 1,
            tolerance_deg: 0.01,
        },
        open_deg: [-10.727, 34.448, -16.331, 35.042],
        max_steps: 1_000_000,
        qc_tolerance: 1.0,
        ..ControllerParams::default()
    };
    let pad = |cgx_mm| PadContact {
        in_contact: true,
        cgx_mm,
        cgy_mm: 0.0,
        force_n: 3.97,
        area_mm2: 11.56,
        cells: 1,
    };
    let obs = Observation {
        joints: JointVector::ZERO.with_planar(q),
        pads: [pad(cgx[0]), pad(cgx[1])],
    };
    let settled = || {
        let mut ctl = Controller::new(params.clone()).unwrap_or_else(|e| panic!("{e}"));
        ctl.update(&obs); // opened
        ctl.update(&obs); // grasped -> settling
        ctl
    };
    // The timed tick senses and accepts a step; a stop (an error path) fails the bench.
    let events = settled().update(&obs).events;
    assert!(
        events.iter().any(|e| matches!(e, Event::StepAccepted(_)))
            && !events.iter().any(|e| matches!(e, Event::Stopped(_))),
        "the timed tick does not accept a step: {events:?}"
    );
    c.bench_function("controller_update_sensing_tick", |b| {
        b.iter_batched(
            settled,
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
    let online_settled = || {
        let mut ctl = Controller::new(online.clone()).unwrap_or_else(|e| panic!("{e}"));
        ctl.update(&obs); // opened
        ctl.update(&obs); // grasped -> settling
        for i in 0..4 {
            // Sensing ticks at joints near the timed pose: the estimator has samples, and
            // the timed tick's step from the last one is an RLS update. (The joints used
            // before, [30, -5, 28, -3] deg and nearby, failed the friction test at the first
            // tick, so the bench timed a stopped controller.)
            let t = f64::from(4 - i) * 0.3;
            let qi = PlanarJoints::from_deg([
                -10.727 - t,
                34.448 + t,
                -16.331 - 0.5 * t,
                35.042 + 0.5 * t,
            ]);
            let events = ctl
                .update(&Observation {
                    joints: JointVector::ZERO.with_planar(qi),
                    ..obs
                })
                .events;
            assert!(
                !events.iter().any(|e| matches!(e, Event::Stopped(_))),
                "setup tick {i} stops: {events:?}"
            );
        }
        ctl
    };
    // As above, the timed online tick must sense, accept and plan a step.
    let events = online_settled().update(&obs).events;
    assert!(
        events.iter().any(|e| matches!(e, Event::StepAccepted(_)))
            && !events.iter().any(|e| matches!(e, Event::Stopped(_))),
        "the timed online tick does not accept a step: {events:?}"
    );
    c.bench_function("controller_update_sensing_tick_online_gradient", |b| {
        b.iter_batched(
            online_settled,
            |mut ctl| ctl.update(black_box(&obs)),
            criterion::BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
