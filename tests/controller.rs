//! The controller driven tick by tick by a kinematic stand-in (a stiff hand and an ideal
//! circle between the pads), and synthetic observations built for each stop reason.

mod support;

use sdh2_testbed::controller::{
    Controller, ControllerParams, Event, Observation, Phase, StepInput, StepRecord, StopReason,
    plan_step,
};
use sdh2_testbed::grasp::comfort_index;
use sdh2_testbed::hand::{Finger, JointVector, PlanarJoints};
use sdh2_testbed::tactile::PadContact;
use support::rolling_circle::RollingCircle;

struct Log {
    records: Vec<StepRecord>,
    stop: Option<StopReason>,
    grasped: bool,
    final_targets: JointVector,
}

use support::rolling_circle::{plant as circle, plant_params as params};

/// Drive the controller; `hook` may change the world or the controller before each tick.
fn drive(
    c: &mut Controller,
    w: &mut RollingCircle,
    max_ticks: usize,
    mut hook: impl FnMut(usize, &mut Controller, &mut RollingCircle, &[StepRecord]),
) -> Log {
    let mut log = Log {
        records: Vec::new(),
        stop: None,
        grasped: false,
        final_targets: JointVector::ZERO,
    };
    for tick in 0..max_ticks {
        hook(tick, c, w, &log.records);
        let cmd = c.update(&w.observe());
        for e in &cmd.events {
            match e {
                Event::StepAccepted(r) => log.records.push(*r),
                Event::Stopped(r) => log.stop = Some(*r),
                Event::Grasped { .. } => log.grasped = true,
                Event::Opened | Event::RolesSwapped { .. } | Event::ExplorationUndone { .. } => {}
            }
        }
        w.command(&cmd.targets);
        log.final_targets = cmd.targets;
        if log.stop.is_some() {
            break;
        }
    }
    log
}

fn controller(p: ControllerParams) -> Controller {
    Controller::new(p).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn rolling_circle_run_improves_comfort_and_alternates_roles() {
    let mut c = controller(params());
    let mut w = circle();
    let log = drive(&mut c, &mut w, 200_000, |_, _, _, _| {});
    assert!(log.grasped, "the grasp phase must end");
    let n = log.records.len();
    assert!(n > 20, "only {n} steps, stop {:?}", log.stop);
    let qc: Vec<f64> = log.records.iter().map(|r| r.qc).collect();
    for w in qc.windows(2) {
        assert!(
            w[1] <= w[0],
            "Qc rose over accepted steps: {} -> {}",
            w[0],
            w[1]
        );
    }
    assert!(qc[n - 1] < 0.5 * qc[0], "Qc {} -> {}", qc[0], qc[n - 1]);
    // Roles alternate: from an even step k, f1's targets moved toward 0 by at most 0.5 deg
    // per joint; from an odd one, f2's did.
    for pair in log.records.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let ind = if a.k % 2 == 0 { [0, 1] } else { [2, 3] };
        for j in ind {
            let (from, to) = (a.targets_deg[j], b.targets_deg[j]);
            let moved = from.abs() - to.abs();
            assert!(
                (-1e-9..=0.5 + 1e-9).contains(&moved),
                "step {}: joint {j} {from} -> {to}",
                a.k
            );
            assert!(from * to >= -1e-12, "joint {j} crossed 0: {from} -> {to}");
        }
    }
    // The object stays held: both pads report contact at every accepted step.
    assert!(
        log.records
            .iter()
            .all(|r| r.pad_force_n.iter().all(|&f| f > 0.0))
    );
    assert!(log.stop.is_some());
}

