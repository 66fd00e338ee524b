//! The exported messages, encoded as CDR in the field order of [`super::schemas`].

use super::cdr::CdrWriter;
use crate::controller::StepRecord;
use crate::hand::{Axis, JointVector, NUM_AXES};
use crate::tactile::{CELLS_X, MATRIX_COUNT, Matrix, PadContact, TactileFrame};
use nalgebra::Isometry3;

/// The schunk_sdh node's joint names, in the order it publishes them, with the SDH axis each
/// one reads (`schunk_sdh/ros/src/sdh.cpp`, `updateJointState`: its `finger_2x` joints are SDH
/// finger 0, the paper's f1; its `finger_1x` joints are SDH finger 2, the paper's f2).
pub const ROS_JOINTS: [(&str, Axis); NUM_AXES] = [
    ("sdh_knuckle_joint", Axis::Base),
    ("sdh_thumb_2_joint", Axis::ThumbProximal),
    ("sdh_thumb_3_joint", Axis::ThumbDistal),
    ("sdh_finger_12_joint", Axis::F2Proximal),
    ("sdh_finger_13_joint", Axis::F2Distal),
    ("sdh_finger_22_joint", Axis::F1Proximal),
    ("sdh_finger_23_joint", Axis::F1Distal),
];

/// The node's tactile matrix order: message entry i holds `TACTILE_ORDER[i]`
/// (`dsa_reorder = {2, 3, 4, 5, 0, 1}` in DSA numbers: thumb, SDH finger 2, SDH finger 0;
/// proximal first).
pub const TACTILE_ORDER: [Matrix; MATRIX_COUNT] = [
    Matrix::ThumbProximal,
    Matrix::ThumbDistal,
    Matrix::F2Proximal,
    Matrix::F2Distal,
    Matrix::F1Proximal,
    Matrix::F1Distal,
];

/// The node's name of the link of DSA matrix number `m` in its pressure message (entry `m`):
/// `"sdh_" + finger_names_[m / 2] + (m % 2 + 2) + "_link"` with
/// `finger_names_ = {"finger_2", "thumb_", "finger_1"}`.
pub const PRESSURE_SENSOR_NAMES: [&str; MATRIX_COUNT] = [
    "sdh_finger_22_link",
    "sdh_finger_23_link",
    "sdh_thumb_2_link",
    "sdh_thumb_3_link",
    "sdh_finger_12_link",
    "sdh_finger_13_link",
];

/// The node's default calibration (`dsa_calib_pressure` 0.000473 N/mm^2 at
/// `dsa_calib_voltage` 592.1 mV): pascals per count, `counts * 0.000473 / 592.1 * 1e6`.
pub const PASCAL_PER_COUNT: f64 = 0.000473 / 592.1 * 1e6;

/// The fixed frame every transform and point is given in: the paper's world frame, m.
pub const WORLD_FRAME: &str = "world";
/// The object's frame in `/tf`.
pub const OBJECT_FRAME: &str = "object";

/// A time on the run's clock as ROS `builtin_interfaces/Time`, and in ns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stamp {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds in the second.
    pub nanosec: u32,
}

impl Stamp {
    /// The stamp of `ns` nanoseconds since the run started.
    pub fn from_ns(ns: u64) -> Stamp {
        Stamp {
            sec: i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX),
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }
}

fn header(w: &mut CdrWriter, stamp: Stamp, frame_id: &str) {
    w.i32(stamp.sec);
    w.u32(stamp.nanosec);
    w.string(frame_id);
}

/// `sensor_msgs/msg/JointState`: the sensed joints under the node's names, rad. The backends
/// report no joint velocity, so `velocity` (like `effort`) is empty.
pub fn joint_state(stamp: Stamp, joints: &JointVector) -> Vec<u8> {
    let mut w = CdrWriter::new();
    header(&mut w, stamp, "");
    let names = ROS_JOINTS.map(|(n, _)| n);
    w.string_seq(&names);
    w.f64_seq(&ROS_JOINTS.map(|(_, a)| joints.get(a)));
    w.f64_seq(&[]);
    w.f64_seq(&[]);
    w.into_bytes()
}

/// `schunk_sdh/msg/TactileSensor`: the six matrices in the node's order, `matrix_id` the
/// entry's index, cells row-major (`cells_x * y + x`) as the frame holds them.
pub fn tactile_sensor(stamp: Stamp, frame: &TactileFrame) -> Vec<u8> {
    let mut w = CdrWriter::new();
    header(&mut w, stamp, "");
    w.seq_len(MATRIX_COUNT);
    for (i, m) in TACTILE_ORDER.into_iter().enumerate() {
        let layout = m.layout();
        w.u32(i as u32);
        w.i16(CELLS_X as i16);
        w.i16(layout.cells_y as i16);
        let cells: Vec<i16> = frame.matrix(&layout).iter().map(|&c| c as i16).collect();
        w.i16_seq(&cells);
    }
    w.into_bytes()
}

