//! `sdh2 run --mcap`: the file is read back with independent decoders from PyPI (`mcap` with
//! `mcap-ros2-support`, and `rosbags`, installed by `.ci/run`) and compared with the same run
//! made in this process (same scenario and seed: the same run, bit for bit).

mod support;

use sdh2_testbed::cli::backends::open_backend;
use sdh2_testbed::controller::StepRecord;
use sdh2_testbed::hand::JointVector;
use sdh2_testbed::record::mcap::{PASCAL_PER_COUNT, PRESSURE_SENSOR_NAMES, ROS_JOINTS, TOPICS};
use sdh2_testbed::runner::{RunObserver, TickInfo, run};
use sdh2_testbed::scenario::Scenario;
use sdh2_testbed::tactile::{Matrix, TactileFrame};
use std::process::Command;
use std::sync::atomic::AtomicBool;
use support::cli::{root, sdh2, text};
use support::mcap::{array, decode, f64s, strs, u16s, u64_of};

const SCENARIO: &str = "scenarios/cylinder_stop_request.toml";
/// The tick whose frame is compared: late enough for the fingertips to be pressed (the hold after the stop).
const TICK: usize = 400;

#[derive(Default)]
struct Capture {
    ticks: usize,
    joints: Vec<JointVector>,
    frames: Vec<TactileFrame>,
    steps: Vec<StepRecord>,
    object_seen: bool,
}

impl RunObserver for Capture {
    fn on_tick(&mut self, t: &TickInfo<'_>) {
        self.ticks += 1;
        self.joints.push(*t.joints);
        self.frames.push(t.frame.clone());
        self.object_seen |= t.object.is_some();
    }
    fn on_step(&mut self, s: &StepRecord) {
        self.steps.push(*s);
    }
}

fn in_process_run() -> Capture {
    let scenario = Scenario::load(&root().join(SCENARIO)).unwrap();
    let (mut backend, extraction) = open_backend(&scenario, scenario.seed, None).unwrap();
    let mut cap = Capture::default();
    run(
        &scenario,
        &mut backend,
        &extraction,
        &mut cap,
        &AtomicBool::new(false),
    )
    .unwrap();
    cap
}

#[test]
fn an_exported_run_decodes_with_ros2_tools_and_matches_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.mcap");
    let o = sdh2(&[
        "run",
        root().join(SCENARIO).to_str().unwrap(),
        "--mcap",
        file.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let cap = in_process_run();
    assert!(cap.ticks > TICK && cap.steps.len() > 5 && cap.object_seen);
    let got = decode(&file, TICK);

    assert_eq!(got["profile"], "ros2");
    // Every topic, with its type and encoding, and the counts of the run.
    let topics = got["topics"].as_object().expect("topics by name");
    assert_eq!(topics.len(), TOPICS.len(), "{topics:?}");
    for (topic, ty) in TOPICS {
        let t = &topics[topic];
        assert_eq!(t["schema"], ty, "{topic}");
        assert_eq!(t["encoding"], "ros2msg", "{topic}");
        assert_eq!(t["message_encoding"], "cdr", "{topic}");
        let expected = if topic == "/sdh2/step" {
            cap.steps.len()
        } else {
            cap.ticks
        };
        assert_eq!(t["count"].as_u64(), Some(expected as u64), "{topic}");
    }

    // The node's joint names in its order; radians of the axes it maps them to.
    let names = strs(&got["joint_names"]);
    assert_eq!(
        names,
        [
            "sdh_knuckle_joint",
            "sdh_thumb_2_joint",
            "sdh_thumb_3_joint",
            "sdh_finger_12_joint",
            "sdh_finger_13_joint",
            "sdh_finger_22_joint",
            "sdh_finger_23_joint"
        ]
    );
    let q = &cap.joints[TICK];
    let positions = f64s(&got["positions"]);
    let expected: Vec<f64> = ROS_JOINTS.iter().map(|(_, a)| q.get(*a)).collect();
    assert_eq!(positions, expected);
    assert_eq!(got["velocity_len"], 0);

    // The tactile frame of that tick, in the node's matrix order (t1, t2, f11, f12, f21, f22 =
    // DSA matrices 2, 3, 4, 5, 0, 1), row-major.
    let frame = &cap.frames[TICK];
    assert!(
        frame.cells.iter().any(|&c| c > 0),
        "tick {TICK} has a pressed frame"
    );
    let tactile = array(&got["tactile"]);
    assert_eq!(tactile.len(), 6);
    for (i, (m, dsa)) in tactile.iter().zip([2usize, 3, 4, 5, 0, 1]).enumerate() {
        let layout = Matrix::from_index(dsa).expect("DSA numbers 0..6").layout();
        assert_eq!(m["matrix_id"], i);
        assert_eq!(m["cells_x"], 6);
        assert_eq!(m["cells_y"], if dsa % 2 == 0 { 14 } else { 13 });
        let cells = u16s(&m["tactile_array"]);
        assert_eq!(
            cells,
            frame.matrix(&layout),
            "message matrix {i} = DSA {dsa}"
        );
    }
    // Pressures by DSA index, in pascals as the node converts (0.000473 N/mm^2 per 592.1).
    assert!((PASCAL_PER_COUNT - 0.798_851_545).abs() < 1e-9);
    let pressure = array(&got["pressure"]);
    for (m, p) in pressure.iter().enumerate() {
        assert_eq!(p["sensor_name"], PRESSURE_SENSOR_NAMES[m]);
        let layout = Matrix::from_index(m)
            .expect("six pressure entries")
            .layout();
        let pa = f64s(&p["pressure"]);
        let want: Vec<f64> = frame
            .matrix(&layout)
            .iter()
            .map(|&c| f64::from(c) * 0.000473 / 592.1 * 1e6)
            .collect();
        assert_eq!(pa.len(), want.len());
        for (a, b) in pa.iter().zip(&want) {
            assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} vs {b}");
        }
    }
    // /tf: every link of the hand model and the object, from the world frame, unit rotations.
    let children = strs(&got["tf_children"]);
    for link in [
        "sdh_palm_link",
        "f1_distal_link",
        "f2_distal_link",
        "thumb_distal_link",
        "object",
    ] {
        assert!(
            children.contains(&link),
            "{link} missing from /tf: {children:?}"
        );
    }
    assert_eq!(got["tf_parents"], serde_json::json!(["world"]));
    for n in f64s(&got["tf_quat_norms"]) {
        assert!((n - 1.0).abs() < 1e-9, "{n}");
    }
    let contacts = &got["contacts"];
    assert_eq!(
        contacts["fields"],
        serde_json::json!(["x", "y", "z", "force_n"])
    );
    assert_eq!(u64_of(&contacts["bytes"]), 16 * u64_of(&contacts["width"]));
    // Steps: every accepted step, in order, with its Qc and contact distance.
    let steps = array(&got["steps"]);
    for (s, r) in steps.iter().zip(&cap.steps) {
        assert_eq!(s["k"], r.k);
        assert_eq!(s["qc"].as_f64(), Some(r.qc));
        assert_eq!(s["distance_mm"].as_f64(), Some(r.distance_mm));
    }
    // Stamped on the simulated clock: the first tick at 0, the last at the run's end.
    let jt = array(&got["log_times"]["/sdh_controller/joint_states"]);
    assert_eq!(jt[0], 0);
    let period_ns = 10_000_000u64; // the scenario's 10 ms control period
    assert_eq!(jt[1].as_u64(), Some(period_ns * (cap.ticks as u64 - 1)));
}