#[test]
fn force_regulation_fires_in_both_directions() {
    // Raise Fmin above the held force: the controller must squeeze (d shrinks by lambda,
    // force rises); then drop Fmax below it: it must release (d grows, force falls).
    // Releasing opens the fingers and may raise Qc; the quality stop is relaxed here so that
    // this test isolates force regulation.
    let mut c = controller(ControllerParams {
        qc_tolerance: 1.0,
        ..params()
    });
    let mut w = circle();
    let mut phase = 0;
    let log = drive(&mut c, &mut w, 200_000, |_, c, _, rec| {
        let Some(last) = rec.last() else { return };
        if phase == 0 && last.k >= 4 {
            let p = ControllerParams {
                min_force_n: 5.0,
                max_force_n: 9.0,
                ..c.params().clone()
            };
            c.set_params(p).unwrap_or_else(|e| panic!("{e}"));
            phase = 1;
        } else if phase == 1 && last.grasp_force_n > 5.0 {
            let p = ControllerParams {
                min_force_n: 0.5,
                max_force_n: 1.5,
                max_steps: last.k + 12,
                ..c.params().clone()
            };
            c.set_params(p).unwrap_or_else(|e| panic!("{e}"));
            phase = 2;
        }
    });
    assert_eq!(
        phase, 2,
        "the squeeze never raised the force above 5 N: {:?}",
        log.stop
    );
    let d: Vec<(f64, f64)> = log
        .records
        .iter()
        .map(|r| (r.distance_mm, r.planned_distance_mm))
        .collect();
    // d_(k+1) is planned from the sensed d_k: planned(k+1) - sensed(k) is -lambda, 0 or
    // +lambda.
    let squeezes = d
        .windows(2)
        .filter(|w| (w[1].1 - w[0].0 + 1.0).abs() < 1e-9)
        .count();
    let releases = d
        .windows(2)
        .filter(|w| (w[1].1 - w[0].0 - 1.0).abs() < 1e-9)
        .count();
    assert!(
        d.windows(2).all(|w| [-1.0, 0.0, 1.0]
            .iter()
            .any(|l| (w[1].1 - w[0].0 - l).abs() < 1e-9)),
        "a planned distance is not the sensed one plus -lambda, 0 or +lambda: {d:?}"
    );
    assert!(
        squeezes >= 1 && releases >= 1,
        "squeezes {squeezes}, releases {releases}, stop {:?}: {d:?}",
        log.stop
    );
    let last = log.records.last().unwrap_or_else(|| unreachable!());
    assert!(
        last.grasp_force_n < 5.0,
        "release did not lower the force: {}",
        last.grasp_force_n
    );
}

#[test]
fn step_limit_stops_with_its_reason() {
    let mut c = controller(ControllerParams {
        max_steps: 5,
        ..params()
    });
    let mut w = circle();
    let log = drive(&mut c, &mut w, 200_000, |_, _, _, _| {});
    assert_eq!(log.stop, Some(StopReason::StepLimit { steps: 5 }));
    assert_eq!(log.records.len(), 6); // steps 0..=5
}

#[test]
fn stop_request_ends_at_the_next_step() {
    let mut c = controller(params());
    let mut w = circle();
    let log = drive(&mut c, &mut w, 200_000, |_, c, _, rec| {
        if rec.len() == 8 {
            c.request_stop();
        }
    });
    assert_eq!(log.stop, Some(StopReason::StopRequested));
    // Requested after step 7 was accepted: step 8 is never sensed.
    assert_eq!(log.records.len(), 8);
}

#[test]
fn losing_a_pad_contact_stops_with_contact_lost() {
    let mut c = controller(params());
    let mut w = circle();
    let log = drive(&mut c, &mut w, 200_000, |_, _, w, rec| {
        if rec.len() == 3 {
            w.pad2_alive = false;
        }
    });
    assert_eq!(
        log.stop,
        Some(StopReason::ContactLost { finger: Finger::F2 })
    );
}

#[test]
fn no_object_means_grasp_failed() {
    let mut c = controller(params());
    let mut w = circle();
    w.present = false;
    let log = drive(&mut c, &mut w, 200_000, |_, _, _, _| {});
    assert_eq!(log.stop, Some(StopReason::GraspFailed));
    assert!(log.records.is_empty());
}

#[test]
fn zero_friction_stops_on_the_friction_limit() {
    let mut c = controller(ControllerParams {
        mu: 0.0,
        ..params()
    });
    let mut w = circle();
    let log = drive(&mut c, &mut w, 200_000, |_, _, _, _| {});
    assert!(
        matches!(log.stop, Some(StopReason::FrictionLimit { alpha_deg, .. }) if alpha_deg == 0.0),
        "{:?}",
        log.stop
    );
    assert_eq!(log.records.len(), 1);
}