/// `schunk_sdh/msg/PressureArrayList`: entry m is DSA matrix m in pascals, as the node
/// converts with its default calibration.
pub fn pressure_array_list(stamp: Stamp, frame: &TactileFrame) -> Vec<u8> {
    let mut w = CdrWriter::new();
    header(&mut w, stamp, "");
    w.seq_len(MATRIX_COUNT);
    for (m, name) in Matrix::ALL.into_iter().zip(PRESSURE_SENSOR_NAMES) {
        let layout = m.layout();
        w.string(name);
        w.u16(CELLS_X as u16);
        w.u16(layout.cells_y as u16);
        let pa: Vec<f64> = frame
            .matrix(&layout)
            .iter()
            .map(|&c| f64::from(c) * PASCAL_PER_COUNT)
            .collect();
        w.f64_seq(&pa);
    }
    w.into_bytes()
}

/// One `geometry_msgs/TransformStamped` for `/tf`: `child` in the world frame, m.
pub struct FramePose<'a> {
    /// The child frame (a URDF link or the object).
    pub child: &'a str,
    /// world_from_child, m.
    pub world_from_child: Isometry3<f64>,
}

/// `tf2_msgs/msg/TFMessage`: every pose as world -> child.
pub fn tf_message(stamp: Stamp, poses: &[FramePose<'_>]) -> Vec<u8> {
    let mut w = CdrWriter::new();
    w.seq_len(poses.len());
    for p in poses {
        header(&mut w, stamp, WORLD_FRAME);
        w.string(p.child);
        let t = p.world_from_child.translation.vector;
        for c in [t.x, t.y, t.z] {
            w.f64(c);
        }
        let q = p.world_from_child.rotation.into_inner().coords; // [x, y, z, w]
        for c in [q.x, q.y, q.z, q.w] {
            w.f64(c);
        }
    }
    w.into_bytes()
}

/// One point of the contacts cloud.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CloudPoint {
    /// Position in the world frame, m.
    pub position_m: [f32; 3],
    /// Normal force, N.
    pub force_n: f32,
}

/// `sensor_msgs/msg/PointCloud2` of `points` in the world frame: fields x, y, z, force_n
/// (FLOAT32 = 7), little-endian, one row.
pub fn point_cloud(stamp: Stamp, points: &[CloudPoint]) -> Vec<u8> {
    const FLOAT32: u8 = 7;
    const POINT_STEP: u32 = 16;
    let mut w = CdrWriter::new();
    header(&mut w, stamp, WORLD_FRAME);
    w.u32(1);
    w.u32(points.len() as u32);
    w.seq_len(4);
    for (i, name) in ["x", "y", "z", "force_n"].into_iter().enumerate() {
        w.string(name);
        w.u32(4 * i as u32);
        w.u8(FLOAT32);
        w.u32(1);
    }
    w.bool(false);
    w.u32(POINT_STEP);
    w.u32(POINT_STEP * points.len() as u32);
    let mut data = Vec::with_capacity(points.len() * POINT_STEP as usize);
    for p in points {
        for c in [p.position_m[0], p.position_m[1], p.position_m[2], p.force_n] {
            data.extend_from_slice(&c.to_le_bytes());
        }
    }
    w.u8_seq(&data);
    w.bool(true);
    w.into_bytes()
}

/// `sdh2_testbed/msg/Step`; contacts in the world frame (the paper's plane y = 0), m.
pub fn step(stamp: Stamp, s: &StepRecord) -> Vec<u8> {
    let mut w = CdrWriter::new();
    header(&mut w, stamp, WORLD_FRAME);
    w.u32(s.k);
    w.f64(s.qc);
    s.joints_deg.iter().for_each(|&v| w.f64(v));
    s.targets_deg.iter().for_each(|&v| w.f64(v));
    w.f64(s.grasp_force_n);
    s.pad_force_n.iter().for_each(|&v| w.f64(v));
    s.cgx_mm.iter().for_each(|&v| w.f64(v));
    for [x, z] in s.contacts_mm {
        w.f64(x * 1e-3);
        w.f64(0.0);
        w.f64(z * 1e-3);
    }
    w.f64(s.distance_mm);
    w.f64(s.commanded_distance_mm);
    w.f64(s.planned_distance_mm);
    w.into_bytes()
}

/// `sdh2_testbed/msg/Tick`: the fingertip contacts extracted on this tick and the targets
/// sent.
pub fn tick(stamp: Stamp, pads: &[PadContact; 2], targets: &JointVector) -> Vec<u8> {
    let mut w = CdrWriter::new();
    header(&mut w, stamp, "");
    pads.iter().for_each(|p| w.bool(p.in_contact));
    pads.iter().for_each(|p| w.f64(p.cgx_mm));
    pads.iter().for_each(|p| w.f64(p.cgy_mm));
    pads.iter().for_each(|p| w.f64(p.force_n));
    pads.iter().for_each(|p| w.f64(p.area_mm2));
    targets.0.iter().for_each(|&v| w.f64(v));
    w.into_bytes()
}
