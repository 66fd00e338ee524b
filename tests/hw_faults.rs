//! Fault injection against the virtual SDH2: every fault kind ends the run with an error
//! (never a hang or a panic), the last commands the hand received are `stop` and `power` off,
//! and no out-of-limit target ever reached it. A transient fault is retried and survived.

use sdh2_testbed::backend::{BackendError, HandBackend};
use sdh2_testbed::emulator::{
    EmulatorConfig, EmulatorHandle, EmulatorReport, FaultChannel, FaultKind, FaultPlan,
    KinematicHand, spawn,
};
use sdh2_testbed::hand::{Axis, JointVector};
use sdh2_testbed::hw::{HardwareOptions, Sdh2Hand, Sdh2Settings};

fn q0() -> JointVector {
    JointVector::from_deg([90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0])
}

fn emulator(config: EmulatorConfig) -> EmulatorHandle {
    spawn(config, Box::new(KinematicHand::new(q0())))
        .unwrap_or_else(|e| panic!("emulator did not start: {e}"))
}

fn args(h: &EmulatorHandle, boot_wait_s: f64) -> HardwareOptions {
    HardwareOptions {
        tcp: Some("127.0.0.1".into()),
        sdh_port: h.sdh_addr.port(),
        dsa_port: h.dsa_addr.port(),
        read_timeout_ms: 250,
        tactile_boot_wait_s: boot_wait_s,
        ..HardwareOptions::default()
    }
}

/// A control loop like the runner's: closes f1 slowly, reads joints and tactile each cycle.
/// Returns the first error (after stopping the hand, as the runner does) or `None`.
fn run_loop(hand: &mut Sdh2Hand, cycles: usize) -> Option<BackendError> {
    let mut q = match hand.read_joints() {
        Ok(q) => q,
        Err(e) => return Some(e),
    };
    for _ in 0..cycles {
        let step = q.get(Axis::F1Proximal) + 0.2f64.to_radians();
        q.set(Axis::F1Proximal, step.min(60f64.to_radians()));
        let r = hand
            .command_targets(&q)
            .and_then(|_| hand.read_joints())
            .and_then(|_| hand.read_tactile())
            .and_then(|_| hand.advance(0.01));
        if let Err(e) = r {
            let _ = hand.stop();
            return Some(e);
        }
    }
    None
}

fn plan(
    kind: FaultKind,
    channel: FaultChannel,
    after: u64,
    count: Option<u64>,
) -> Option<FaultPlan> {
    Some(FaultPlan {
        kind,
        channel,
        after,
        count,
        seed: 3,
    })
}

fn assert_safe_end(r: &EmulatorReport, what: &str) {
    assert!(
        r.out_of_limit.is_empty(),
        "{what}: out-of-limit targets {:?}",
        r.out_of_limit
    );
    assert!(
        r.ended_with_stop_and_power_off(),
        "{what}: last commands {:?}",
        r.last_commands(4)
    );
    assert!(
        r.max_target_step_deg <= 0.2 + 1e-3,
        "{what}: target step {}",
        r.max_target_step_deg
    );
}

fn is_link_failure(e: &BackendError) -> bool {
    matches!(
        e,
        BackendError::Communication { .. } | BackendError::Device { .. }
    )
}

/// Connect and run; the fault may hit during connect or during the loop.
fn faulted_run(config: EmulatorConfig, boot_wait_s: f64) -> (BackendError, EmulatorReport) {
    let h = emulator(config);
    let err = match Sdh2Hand::connect(&args(&h, boot_wait_s), &Sdh2Settings::default()) {
        Ok(mut hand) => {
            run_loop(&mut hand, 3000).unwrap_or_else(|| panic!("the fault never surfaced"))
        }
        Err(e) => e,
    };
    (err, h.shutdown())
}

fn check_kind(kind: FaultKind, channel: FaultChannel, after: u64) {
    let config = EmulatorConfig {
        fault: plan(kind, channel, after, None),
        ..EmulatorConfig::default()
    };
    let (err, report) = faulted_run(config, 2.0);
    let what = format!("{} on {channel:?}", kind.name());
    assert!(is_link_failure(&err), "{what}: unexpected error {err}");
    assert!(report.faults_injected > 0, "{what}: no fault injected");
    assert_safe_end(&report, &what);
}

#[test]
fn joint_drop_bytes() {
    check_kind(FaultKind::DropBytes, FaultChannel::Sdh, 40);
}

#[test]
fn joint_corrupt_bytes() {
    check_kind(FaultKind::CorruptBytes, FaultChannel::Sdh, 40);
}

#[test]
fn joint_crc_error() {
    check_kind(FaultKind::CrcError, FaultChannel::Sdh, 40);
}

#[test]
fn joint_error_reply() {
    check_kind(FaultKind::ErrorReply, FaultChannel::Sdh, 40);
}

#[test]
fn joint_stall() {
    check_kind(FaultKind::Stall, FaultChannel::Sdh, 40);
}