/// A hand that never moves: the observation is fixed, only the commanded state evolves.
fn frozen_observation(q_deg: [f64; 4], cgx: [f64; 2], force: f64) -> Observation {
    let pad = |cgx_mm| PadContact {
        in_contact: true,
        cgx_mm,
        cgy_mm: 0.0,
        force_n: force,
        area_mm2: 11.56,
        cells: 1,
    };
    Observation {
        joints: JointVector::ZERO.with_planar(PlanarJoints::from_deg(q_deg)),
        pads: [pad(cgx[0]), pad(cgx[1])],
    }
}

/// Get a controller past the grasp phase with a frozen observation.
fn grasped(p: ControllerParams, obs: &Observation) -> Controller {
    let open = frozen_observation(p.open_deg, [10.0, 10.0], 0.0);
    let mut c = controller(p);
    c.update(&open); // opened
    c.update(obs); // grasped (force >= Fd)
    c
}

#[test]
fn growing_distance_ends_unreachable() {
    // Force always above Fmax, lambda 20 mm, no step bound: d grows until the follower's
    // expected contact leaves its workspace.
    let p = ControllerParams {
        lambda_mm: 20.0,
        max_follower_step_deg: 90.0,
        mu: 10.0,
        ..params()
    };
    let obs = frozen_observation([20.0, 10.0, 20.0, 10.0], [10.0, 10.0], 10.0);
    let mut c = grasped(p, &obs);
    let mut stop = None;
    for _ in 0..10_000 {
        if let Some(Event::Stopped(r)) = c.update(&obs).events.last() {
            stop = Some(*r);
            break;
        }
    }
    assert!(
        matches!(stop, Some(StopReason::UnreachableContact { .. })),
        "{stop:?}"
    );
}

#[test]
fn worsened_quality_rolls_back_to_the_previous_contacts() {
    let p = params();
    let good = frozen_observation([-8.0, 25.0, -8.0, 25.0], [20.0, 20.0], 2.0);
    let mut c = grasped(p, &good);
    let mut first_targets = None;
    for _ in 0..200 {
        let cmd = c.update(&good);
        if cmd
            .events
            .iter()
            .any(|e| matches!(e, Event::StepAccepted(r) if r.k == 0))
        {
            first_targets = Some(cmd.targets);
            break;
        }
    }
    let step0 = first_targets.unwrap_or_else(|| panic!("step 0 never accepted"));
    // Now the hand reports joints further from 0: Qc worsens at the next step.
    let worse = frozen_observation([-12.0, 25.0, -8.0, 25.0], [20.0, 20.0], 2.0);
    let mut stop = None;
    for _ in 0..500 {
        let cmd = c.update(&worse);
        if let Some(Event::Stopped(r)) = cmd.events.last() {
            stop = Some((*r, cmd.targets));
            break;
        }
    }
    let (reason, targets) = stop.unwrap_or_else(|| panic!("no stop"));
    assert!(
        matches!(reason, StopReason::QualityWorsened { qc, previous_qc, .. } if qc > previous_qc),
        "{reason:?}"
    );
    // Step 0's accepted command was planned from step 0's targets; the roll-back returns to
    // the commanded joints of step 0, i.e. the grasp targets, not the planned step-1 ones.
    assert_ne!(targets, step0);
    let grasp_targets = c.full_targets(&PlanarJoints::from_deg(params().open_deg));
    assert_eq!(targets, grasp_targets);
}

