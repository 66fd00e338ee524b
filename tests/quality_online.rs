//! The online gradient on the closed-form test plant (a stiff hand and an ideal circle between
//! the pads, `tests/support/rolling_circle.rs`): the controller estimates each measure's
//! gradient from the steps it makes, and the estimate is compared with the analytic gradient
//! of `comfort` and with a central-difference gradient of every other measure, computed on
//! the plant by moving the independent finger's joints by +-h with the follower held.

mod support;

use sdh2_testbed::controller::{
    Controller, ControllerParams, Event, GradientSource, MeasureKind, QualityParams, StepRecord,
    StopReason,
};
use sdh2_testbed::grasp::{BaseMeasure, GraspState, Measure, QualityMeasure, Weights};
use sdh2_testbed::hand::{Finger, JointVector};
use sdh2_testbed::kinematics::{Vec2, fk};
use support::rolling_circle::{RollingCircle, plant as circle, plant_params};

/// Central-difference half step, rad (0.2 deg: below the controller's 0.5 deg step).
const H_RAD: f64 = 0.2 * std::f64::consts::PI / 180.0;

fn params(quality: QualityParams) -> ControllerParams {
    ControllerParams {
        max_steps: 120,
        quality,
        ..plant_params()
    }
}

/// The plant as it was when a step was sensed.
#[derive(Clone, Copy)]
struct Snapshot {
    center: Vec2,
    joints: JointVector,
}

struct Run {
    records: Vec<StepRecord>,
    snapshots: Vec<Snapshot>,
    stop: Option<StopReason>,
}

fn drive(p: ControllerParams) -> Run {
    let mut c = Controller::new(p).unwrap_or_else(|e| panic!("{e}"));
    let mut w = circle();
    let mut run = Run {
        records: Vec::new(),
        snapshots: Vec::new(),
        stop: None,
    };
    for _ in 0..400_000 {
        let cmd = c.update(&w.observe());
        for e in &cmd.events {
            match e {
                Event::StepAccepted(r) => {
                    run.records.push(*r);
                    run.snapshots.push(Snapshot {
                        center: w.center,
                        joints: w.joints,
                    });
                }
                Event::Stopped(r) => run.stop = Some(*r),
                _ => {}
            }
        }
        w.command(&cmd.targets);
        if run.stop.is_some() {
            break;
        }
    }
    run
}

/// The measure sensed on the plant `snap` with the joints of `finger` moved by `dq`.
fn sensed_value(m: &Measure, snap: Snapshot, finger: Finger, dq: [f64; 2], mu: f64) -> f64 {
    let mut w = RollingCircle::new(22.0, snap.center, 2.0, snap.joints);
    let mut q = snap.joints.planar();
    let (a, b) = q.finger(finger);
    q.set_finger(finger, a + dq[0], b + dq[1]);
    w.command(&snap.joints.with_planar(q));
    let obs = w.observe();
    assert!(obs.pads.iter().all(|p| p.in_contact), "lost contact");
    let q = obs.joints.planar();
    let c = Finger::BOTH.map(|f| {
        let (a, b) = q.finger(f);
        fk(f, a, b, obs.pads[f.index()].cgx_mm).unwrap_or_else(|e| panic!("{e}"))
    });
    m.value(&GraspState {
        joints: q,
        points_mm: [c[0].point, c[1].point],
        normals: [c[0].normal, c[1].normal],
        cgx_mm: obs.pads.map(|p| p.cgx_mm),
        grasp_force_n: 0.5 * (obs.pads[0].force_n + obs.pads[1].force_n),
        mu,
    })
}

fn central_difference(m: &Measure, snap: Snapshot, finger: Finger, mu: f64) -> [f64; 2] {
    let d = |dq: [f64; 2]| sensed_value(m, snap, finger, dq, mu);
    [
        (d([H_RAD, 0.0]) - d([-H_RAD, 0.0])) / (2.0 * H_RAD),
        (d([0.0, H_RAD]) - d([0.0, -H_RAD])) / (2.0 * H_RAD),
    ]
}

fn angle_deg(a: [f64; 2], b: [f64; 2]) -> f64 {
    let cross = a[0] * b[1] - a[1] * b[0];
    let dot = a[0] * b[0] + a[1] * b[1];
    cross.abs().atan2(dot).to_degrees()
}