#[test]
fn joint_disconnect_then_stop_is_delivered_on_a_new_connection() {
    let config = EmulatorConfig {
        fault: plan(FaultKind::Disconnect, FaultChannel::Sdh, 40, None),
        ..Default::default()
    };
    let (err, report) = faulted_run(config, 2.0);
    assert!(matches!(err, BackendError::Communication { .. }), "{err}");
    assert!(
        report.connections[0] >= 2,
        "stop was not sent on a new connection"
    );
    assert_safe_end(&report, "disconnect");
}

#[test]
fn fault_during_connect_still_powers_off() {
    check_kind(FaultKind::Stall, FaultChannel::Sdh, 8);
}

#[test]
fn tactile_drop_bytes() {
    check_kind(FaultKind::DropBytes, FaultChannel::Dsa, 30);
}

#[test]
fn tactile_corrupt_bytes() {
    check_kind(FaultKind::CorruptBytes, FaultChannel::Dsa, 30);
}

#[test]
fn tactile_crc_error() {
    check_kind(FaultKind::CrcError, FaultChannel::Dsa, 30);
}

#[test]
fn tactile_error_reply_at_connect() {
    check_kind(FaultKind::ErrorReply, FaultChannel::Dsa, 0);
}

#[test]
fn tactile_stall() {
    check_kind(FaultKind::Stall, FaultChannel::Dsa, 30);
}

#[test]
fn tactile_disconnect_is_survived_by_reconnecting() {
    let config = EmulatorConfig {
        fault: plan(FaultKind::Disconnect, FaultChannel::Dsa, 30, None),
        ..Default::default()
    };
    let h = emulator(config);
    let mut hand = Sdh2Hand::connect(&args(&h, 2.0), &Sdh2Settings::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        run_loop(&mut hand, 100).is_none(),
        "the run did not survive one tactile disconnect"
    );
    assert_eq!(hand.tactile_link_stats().reconnects, 1);
    assert!(hand.stop().is_ok());
    drop(hand);
    let r = h.shutdown();
    assert_eq!(r.connections[1], 2);
    assert_safe_end(&r, "tactile disconnect");
}

#[test]
fn tactile_boot_delay_longer_than_the_wait_fails_connect_safely() {
    // The controller boots only after the longest delay the emulator takes (120 s), far past
    // the test's life, so the 1 s wait runs out however slow the machine is.
    let config = EmulatorConfig {
        boot_delay_s: 120.0,
        ..EmulatorConfig::default()
    };
    let (err, report) = faulted_run(config, 1.0);
    assert!(matches!(err, BackendError::Communication { .. }), "{err}");
    assert_safe_end(&report, "boot delay");
}

#[test]
fn tactile_boot_delay_within_the_wait_is_survived_despite_presence_noise() {
    // Connect waits for the boot reply (with the presence noise sent at 7/8 of the boot
    // delay before it), up to a deadline far beyond the delay: it returns when the reply
    // comes, so the long deadline costs nothing and a loaded machine cannot make it pass
    // the boot.
    let h = emulator(EmulatorConfig {
        boot_delay_s: 1.2,
        ..EmulatorConfig::default()
    });
    let mut hand = Sdh2Hand::connect(&args(&h, 60.0), &Sdh2Settings::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(run_loop(&mut hand, 20).is_none());
    assert!(hand.stop().is_ok());
    drop(hand);
    assert_safe_end(&h.shutdown(), "boot delay within wait");
}

#[test]
fn transient_faults_are_retried_and_the_run_goes_on() {
    for kind in [
        FaultKind::DropBytes,
        FaultKind::CorruptBytes,
        FaultKind::ErrorReply,
        FaultKind::CrcError,
    ] {
        let config = EmulatorConfig {
            fault: plan(kind, FaultChannel::Sdh, 40, Some(1)),
            ..Default::default()
        };
        let h = emulator(config);
        let mut hand = Sdh2Hand::connect(&args(&h, 2.0), &Sdh2Settings::default())
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(
            run_loop(&mut hand, 40).is_none(),
            "{}: a single fault ended the run",
            kind.name()
        );
        assert!(
            hand.joint_link_stats().retries >= 1,
            "{}: nothing was retried",
            kind.name()
        );
        assert!(hand.stop().is_ok());
        drop(hand);
        assert_safe_end(&h.shutdown(), kind.name());
    }
}

#[test]
fn a_hand_that_vanishes_ends_with_a_communication_error_not_a_hang() {
    let h = emulator(EmulatorConfig::default());
    let mut hand = Sdh2Hand::connect(&args(&h, 2.0), &Sdh2Settings::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(run_loop(&mut hand, 5).is_none());
    drop(h.shutdown());
    let err =
        run_loop(&mut hand, 100).unwrap_or_else(|| panic!("no error after the hand went away"));
    assert!(matches!(err, BackendError::Communication { .. }), "{err}");
    // stop() on a dead link fails (reconnect refused) but returns.
    assert!(hand.stop().is_err());
}
