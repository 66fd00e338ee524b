//! Firmware behaviours a vendor-library client relies on (docs/vendor-protocol.md): a
//! sequential move returns with the axes at their targets, reported angles stay inside the
//! limits, and every new joint-controller client starts from the scenario's initial world.

mod support;

use sdh2_testbed::backend::{BackendError, GroundTruth, HandBackend};
use sdh2_testbed::emulator::{
    EmulateOptions, EmulatorHandle, KinematicHand, POSITION_TOLERANCE_DEG, SETTLE_S, VirtualSdh,
    spawn_with_factory,
};
use sdh2_testbed::hand::{JointLimits, JointVector};
use sdh2_testbed::hw::sdh::binary::{BinaryCommand, BinaryRequest};
use sdh2_testbed::hw::sdh::link::SdhLink;
use sdh2_testbed::hw::sdh::types::AxisState;
use sdh2_testbed::hw::transport::TcpTransport;
use sdh2_testbed::tactile::TactileFrame;
use std::time::Duration;

const STEP_S: f64 = 0.002;

fn emulate_args(kinematic: bool, keep_state: bool) -> EmulateOptions {
    EmulateOptions {
        keep_state,
        kinematic,
        ..EmulateOptions::loopback(None)
    }
}

fn binary(fw: &mut VirtualSdh, command: BinaryCommand, v: Option<[f64; 7]>) -> [f32; 7] {
    let (status, values) = fw.handle_binary(&BinaryRequest {
        command,
        params: v.map(|v| v.map(|x| x as f32)),
    });
    assert_eq!(status, 0, "{command:?} refused with {status}");
    values
}

fn states(fw: &mut VirtualSdh) -> Vec<AxisState> {
    binary(fw, BinaryCommand::State, None)
        .iter()
        .map(|&c| AxisState::from_code(c).unwrap_or(AxisState::NotInitialized))
        .collect()
}

/// Drive the firmware on the emulator clock (no wall clock): power on, targets, `m`, then step
/// for exactly the duration `m` reported.
fn sequential_move(mut fw: VirtualSdh, target: [f64; 7]) {
    binary(&mut fw, BinaryCommand::Power, Some([1.0; 7]));
    binary(&mut fw, BinaryCommand::P, Some(target));
    let m = fw.handle_ascii("m");
    let t: f64 = m
        .last()
        .and_then(|l| l.strip_prefix("M="))
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("`m` answered {m:?}"));
    assert!(t > SETTLE_S, "duration {t}");
    let mut positioning_seen = false;
    let steps = (t / STEP_S).ceil() as usize;
    for k in 0..steps {
        fw.step(STEP_S).unwrap_or_else(|e| panic!("{e}"));
        if k == steps / 4 {
            positioning_seen = states(&mut fw).contains(&AxisState::Positioning);
        }
    }
    assert!(
        positioning_seen,
        "axes not POSITIONING a quarter of the way through the move"
    );
    let actual = binary(&mut fw, BinaryCommand::Pos, None);
    for (i, (a, g)) in actual.iter().zip(&target).enumerate() {
        assert!(
            (f64::from(*a) - g).abs() <= POSITION_TOLERANCE_DEG,
            "axis {i} at {a} deg after the reported {t} s, target {g}"
        );
    }
    assert_eq!(states(&mut fw), vec![AxisState::Idle; 7]);
}

#[test]
fn a_sequential_move_on_the_simulated_hand_ends_with_the_axes_at_their_targets() {
    let hand = emulate_args(false, false)
        .build_hand()
        .unwrap_or_else(|e| panic!("{e}"));
    // The cylinder world: open the fingers wider (away from the object), thumb parked.
    sequential_move(
        VirtualSdh::new(hand),
        [90.0, -35.0, 35.0, -90.0, 0.0, -35.0, 35.0],
    );
}

#[test]
fn a_sequential_move_on_the_kinematic_hand_ends_with_the_axes_at_their_targets() {
    let hand = Box::new(KinematicHand::new(JointVector::from_deg([
        90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0,
    ])));
    sequential_move(
        VirtualSdh::new(hand),
        [60.0, 10.0, 40.0, -60.0, 30.0, 10.0, 40.0],
    );
}

/// A hand whose encoders read just outside the limits at the parked thumb and at axis 0 (as
/// the simulator's thumb does: -90.0009 deg).
struct PastTheLimits;

/// No ground truth: a real hand's answers.
impl GroundTruth for PastTheLimits {}

impl HandBackend for PastTheLimits {
    fn name(&self) -> &'static str {
        "past-the-limits"
    }
    fn joint_limits(&self) -> JointLimits {
        JointLimits::sdh2()
    }
    fn read_joints(&mut self) -> Result<JointVector, BackendError> {
        Ok(JointVector::from_deg([
            -0.001, -90.0009, 20.0, -90.0009, 0.0, 90.0007, 20.0,
        ]))
    }
    fn command_targets(&mut self, _: &JointVector) -> Result<(), BackendError> {
        Ok(())
    }
    fn read_tactile(&mut self) -> Result<TactileFrame, BackendError> {
        Ok(TactileFrame::default())
    }
    fn advance(&mut self, _: f64) -> Result<(), BackendError> {
        Ok(())
    }
    fn stop(&mut self) -> Result<(), BackendError> {
        Ok(())
    }
    fn elapsed_s(&self) -> f64 {
        0.0
    }
}