#[test]
fn an_unwritable_mcap_path_is_bad_input_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("no/such/dir/run.mcap");
    let summary = dir.path().join("summary.json");
    let o = sdh2(&[
        "run",
        root().join(SCENARIO).to_str().unwrap(),
        "--mcap",
        file.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("run.mcap") && err.contains("cannot create the MCAP file"),
        "{err}"
    );
    assert!(o.stdout.is_empty(), "no run was made: {}", text(&o));
}

/// A file that cannot grow past 64 KiB (`ulimit -f`, SIGXFSZ ignored so that the write fails
/// with EFBIG as on a full disk): the export fails during the run; the run's summary is still
/// printed and written, then the export's failure is reported (exit 3).
#[cfg(target_os = "linux")]
#[test]
fn a_write_failing_during_the_export_keeps_the_run_result() {
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("summary.json");
    let file = dir.path().join("big.mcap");
    let o = Command::new("sh")
        .arg("-c")
        .arg("trap '' XFSZ; ulimit -f 128; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_sdh2"))
        .args(["run", root().join(SCENARIO).to_str().unwrap(), "--mcap"])
        .arg(&file)
        .arg("--summary")
        .arg(&summary)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("big.mcap") && err.contains("MCAP export is incomplete"),
        "{err}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["expected_met"], true);
    assert!(String::from_utf8_lossy(&o.stdout).contains("expected outcome met"));
}

/// A device that takes no byte at all is refused before the run.
#[cfg(target_os = "linux")]
#[test]
fn a_full_device_is_refused_before_the_run() {
    let o = sdh2(&[
        "run",
        root().join(SCENARIO).to_str().unwrap(),
        "--mcap",
        "/dev/full",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/dev/full: cannot write the MCAP file"));
    assert!(o.stdout.is_empty());
}

/// `sdh2 emulate --mcap`: what the virtual hand serves, every 10 ms of its clock.
#[test]
fn the_emulator_records_what_it_serves() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("emulate.mcap");
    let o = sdh2(&[
        "emulate",
        "--sdh-port",
        "0",
        "--dsa-port",
        "0",
        "--kinematic",
        "--duration-s",
        "2.5",
        "--mcap",
        file.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("emulate.mcap"));
    let got = decode(&file, 5);
    assert_eq!(got["profile"], "ros2");
    let topics = got["topics"].as_object().expect("topics by name");
    let ticks = u64_of(&topics["/sdh_controller/joint_states"]["count"]);
    // 2.5 s of wall clock at time scale 1, less the start-up: at least 1 s of samples.
    assert!(ticks >= 100, "{ticks} samples");
    for topic in [
        "/sdh_controller/tactile_data",
        "/sdh_controller/pressure",
        "/tf",
        "/sdh2/tick",
    ] {
        assert_eq!(topics[topic]["count"].as_u64(), Some(ticks), "{topic}");
    }
    // No client moved the hand: no controller steps.
    assert!(!topics.contains_key("/sdh2/step"));
    assert_eq!(got["joint_names"][0], "sdh_knuckle_joint");
    assert_eq!(array(&got["tactile"]).len(), 6);
    // One sample per 10 ms slot of the emulator's clock: n samples span more than n - 2 slots.
    let jt = array(&got["log_times"]["/sdh_controller/joint_states"]);
    let span_ns = u64_of(&jt[1]) - u64_of(&jt[0]);
    assert!(
        span_ns >= 10_000_000 * (ticks - 2),
        "{ticks} samples over {span_ns} ns"
    );
}

#[test]
fn the_emulator_refuses_an_unwritable_mcap_path() {
    let o = sdh2(&[
        "emulate",
        "--sdh-port",
        "0",
        "--dsa-port",
        "0",
        "--kinematic",
        "--duration-s",
        "30",
        "--mcap",
        "/nonexistent-dir/x.mcap",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("/nonexistent-dir/x.mcap") && err.contains("cannot create"),
        "{err}"
    );
}
