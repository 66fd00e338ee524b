//! Link layers and the `Sdh2Hand` backend against the in-process virtual SDH2 over loopback.
//! Nothing here waits for a guessed time: each wait is for a state (an axis idle, a pose
//! reached, frames sent), with a deadline (`support::poll`). Push-mode frame spacing is a
//! timing figure and lives in `benches/hw_link.rs`.

mod support;

use sdh2_testbed::backend::HandBackend;
use sdh2_testbed::emulator::{EmulatorConfig, EmulatorHandle, KinematicHand, spawn};
use sdh2_testbed::hand::{Axis, JointVector};
use sdh2_testbed::hw::dsa::link::DsaLink;
use sdh2_testbed::hw::dsa::packet::Acquisition;
use sdh2_testbed::hw::sdh::link::SdhLink;
use sdh2_testbed::hw::sdh::types::AxisState;
use sdh2_testbed::hw::transport::TcpTransport;
use sdh2_testbed::hw::{HardwareOptions, Sdh2Hand, Sdh2Settings};
use std::time::Duration;
use support::poll::{DEADLINE, wait_for, wait_until};

const TIMEOUT: Duration = Duration::from_millis(500);

fn q0() -> JointVector {
    JointVector::from_deg([90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0])
}

fn emulator(config: EmulatorConfig) -> EmulatorHandle {
    match spawn(config, Box::new(KinematicHand::new(q0()))) {
        Ok(h) => h,
        Err(e) => panic!("emulator did not start: {e}"),
    }
}

fn args(h: &EmulatorHandle) -> HardwareOptions {
    HardwareOptions {
        tcp: Some("127.0.0.1".into()),
        sdh_port: h.sdh_addr.port(),
        dsa_port: h.dsa_addr.port(),
        read_timeout_ms: 300,
        tactile_boot_wait_s: 2.0,
        ..HardwareOptions::default()
    }
}

fn sdh_link(h: &EmulatorHandle) -> SdhLink {
    let t = TcpTransport::connect("127.0.0.1", h.sdh_addr.port(), TIMEOUT)
        .unwrap_or_else(|e| panic!("{e}"));
    SdhLink::open(Box::new(t), TIMEOUT).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn sdh_link_reads_limits_moves_and_reports_states() {
    let h = emulator(EmulatorConfig {
        debug_lines: true,
        ..EmulatorConfig::default()
    });
    let mut l = sdh_link(&h);
    assert_eq!(l.version().ok().as_deref(), Some("0.0.3.3"));
    assert_eq!(
        l.velocity_limits().ok(),
        Some([83.0, 140.0, 200.0, 140.0, 200.0, 140.0, 200.0])
    );
    let temps = l.temperatures().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(temps.len(), 9);
    // Powered off: a move is refused with AXIS_DISABLED and states read DISABLED.
    assert!(matches!(
        l.move_to_targets(),
        Err(sdh2_testbed::hw::LinkError::Device { code: 28, .. })
    ));
    assert_eq!(l.axis_states().ok(), Some([AxisState::Disabled; 7]));
    l.set_power(&[true; 7]).unwrap_or_else(|e| panic!("{e}"));
    let target = [90.0, 10.0, 20.0, -90.0, 0.0, -20.0, 20.0];
    let before = l
        .set_targets_get_actual(&target)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        (before[1] + 20.0).abs() < 0.5,
        "the target is not applied before `m`"
    );
    let t = l.move_to_targets().unwrap_or_else(|e| panic!("{e}"));
    // 30 deg at the default 40 deg/s, plus the time the servo is given to settle
    let expected = 0.75 + sdh2_testbed::emulator::SETTLE_S;
    assert!(
        (t - expected).abs() < 0.01,
        "duration {t}, expected {expected}"
    );
    assert!(
        l.stats().debug_lines >= 1,
        "the @ line before the M reply was skipped"
    );
    assert_eq!(
        l.axis_states().ok().map(|s| s[1]),
        Some(AxisState::Positioning)
    );
    // The move ends in the idle state, at the target.
    wait_until("axis 1 idle after the move", DEADLINE, || {
        l.axis_states().ok().map(|s| s[1]) == Some(AxisState::Idle)
    });
    let now = l.actual_angles().unwrap_or_else(|e| panic!("{e}"));
    assert!((now[1] - 10.0).abs() < 0.5, "axis 1 at {}", now[1]);
    // Pose controller rejects negative velocities (E24 RANGE_ERROR).
    assert!(matches!(
        l.set_velocities(&[-1.0; 7]),
        Err(sdh2_testbed::hw::LinkError::Device { code: 24, .. })
    ));
}

