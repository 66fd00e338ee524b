//! `sdh2 run --save` on a real scenario: the recording exists, passes `rerun rrd verify` of
//! the same rerun version, and the same scenario and seed give the same data; `--plot` writes
//! the three figures (Qc, joints, distance), each well-formed SVG with every series drawn.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

fn sdh2(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sdh2"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{e}"))
}

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cylinder_stop_request.toml")
}

fn rerun_cli() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("rerun"))
        .find(|p| p.is_file())
}

#[test]
fn saved_recording_verifies_and_is_reproducible() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let (a, b) = (dir.path().join("a.rrd"), dir.path().join("b.rrd"));
    for file in [&a, &b] {
        let out = sdh2(&[
            "run".as_ref(),
            scenario().as_os_str(),
            "--save".as_ref(),
            file.as_os_str(),
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let len = std::fs::metadata(file).map(|m| m.len()).unwrap_or(0);
        assert!(len > 10_000, "{} is only {len} bytes", file.display());
    }
    match rerun_cli() {
        Some(cli) => {
            let out = Command::new(&cli)
                .args(["rrd", "verify"])
                .args([&a, &b])
                .output()
                .unwrap_or_else(|e| panic!("{e}"));
            assert!(
                out.status.success(),
                "rrd verify: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            // Row ids are wall-clock TUIDs and chunk order follows a hash map (rerun 0.36):
            // the data, not the bytes, is what must match.
            let out = Command::new(&cli)
                .args(["rrd", "compare", "--unordered"])
                .args([&a, &b])
                .output()
                .unwrap_or_else(|e| panic!("{e}"));
            assert!(
                out.status.success(),
                "rrd compare: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        None if std::env::var_os("CI").is_some() => {
            panic!("CI must have the rerun CLI (pip install rerun-sdk==0.36.3)")
        }
        None => eprintln!("note: rerun CLI not on PATH; verify skipped"),
    }
}

#[test]
fn plot_writes_the_three_figures_with_data() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let figs = dir.path().join("figs");
    let out = sdh2(&[
        "run".as_ref(),
        scenario().as_os_str(),
        "--plot".as_ref(),
        figs.as_os_str(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // One point per manipulation step in every series: Qc (black), the four joints (red,
    // blue, black, green), sensed and commanded distance (black, red).
    let qc = support::svg::read(&figs.join("qc.svg"));
    let steps = qc.longest_curve("#000000").len();
    assert!(steps >= 2, "qc.svg draws {steps} points");
    let figures = [
        ("qc.svg", qc, &["#000000"][..]),
        (
            "joints.svg",
            support::svg::read(&figs.join("joints.svg")),
            &["#FF0000", "#0000FF", "#000000", "#009600"][..],
        ),
        (
            "distance.svg",
            support::svg::read(&figs.join("distance.svg")),
            &["#000000", "#FF0000"][..],
        ),
    ];
    for (name, fig, colors) in &figures {
        for color in *colors {
            let curve = fig.longest_curve(color);
            assert_eq!(curve.len(), steps, "{name} {color}: {curve:?}");
            assert!(curve.iter().all(|&p| fig.contains(p)), "{name} {color}");
            // Steps go right.
            assert!(curve.windows(2).all(|w| w[1].0 > w[0].0), "{name} {color}");
        }
    }
}

#[test]
fn unwritable_outputs_are_bad_input() {
    let out = sdh2(&[
        "run".as_ref(),
        scenario().as_os_str(),
        "--save".as_ref(),
        "/nonexistent/dir/x.rrd".as_ref(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = sdh2(&[
        "run".as_ref(),
        scenario().as_os_str(),
        "--summary".as_ref(),
        "/nonexistent/dir/s.json".as_ref(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/dir/s.json"));
}