/// Grasp on `good`, accept step 0, then feed `bad` until the controller has sensed it once.
/// Returns what it did with the bad reading ("resensing", "rolling_back", "contact_lost" or
/// "other") and, when it re-senses, the next step it accepts on `good` again (it must not stop
/// meanwhile).
fn after_one_bad_reading(
    p: ControllerParams,
    good: &Observation,
    bad: &Observation,
) -> (&'static str, Option<u32>) {
    let mut c = grasped(p, good);
    let accepted = (0..200).any(|_| {
        c.update(good)
            .events
            .iter()
            .any(|e| matches!(e, Event::StepAccepted(_)))
    });
    assert!(accepted, "step 0 never accepted");
    let mut seen = None;
    for _ in 0..200 {
        c.update(bad);
        seen = match c.phase() {
            Phase::Settling { ticks: 0 } => Some("resensing"),
            Phase::RollingBack { .. } => Some("rolling_back"),
            Phase::Done(StopReason::ContactLost { .. }) => Some("contact_lost"),
            Phase::Done(_) => Some("other"),
            _ => None,
        };
        if seen.is_some() {
            break;
        }
    }
    let seen = seen.unwrap_or_else(|| panic!("the bad reading was never sensed"));
    if seen != "resensing" {
        return (seen, None);
    }
    let mut next = None;
    for _ in 0..200 {
        let cmd = c.update(good);
        next = cmd.events.iter().find_map(|e| match e {
            Event::StepAccepted(r) => Some(r.k),
            _ => None,
        });
        if next.is_some() {
            break;
        }
        assert!(c.stop_reason().is_none(), "{:?}", c.stop_reason());
    }
    (seen, next)
}

/// A resting grasp, and the same grasp read with f1's proximal joint 4 deg further from 0.
fn good_and_worse() -> (Observation, Observation) {
    (
        frozen_observation([-8.0, 25.0, -8.0, 25.0], [20.0, 20.0], 2.0),
        frozen_observation([-12.0, 25.0, -8.0, 25.0], [20.0, 20.0], 2.0),
    )
}

/// The named guard against spurious worsening: one worse reading followed by a good one is
/// re-sensed and the run goes on; without the guard (the paper's rule) it rolls back at once.
#[test]
fn worsening_resense_guard_ignores_a_single_worse_reading() {
    let (good, worse) = good_and_worse();
    let with = |worsening_resenses| ControllerParams {
        worsening_resenses,
        ..params()
    };
    assert_eq!(
        after_one_bad_reading(with(0), &good, &worse),
        ("rolling_back", None)
    );
    // The re-sensed reading is good again: step 1 is accepted and the run goes on.
    assert_eq!(
        after_one_bad_reading(with(1), &good, &worse),
        ("resensing", Some(1))
    );
}

/// The contact-loss guard: one empty pad reading at a step is sensed again after the hand
/// settles; without the guard the run stops on `contact_lost` at once.
#[test]
fn contact_loss_guard_resenses_a_single_empty_reading() {
    let good = frozen_observation([-8.0, 25.0, -8.0, 25.0], [20.0, 20.0], 2.0);
    let mut empty = good;
    empty.pads[0].in_contact = false;
    empty.pads[0].force_n = 0.0;
    let with = |contact_loss_resenses| ControllerParams {
        contact_loss_resenses,
        ..params()
    };
    assert_eq!(
        after_one_bad_reading(with(0), &good, &empty),
        ("contact_lost", None)
    );
    assert_eq!(
        after_one_bad_reading(with(1), &good, &empty),
        ("resensing", Some(1))
    );
}

/// Feed `obs` until the controller's command carries an event `pick` selects (at most 500
/// ticks); returns it with the targets commanded on that tick.
fn feed_until<T>(
    c: &mut Controller,
    obs: &Observation,
    pick: impl Fn(&Event) -> Option<T>,
) -> (T, PlanarJoints) {
    for _ in 0..500 {
        let cmd = c.update(obs);
        if let Some(t) = cmd.events.iter().find_map(&pick) {
            return (t, cmd.targets.planar());
        }
    }
    panic!("no such event; phase {:?}", c.phase())
}

