//! Running the `sdh2` binary from integration tests.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The crate root (scenarios/, campaigns/ live there).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Run `sdh2` with `args` and collect its output.
pub fn sdh2(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sdh2"))
        .args(args)
        .output()
        .expect("sdh2 runs")
}

/// Exit status, stdout and stderr, for assertion messages.
pub fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A campaign output folder's `report.json`.
pub fn report(dir: &Path) -> serde_json::Value {
    let t = std::fs::read_to_string(dir.join("report.json")).unwrap();
    serde_json::from_str(&t).unwrap()
}