#[test]
fn con_resets_targets_to_the_actual_pose() {
    let h = emulator(EmulatorConfig::default());
    let mut l = sdh_link(&h);
    l.set_targets(&[45.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        .unwrap_or_else(|e| panic!("{e}"));
    l.set_controller(sdh2_testbed::hw::sdh::types::ControllerKind::Pose)
        .unwrap_or_else(|e| panic!("{e}"));
    let p = l.ascii("p").unwrap_or_else(|e| panic!("{e}"));
    let v = p.vector::<7>().unwrap_or_else(|e| panic!("{e}"));
    assert!(
        (v[0] - 90.0).abs() < 1e-3 && (v[1] + 20.0).abs() < 1e-3,
        "targets {v:?}"
    );
}

#[test]
fn dsa_link_opens_streams_and_single_shots() {
    let h = emulator(EmulatorConfig::default());
    let t = TcpTransport::connect("127.0.0.1", h.dsa_addr.port(), TIMEOUT)
        .unwrap_or_else(|e| panic!("{e}"));
    let (mut l, info) = DsaLink::open(Box::new(t), TIMEOUT, Duration::from_secs(1))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(info.controller.sw_version, 288);
    assert_eq!(info.sensor.nb_matrices, 6);
    let rows: Vec<u16> = info.matrices.iter().map(|m| m.cells_y).collect();
    assert_eq!(rows, vec![14, 13, 14, 13, 14, 13]);
    l.set_acquisition(Acquisition::Single, true)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(l.wait_frame().is_ok());
    for rle in [true, false] {
        l.set_acquisition(Acquisition::Push { framerate: 30 }, rle)
            .unwrap_or_else(|e| panic!("{e}"));
        // Frames keep coming unasked, stamped with the emulator's clock, which only goes
        // forward (their spacing in wall time is `benches/hw_link.rs`'s figure).
        let before = l.stats().frames;
        let first = l.wait_frame().unwrap_or_else(|e| panic!("{e}"));
        let mut last = first.clone();
        for _ in 0..10 {
            let next = l.wait_frame().unwrap_or_else(|e| panic!("{e}"));
            assert!(
                next.timestamp_ms >= last.timestamp_ms,
                "push-mode frame at {} ms after one at {} ms",
                next.timestamp_ms,
                last.timestamp_ms
            );
            last = next;
        }
        assert!(
            last.timestamp_ms > first.timestamp_ms,
            "ten frames on, the emulator clock still reads {} ms",
            first.timestamp_ms
        );
        // 11 frames waited for; the first may have been decoded already with the reply.
        assert!(l.stats().frames >= before + 10, "{:?}", l.stats());
        // Reconfiguring while streaming: frames interleave with the acknowledgement.
        l.set_acquisition(Acquisition::Stop, rle)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    assert!(l.stats().frames >= 5);
}

#[test]
fn sdh2_hand_connects_drives_and_stops_with_power_off() {
    let h = emulator(EmulatorConfig::default());
    let mut hand =
        Sdh2Hand::connect(&args(&h), &Sdh2Settings::default()).unwrap_or_else(|e| panic!("{e}"));
    let start = hand.read_joints().unwrap_or_else(|e| panic!("{e}"));
    assert!((start.get(Axis::F1Proximal).to_degrees() + 20.0).abs() < 0.5);
    let mut q = start;
    for k in 0..40 {
        q.set(Axis::F1Proximal, (-20.0 + 0.5 * k as f64).to_radians());
        hand.command_targets(&q).unwrap_or_else(|e| panic!("{e}"));
        hand.advance(0.01).unwrap_or_else(|e| panic!("{e}"));
        let _ = hand.read_joints().unwrap_or_else(|e| panic!("{e}"));
    }
    // The last target, -0.5 deg, is reached (the hand follows within 1 deg).
    let end = wait_for("f1 proximal at its last target", DEADLINE, || {
        let q = hand.read_joints().unwrap_or_else(|e| panic!("{e}"));
        ((q.get(Axis::F1Proximal).to_degrees() + 0.5).abs() < 1.0).then_some(q)
    });
    let frame = hand.read_tactile().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(frame.cells.len(), 486);
    // Out-of-limit targets are clamped before they are sent.
    let mut wild = end;
    wild.set(Axis::Base, 3.0);
    hand.command_targets(&wild)
        .unwrap_or_else(|e| panic!("{e}"));
    hand.stop().unwrap_or_else(|e| panic!("{e}"));
    hand.stop().unwrap_or_else(|e| panic!("{e}"));
    drop(hand);
    let r = h.shutdown();
    assert!(r.out_of_limit.is_empty(), "{:?}", r.out_of_limit);
    assert!(
        r.ended_with_stop_and_power_off(),
        "{:?}",
        r.last_commands(3)
    );
    let names: Vec<&str> = r
        .commands
        .iter()
        .map(|c| c.name.as_str())
        .take(11)
        .collect();
    // ver, limits, pose controller, ramp profile, accelerations before velocities, current
    // limits, hold the actual pose, power on.
    let want = [
        "ver", "vlim", "alim", "con", "vp", "a", "v", "ilim", "pos", "p", "power",
    ];
    assert_eq!(names, want);
}

#[test]
fn actual_angles_outside_the_limits_are_clamped_and_bad_targets_refused() {
    // Axis 0 sits at its 90 deg limit; the encoders read it 0.3 deg beyond.
    let h = emulator(EmulatorConfig {
        encoder_error_deg: 0.3,
        ..EmulatorConfig::default()
    });
    let mut hand =
        Sdh2Hand::connect(&args(&h), &Sdh2Settings::default()).unwrap_or_else(|e| panic!("{e}"));
    let q = hand.read_joints().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(q.get(Axis::Base), 90f64.to_radians());
    assert!(hand.joint_limits().contains(&q, 0.0));
    let mut bad = q;
    bad.set(Axis::F2Distal, f64::NAN);
    assert!(matches!(
        hand.command_targets(&bad),
        Err(sdh2_testbed::backend::BackendError::Safety(_))
    ));
    // The connect sequence held the (clamped) actual pose: no out-of-limit target was sent.
    hand.command_targets(&q).unwrap_or_else(|e| panic!("{e}"));
    hand.stop().unwrap_or_else(|e| panic!("{e}"));
    drop(hand);
    let r = h.shutdown();
    assert!(r.out_of_limit.is_empty(), "{:?}", r.out_of_limit);
    assert!(r.ended_with_stop_and_power_off());
}

#[test]
fn emulate_arguments_parse_and_run_for_a_bounded_time() {
    use clap::Parser;
    use sdh2_testbed::cli::emulate::EmulateArgs;
    use sdh2_testbed::emulator::FaultKind;
    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        emulate: EmulateArgs,
    }
    let cli = Cli::try_parse_from([
        "emulate",
        "--sdh-port",
        "0",
        "--dsa-port",
        "0",
        "--kinematic",
        "--fault",
        "crc-error",
        "--fault-after",
        "5",
        "--duration-s",
        "0.3",
    ])
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(cli.emulate.fault, Some(FaultKind::CrcError));
    assert_eq!(cli.emulate.listen, std::net::IpAddr::from([127, 0, 0, 1]));
    assert!(sdh2_testbed::emulator::run(&cli.emulate.options()).is_ok());
    let bad = Cli::try_parse_from([
        "emulate",
        "--kinematic",
        "--sdh-port",
        "0",
        "--dsa-port",
        "0",
        "--time-scale",
        "0",
    ])
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(sdh2_testbed::emulator::run(&bad.emulate.options()).is_err());
}

#[test]
fn read_tactile_returns_the_newest_frame_and_drops_stale_ones() {
    let h = emulator(EmulatorConfig::default());
    let mut hand =
        Sdh2Hand::connect(&args(&h), &Sdh2Settings::default()).unwrap_or_else(|e| panic!("{e}"));
    let first = hand.read_tactile().unwrap_or_else(|e| panic!("{e}"));
    let before = hand.tactile_link_stats();
    // Let at least 9 frames pile up unread: the emulator counts what it sent.
    let sent = h.report().frames_sent;
    wait_until("9 more frames sent", DEADLINE, || {
        h.report().frames_sent >= sent + 9
    });
    let newest = hand.read_tactile().unwrap_or_else(|e| panic!("{e}"));
    let stats = hand.tactile_link_stats();
    // Every frame decoded in this read but the returned one is dropped as stale: the one
    // returned is the last to arrive.
    let decoded = stats.frames - before.frames;
    let dropped = stats.stale_frames_dropped - before.stale_frames_dropped;
    assert!(decoded >= 9, "{decoded} frames read: {stats:?}");
    assert_eq!(dropped, decoded - 1, "{before:?} -> {stats:?}");
    assert!(
        newest.timestamp_ms > first.timestamp_ms,
        "returned a frame at {} ms after one at {} ms",
        newest.timestamp_ms,
        first.timestamp_ms
    );
    hand.stop().unwrap_or_else(|e| panic!("{e}"));
}