/// The role-swap guard: a step that worsens Qc is planned again from the previous contacts
/// with the other finger independent; the run stops only when both assignments worsen Qc in
/// a row. Without it (the paper's rule) the first worse step rolls back and stops.
#[test]
fn role_swap_guard_plans_the_step_again_with_the_other_finger() {
    let (good, worse) = good_and_worse();
    let with = |swap_roles_on_worsening| ControllerParams {
        swap_roles_on_worsening,
        ..params()
    };
    assert_eq!(
        after_one_bad_reading(with(false), &good, &worse),
        ("rolling_back", None)
    );

    let step = params().joint_step_deg;
    let accepted = |e: &Event| match e {
        Event::StepAccepted(r) => Some(r.k),
        _ => None,
    };
    let mut c = grasped(with(true), &good);
    let (k, planned) = feed_until(&mut c, &good, accepted);
    assert_eq!(k, 0);
    // Step 0 -> 1 as the paper plans it: f1 independent, one joint step toward 0.
    let (p1, d1) = planned.finger(Finger::F1);
    assert!(
        (p1.to_degrees() - (-8.0 + step)).abs() < 1e-9,
        "{planned:?}"
    );
    assert!(
        (d1.to_degrees() - (25.0 - step)).abs() < 1e-9,
        "{planned:?}"
    );

    // Step 1 reads worse: the guard moves back and plans step 0 -> 1 with f2 independent.
    let swapped = |e: &Event| match e {
        Event::RolesSwapped {
            k,
            rejected_qc,
            independent,
        } => Some((*k, *rejected_qc, *independent)),
        _ => None,
    };
    let ((k, rejected, independent), back) = feed_until(&mut c, &worse, swapped);
    assert_eq!((k, independent), (0, Finger::F2));
    assert!(rejected > comfort_index(&good.joints.planar()));
    assert!(
        matches!(c.phase(), Phase::Retrying { .. }),
        "{:?}",
        c.phase()
    );
    // Moving back: the targets are step 0's commanded ones (the grasp targets).
    assert_eq!(back, PlanarJoints::from_deg(params().open_deg));
    let mut replanned = None;
    for _ in 0..500 {
        let cmd = c.update(&good);
        if matches!(c.phase(), Phase::Settling { .. }) {
            replanned = Some(cmd.targets.planar());
            break;
        }
    }
    let replanned = replanned.unwrap_or_else(|| panic!("never planned again: {:?}", c.phase()));
    let (p2, d2) = replanned.finger(Finger::F2);
    assert!(
        (p2.to_degrees() - (-8.0 + step)).abs() < 1e-9,
        "{replanned:?}"
    );
    assert!(
        (d2.to_degrees() - (25.0 - step)).abs() < 1e-9,
        "{replanned:?}"
    );

    // The retried step is no worse: accepted as step 1, and the alternation goes on from it
    // (f1 independent for step 1 -> 2).
    let (k, next) = feed_until(&mut c, &good, accepted);
    assert_eq!(k, 1);
    let (p1, _) = next.finger(Finger::F1);
    assert!((p1.to_degrees() - (-8.0 + step)).abs() < 1e-9, "{next:?}");

    // Both assignments worse in a row: the first is retried, the second stops the run.
    feed_until(&mut c, &worse, swapped);
    let stopped = |e: &Event| match e {
        Event::Stopped(r) => Some(*r),
        _ => None,
    };
    let (reason, _) = feed_until(&mut c, &worse, stopped);
    assert!(
        matches!(reason, StopReason::QualityWorsened { qc, previous_qc, .. } if qc > previous_qc),
        "{reason:?}"
    );
}

