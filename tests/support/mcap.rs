//! Reading an MCAP file back in tests: the ROS 2 decoders of `mcap_decode.py` (the `mcap`,
//! `mcap-ros2-support` and `rosbags` packages, as `.ci/run` installs them) and the JSON they
//! print.

use super::cli::root;
use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// Decode `file` with the ROS 2 tools; `tick` is the tick whose messages are printed in full.
pub fn decode(file: &Path, tick: usize) -> Value {
    let out = Command::new("python3")
        .arg(root().join("tests/support/mcap_decode.py"))
        .arg(file)
        .arg(tick.to_string())
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "the decoders refused the file (pip install mcap mcap-ros2-support rosbags, as \
         .ci/run does):\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the decoder prints one JSON object")
}

/// The array at `v`.
pub fn array(v: &Value) -> &Vec<Value> {
    v.as_array()
        .unwrap_or_else(|| panic!("expected an array, got {v}"))
}

/// The strings of the array at `v`.
pub fn strs(v: &Value) -> Vec<&str> {
    array(v)
        .iter()
        .map(|s| {
            s.as_str()
                .unwrap_or_else(|| panic!("expected a string, got {s}"))
        })
        .collect()
}

/// The numbers of the array at `v`.
pub fn f64s(v: &Value) -> Vec<f64> {
    array(v)
        .iter()
        .map(|x| {
            x.as_f64()
                .unwrap_or_else(|| panic!("expected a number, got {x}"))
        })
        .collect()
}

/// The counts (tactile cells) of the array at `v`.
pub fn u16s(v: &Value) -> Vec<u16> {
    array(v)
        .iter()
        .map(|x| {
            x.as_u64()
                .and_then(|c| u16::try_from(c).ok())
                .unwrap_or_else(|| panic!("expected a 16-bit count, got {x}"))
        })
        .collect()
}

/// The unsigned integer at `v`.
pub fn u64_of(v: &Value) -> u64 {
    v.as_u64()
        .unwrap_or_else(|| panic!("expected an unsigned integer, got {v}"))
}
