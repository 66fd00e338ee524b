//! Where a rerun recording goes: a file, a spawned viewer or a running one (rerun's own
//! convention; `cli` turns its `--save`, `--spawn` and `--connect` flags into one).

use std::path::PathBuf;

/// The gRPC proxy a local rerun viewer listens on by default.
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Where to send a rerun recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RerunSink {
    /// Write an .rrd file.
    Save(PathBuf),
    /// Spawn a viewer and stream to it.
    Spawn,
    /// Stream to a viewer at this gRPC proxy URL.
    Connect(String),
}