/// The known hazard: with the distal joint nearly straight (rho near 180 deg) a 1 mm change of
/// the contact distance needs several degrees of follower motion. The step bound stops it;
/// the same move away from the singular pose is small.
#[test]
fn near_singular_follower_is_stopped_by_the_step_bound() {
    let p = ControllerParams::default();
    // f2 is the follower at k = 0. cgx = 16 gives phi = 65.9 deg, so theta6 = -23.5 deg puts
    // rho = 90 + 65.9 + 23.5 = 179.4 deg.
    let singular = StepInput {
        k: 0,
        independent: Finger::F1,
        joints: PlanarJoints::from_deg([30.0, -10.0, 30.0, -23.5]),
        cgx_mm: [16.0, 16.0],
        grasp_force_n: 0.5, // below Fmin: squeeze by lambda = 1 mm
        distance_mm: 0.0,
    };
    let d0 = {
        use sdh2_testbed::kinematics::fk;
        let q = singular.joints;
        let (a, b) = q.finger(Finger::F1);
        let (e, f) = q.finger(Finger::F2);
        let p1 = fk(Finger::F1, a, b, 16.0)
            .unwrap_or_else(|e| panic!("{e}"))
            .point;
        let p2 = fk(Finger::F2, e, f, 16.0)
            .unwrap_or_else(|e| panic!("{e}"))
            .point;
        (p1 - p2).norm()
    };
    let singular = StepInput {
        distance_mm: d0,
        ..singular
    };
    match plan_step(&p, &singular) {
        Err(StopReason::FollowerStepTooLarge {
            finger,
            step_deg,
            max_deg,
        }) => {
            assert_eq!(finger, Finger::F2);
            assert!(step_deg > max_deg && max_deg == 3.0, "{step_deg}");
        }
        other => panic!("expected the step bound to fire, got {other:?}"),
    }
    // Without the bound the plan gets past the step check and is stopped by the friction
    // test instead: at this pose the line between the contacts lies outside any friction
    // cone (beta about 164 deg), so no mu lets the plan through. (The test used to check the
    // plan's move inside `if let Ok`, which never ran.)
    let loose = ControllerParams {
        max_follower_step_deg: 90.0,
        mu: 10.0,
        ..p.clone()
    };
    match plan_step(&loose, &singular) {
        Err(StopReason::FrictionLimit {
            beta1_deg,
            beta2_deg,
            alpha_deg,
        }) => assert!(
            beta1_deg.max(beta2_deg) > alpha_deg,
            "{beta1_deg} {beta2_deg} {alpha_deg}"
        ),
        other => panic!("expected the friction test to stop the loose plan, got {other:?}"),
    }
    // The hazard itself, from the kinematics alone: moving f2's contact 1 mm toward f1 along
    // the line between the contacts needs several degrees of theta6 on either IK branch.
    use sdh2_testbed::kinematics::{Branch, fk, ik_branch};
    let q = singular.joints;
    let (a, b) = q.finger(Finger::F1);
    let (e, f) = q.finger(Finger::F2);
    let p1 = fk(Finger::F1, a, b, 16.0)
        .unwrap_or_else(|e| panic!("{e}"))
        .point;
    let p2 = fk(Finger::F2, e, f, 16.0)
        .unwrap_or_else(|e| panic!("{e}"))
        .point;
    let target = p2 + (p1 - p2).normalize();
    let smallest = [Branch::Paper, Branch::OtherElbow]
        .into_iter()
        .filter_map(|br| ik_branch(Finger::F2, target, 16.0, br).ok())
        .map(|s| (s.dist_rad - f).abs().to_degrees())
        .fold(f64::INFINITY, f64::min);
    assert!(
        smallest > 3.0 && smallest.is_finite(),
        "a 1 mm squeeze needs {smallest} deg of theta6"
    );
}

/// With the worsening and role-swap guards both on, the retried step has its own re-sensing:
/// step 1 reads worse twice (re-sensed once, then the roles swap), the retry reads worse
/// once and is sensed again, not rolled back, and a good reading then accepts step 1.
#[test]
fn a_role_swap_retry_is_resensed_as_any_step() {
    let (good, worse) = good_and_worse();
    let p = ControllerParams {
        worsening_resenses: 1,
        swap_roles_on_worsening: true,
        ..params()
    };
    let accepted = |e: &Event| match e {
        Event::StepAccepted(r) => Some(r.k),
        _ => None,
    };
    let swapped = |e: &Event| match e {
        Event::RolesSwapped { independent, .. } => Some(*independent),
        _ => None,
    };
    let mut c = grasped(p, &good);
    assert_eq!(feed_until(&mut c, &good, accepted).0, 0);
    assert_eq!(feed_until(&mut c, &worse, swapped).0, Finger::F2);
    let replanned = (0..500).any(|_| {
        c.update(&good);
        matches!(c.phase(), Phase::Settling { .. })
    });
    assert!(replanned, "never planned again: {:?}", c.phase());
    let mut seen = None;
    for _ in 0..500 {
        c.update(&worse);
        seen = match c.phase() {
            Phase::Settling { ticks: 0 } => Some("resensing"),
            Phase::RollingBack { .. } => Some("rolling_back"),
            Phase::Done(_) => Some("done"),
            _ => None,
        };
        if seen.is_some() {
            break;
        }
    }
    assert_eq!(seen, Some("resensing"));
    assert_eq!(feed_until(&mut c, &good, accepted).0, 1);
}
