//! The serial path on pseudo-terminals: the virtual SDH2 owns the masters, `Sdh2Hand` opens
//! the slaves like RS232 devices, and SDH binary frames carry their CRC (unix only).
#![cfg(unix)]

use sdh2_testbed::backend::{BackendError, HandBackend};
use sdh2_testbed::emulator::{
    EmulatorConfig, EmulatorHandle, FaultChannel, FaultKind, FaultPlan, KinematicHand, spawn,
};
use sdh2_testbed::hand::{Axis, JointVector};
use sdh2_testbed::hw::{HardwareOptions, Sdh2Hand, Sdh2Settings};
use std::sync::Mutex;

/// `TTYPort::pair` is not thread-safe: these tests run one at a time.
static SERIAL: Mutex<()> = Mutex::new(());

fn emulator(fault: Option<FaultPlan>) -> EmulatorHandle {
    let q0 = JointVector::from_deg([90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0]);
    let config = EmulatorConfig {
        pty: true,
        fault,
        ..EmulatorConfig::default()
    };
    spawn(config, Box::new(KinematicHand::new(q0))).unwrap_or_else(|e| panic!("emulator: {e}"))
}

fn serial_args(h: &EmulatorHandle) -> HardwareOptions {
    let p = h.pty.clone().unwrap_or_else(|| panic!("no pty paths"));
    HardwareOptions {
        port: Some(p.sdh),
        tactile_port: Some(p.dsa),
        read_timeout_ms: 300,
        tactile_boot_wait_s: 2.0,
        ..HardwareOptions::default()
    }
}

#[test]
fn sdh2_hand_runs_over_pseudo_terminals_with_crc() {
    let _g = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let h = emulator(None);
    let mut hand = Sdh2Hand::connect(&serial_args(&h), &Sdh2Settings::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let mut q = hand.read_joints().unwrap_or_else(|e| panic!("{e}"));
    for _ in 0..20 {
        q.set(Axis::F2Proximal, q.get(Axis::F2Proximal) + 0.01);
        hand.command_targets(&q).unwrap_or_else(|e| panic!("{e}"));
        hand.read_tactile().unwrap_or_else(|e| panic!("{e}"));
        hand.advance(0.01).unwrap_or_else(|e| panic!("{e}"));
    }
    hand.stop().unwrap_or_else(|e| panic!("{e}"));
    drop(hand);
    let r = h.shutdown();
    assert!(
        r.commands.iter().any(|c| c.binary && c.name == "tpap"),
        "binary frames went through"
    );
    assert!(r.ended_with_stop_and_power_off());
    assert!(r.out_of_limit.is_empty());
}

#[test]
fn crc_errors_on_the_serial_link_end_the_run_safely() {
    let _g = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let fault = Some(FaultPlan {
        kind: FaultKind::CrcError,
        channel: FaultChannel::Sdh,
        after: 40,
        count: None,
        seed: 1,
    });
    let h = emulator(fault);
    let mut hand = Sdh2Hand::connect(&serial_args(&h), &Sdh2Settings::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let mut q = hand.read_joints().unwrap_or_else(|e| panic!("{e}"));
    let mut err = None;
    for _ in 0..200 {
        q.set(Axis::F2Proximal, q.get(Axis::F2Proximal) + 0.001);
        if let Err(e) = hand.command_targets(&q).and_then(|_| hand.advance(0.01)) {
            err = Some(e);
            break;
        }
    }
    // Binary replies now fail their CRC; ASCII replies are E33.
    assert!(
        matches!(
            err,
            Some(BackendError::Communication { .. } | BackendError::Device { .. })
        ),
        "{err:?}"
    );
    let _ = hand.stop();
    drop(hand);
    let r = h.shutdown();
    assert!(
        r.ended_with_stop_and_power_off(),
        "{:?}",
        r.last_commands(3)
    );
}