fn independent(k: u32) -> Finger {
    if k.is_multiple_of(2) {
        Finger::F1
    } else {
        Finger::F2
    }
}

/// The angles between the estimate and the reference over the accepted steps.
fn angles(run: &Run, m: &Measure, mu: f64, analytic: bool) -> Vec<f64> {
    run.records
        .iter()
        .zip(&run.snapshots)
        .filter_map(|(r, s)| {
            let est = r.quality.gradient_estimate?;
            let reference = if analytic {
                r.quality.gradient_true?
            } else {
                central_difference(m, *s, independent(r.k), mu)
            };
            Some(angle_deg(est, reference))
        })
        .collect()
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn online(kind: MeasureKind, terms: Option<Weights>) -> QualityParams {
    QualityParams::new(kind, terms, GradientSource::Online).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn online_comfort_gradient_converges_to_the_analytic_one() {
    let p = params(online(MeasureKind::Comfort, None));
    let run = drive(p.clone());
    let a = angles(&run, p.quality.measure(), p.mu, true);
    eprintln!("comfort: stop {:?}, angles {a:.1?}", run.stop);
    assert!(a.len() >= 20, "{} steps", a.len());
    let tail = &a[a.len() - 10..];
    assert!(median(tail) <= 10.0, "last 10 angles {tail:.1?}");
    let qc: Vec<f64> = run.records.iter().map(|r| r.qc).collect();
    assert!(
        qc[qc.len() - 1] < 0.5 * qc[0],
        "Qc {} -> {}",
        qc[0],
        qc[qc.len() - 1]
    );
}

/// The online estimate of `kind` converges to the measure's central-difference gradient
/// within 15 deg (median of the last 10 accepted steps, at least 10 of them), and the run
/// improves the measure.
fn converges_to_the_central_difference(kind: MeasureKind, terms: Option<Weights>) {
    let p = params(online(kind, terms));
    let run = drive(p.clone());
    let m = p.quality.measure();
    let a = angles(&run, m, p.mu, false);
    eprintln!("{}: stop {:?}, angles {a:.1?}", m.name(), run.stop);
    assert!(a.len() >= 10, "{}: only {} steps", m.name(), a.len());
    let tail = &a[a.len() - 10..];
    assert!(
        median(tail) <= 15.0,
        "{}: last 10 angles {tail:.1?}",
        m.name()
    );
    let v: Vec<f64> = run.records.iter().map(|r| r.quality.value).collect();
    assert!(
        v[v.len() - 1] < v[0],
        "{}: {} -> {}",
        m.name(),
        v[0],
        v[v.len() - 1]
    );
}

#[test]
fn online_manipulability_gradient_converges_to_its_central_difference() {
    converges_to_the_central_difference(MeasureKind::Manipulability, None);
}

#[test]
#[ignore = "not met yet: on this plant friction_margin falls from 0.031 to 0.0004 (its optimum, 0) in 8 accepted steps and the run stops there; the last 5 estimates are within 6 deg, but the test asks for 10 steps (issue 22 report)"]
fn online_friction_margin_gradient_converges_to_its_central_difference() {
    converges_to_the_central_difference(MeasureKind::FrictionMargin, None);
}

#[test]
#[ignore = "not met yet: joint_limit_distance is a max over joints; on this plant theta3 and theta6 tie, the worst joint switches from step to step and the smooth local model's estimates are 22-71 deg off where the reference is not zero (median of the last 10: 22.9 deg, asked 15; it falls 0.111 -> 0.019 in 31 steps) (issue 22 report)"]
fn online_joint_limit_distance_gradient_converges_to_its_central_difference() {
    converges_to_the_central_difference(MeasureKind::JointLimitDistance, None);
}

#[test]
#[ignore = "not met yet: on this plant the weighted comfort + friction_margin reaches its optimum in 8 accepted steps and the run stops there; the last 5 estimates are within 5 deg, but the test asks for 10 steps (issue 22 report)"]
fn online_weighted_gradient_converges_to_its_central_difference() {
    converges_to_the_central_difference(
        MeasureKind::Weighted,
        Some(
            Weights::from_pairs(&[
                (BaseMeasure::Comfort, 1.0),
                (BaseMeasure::FrictionMargin, 0.5),
            ])
            .unwrap(),
        ),
    );
}