#[test]
fn reported_angles_stay_inside_the_limits_the_vendor_library_checks() {
    let mut fw = VirtualSdh::new(Box::new(PastTheLimits));
    fw.step(STEP_S).unwrap_or_else(|e| panic!("{e}"));
    let in_range = |what: &str, v: &[f32; 7]| {
        for (i, &x) in v.iter().enumerate() {
            let lo = if i == 0 { 0.0 } else { -90.0 };
            assert!(
                (lo..=90.0).contains(&x),
                "{what}: axis {i} = {x} outside [{lo}, 90]"
            );
        }
    };
    in_range("pos", &binary(&mut fw, BinaryCommand::Pos, None));
    in_range("p", &binary(&mut fw, BinaryCommand::P, None));
    let goal = [0.0, -90.0, 20.0, -90.0, 0.0, 90.0, 20.0];
    in_range("tpap", &binary(&mut fw, BinaryCommand::Tpap, Some(goal)));
    // The same over ASCII.
    let pos = fw.handle_ascii("pos");
    let values: Vec<f64> = pos[0]
        .trim_start_matches("POS=")
        .split(',')
        .filter_map(|x| x.parse().ok())
        .collect();
    assert_eq!(values.len(), 7, "{pos:?}");
    assert!(
        values[0] >= 0.0 && values[1] >= -90.0 && values[5] <= 90.0,
        "{pos:?}"
    );
    // An encoder error is still there when asked for (gotcha 6 as a test fault).
    fw.encoder_error_deg = 0.2;
    let off = binary(&mut fw, BinaryCommand::Pos, None);
    assert!(off[1] < -90.0, "{off:?}");
}

fn link(h: &EmulatorHandle) -> SdhLink {
    let timeout = Duration::from_millis(500);
    let t = TcpTransport::connect("127.0.0.1", h.sdh_addr.port(), timeout)
        .unwrap_or_else(|e| panic!("{e}"));
    SdhLink::open(Box::new(t), timeout).unwrap_or_else(|e| panic!("{e}"))
}

/// Poll (bounded) until `done`; fail with `what` if it never happens.
fn wait_for(what: &str, done: impl FnMut() -> bool) {
    support::poll::wait_until(what, support::poll::DEADLINE, done);
}

/// Client 1 opens f1 to 10 deg and leaves; returns what client 2 then reads on `pos`.
fn second_client_sees(keep_state: bool) -> [f64; 7] {
    let args = emulate_args(true, keep_state);
    let config = args.config().unwrap_or_else(|e| panic!("{e}"));
    let factory = args.hand_factory().unwrap_or_else(|e| panic!("{e}"));
    let h = spawn_with_factory(config, factory).unwrap_or_else(|e| panic!("{e}"));
    {
        let mut l = link(&h);
        l.set_power(&[true; 7]).unwrap_or_else(|e| panic!("{e}"));
        let mut goal = l.actual_angles().unwrap_or_else(|e| panic!("{e}"));
        goal[1] = 10.0;
        l.set_targets(&goal).unwrap_or_else(|e| panic!("{e}"));
        l.move_to_targets().unwrap_or_else(|e| panic!("{e}"));
        wait_for("the move", || {
            l.axis_states()
                .is_ok_and(|s| s.iter().all(|&a| a == AxisState::Idle))
        });
    }
    let mut l = link(&h);
    let pos = l.actual_angles().unwrap_or_else(|e| panic!("{e}"));
    let states = l.axis_states().unwrap_or_else(|e| panic!("{e}"));
    let report = h.shutdown();
    assert_eq!(report.connections[0], 2);
    assert_eq!(report.resets, if keep_state { 0 } else { 2 });
    if !keep_state {
        assert_eq!(
            states,
            [AxisState::Disabled; 7],
            "a fresh world is powered off"
        );
    }
    pos
}

#[test]
fn each_new_client_starts_from_the_scenarios_initial_state() {
    // The cylinder scenario's initial joints: f1 proximal at -25 deg.
    let fresh = second_client_sees(false);
    assert!((fresh[1] + 25.0).abs() < 0.5, "{fresh:?}");
    let kept = second_client_sees(true);
    assert!((kept[1] - 10.0).abs() < 0.5, "--keep-state: {kept:?}");
}

#[test]
fn the_object_is_placed_again_for_the_next_client() {
    let args = emulate_args(false, false);
    let config = args.config().unwrap_or_else(|e| panic!("{e}"));
    let factory = args.hand_factory().unwrap_or_else(|e| panic!("{e}"));
    let h = spawn_with_factory(config, factory).unwrap_or_else(|e| panic!("{e}"));
    let start = h
        .object_state()
        .unwrap_or_else(|| panic!("no object"))
        .position_mm;
    {
        // Squeeze the object (the world lets it go once both pads press it), then open the
        // fingers: it falls away.
        let mut l = link(&h);
        let moved = |mm: f64| {
            h.object_state().is_some_and(|o| {
                let d: f64 = (0..3).map(|i| (o.position_mm[i] - start[i]).powi(2)).sum();
                d.sqrt() > mm
            })
        };
        l.set_power(&[true; 7]).unwrap_or_else(|e| panic!("{e}"));
        l.set_targets(&[90.0, 30.0, 30.0, -90.0, 0.0, 30.0, 30.0])
            .unwrap_or_else(|e| panic!("{e}"));
        l.move_to_targets().unwrap_or_else(|e| panic!("{e}"));
        wait_for("the squeeze", || moved(0.05));
        l.set_targets(&[90.0, -25.0, 35.0, -90.0, 0.0, -25.0, 35.0])
            .unwrap_or_else(|e| panic!("{e}"));
        l.move_to_targets().unwrap_or_else(|e| panic!("{e}"));
        wait_for("the object to fall", || moved(5.0));
    }
    let _l = link(&h);
    let again = h
        .object_state()
        .unwrap_or_else(|| panic!("no object"))
        .position_mm;
    let d: f64 = (0..3).map(|i| (again[i] - start[i]).powi(2)).sum();
    assert!(d.sqrt() < 1.0, "object at {again:?}, started at {start:?}");
}
