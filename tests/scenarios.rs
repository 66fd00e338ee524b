//! Every shipped scenario loads; bad scenario files are rejected with the file and the line or
//! field named, by the library and by `sdh2 check` / `sdh2 run` (exit status 2).

use sdh2_testbed::scenario::{Scenario, ScenarioError, parse_scenario};
use std::path::{Path, PathBuf};
use std::process::Command;

fn shipped() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

fn cylinder_text() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cylinder.toml");
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn every_shipped_scenario_loads() {
    let files = shipped();
    assert!(
        files.len() >= 5,
        "expected the three paper scenarios and at least two variants: {files:?}"
    );
    for f in &files {
        let s = Scenario::load(f).unwrap_or_else(|e| panic!("{e}"));
        assert!(!s.name.is_empty());
    }
    let names: Vec<String> = files
        .iter()
        .filter_map(|f| f.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    for needed in ["cylinder", "ellipsoid", "two_curvature"] {
        assert!(
            names.iter().any(|n| n == needed),
            "missing scenarios/{needed}.toml"
        );
    }
}

#[test]
fn unknown_field_names_the_line() {
    let text = cylinder_text().replace("mass_kg = 0.05", "mass_kg = 0.05\ncolour = \"red\"");
    let line = text
        .lines()
        .position(|l| l.starts_with("colour"))
        .map(|i| i + 1)
        .unwrap_or(0);
    match parse_scenario(&text, Path::new("bad.toml")) {
        Err(ScenarioError::Parse {
            line: l, message, ..
        }) => {
            assert_eq!(l, line, "{message}");
            assert!(message.contains("colour"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

/// The ellipsoid is exact since December 2026: a file still giving its former hull's
/// `facet_deg` is refused with the key named, not silently read.
#[test]
fn an_ellipsoid_facet_key_is_refused() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/ellipsoid.toml");
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let old = text.replace(
        "semi_axes_mm = [24.0, 25.0, 30.0] }",
        "semi_axes_mm = [24.0, 25.0, 30.0], facet_deg = 3.0 }",
    );
    assert_ne!(old, text, "the ellipsoid's shape line moved");
    match parse_scenario(&old, Path::new("old.toml")) {
        Err(ScenarioError::Parse { message, .. }) => {
            assert!(message.contains("facet_deg"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn non_finite_and_absurd_values_name_the_field() {
    for (from, to, field) in [
        ("mass_kg = 0.05", "mass_kg = nan", "world.object.mass_kg"),
        ("mass_kg = 0.05", "mass_kg = -1.0", "world.object.mass_kg"),
        (
            "radius_mm = 26.0",
            "radius_mm = 1e300",
            "world.object.shape.radius_mm",
        ),
        ("lambda_mm = 1.0", "lambda_mm = inf", "controller.lambda_mm"),
        ("period_s = 0.01", "period_s = 0.0", "control.period_s"),
        (
            "max_steps = 300",
            "max_steps = 4000000000",
            "controller.max_steps",
        ),
    ] {
        let text = cylinder_text().replacen(from, to, 1);
        assert_ne!(text, cylinder_text(), "{from} not found");
        match parse_scenario(&text, Path::new("bad.toml")) {
            Err(ScenarioError::Invalid {
                field: f, problem, ..
            }) => assert_eq!(f, field, "{problem}"),
            other => panic!("{to}: expected an invalid-field error, got {other:?}"),
        }
    }
}

#[test]
fn bad_events_and_expectations_are_rejected() {
    let base = cylinder_text();
    let bad_reason = base.replace("stop_reason = [", "stop_reason = [\"fell_over_twice\", ");
    assert!(
        matches!(parse_scenario(&bad_reason, Path::new("x.toml")), Err(ScenarioError::Invalid { field, .. }) if field == "expect.stop_reason")
    );
    let bad_param = format!(
        "{base}\n[[events]]\nat = {{ step = 3 }}\naction = {{ kind = \"set_param\", name = \"colour\", value = 1.0 }}\n"
    );
    assert!(
        matches!(parse_scenario(&bad_param, Path::new("x.toml")), Err(ScenarioError::Invalid { field, .. }) if field == "events[0].action.name")
    );
    let bad_kind =
        format!("{base}\n[[events]]\nat = {{ step = 3 }}\naction = {{ kind = \"explode\" }}\n");
    assert!(matches!(
        parse_scenario(&bad_kind, Path::new("x.toml")),
        Err(ScenarioError::Parse { .. })
    ));
    let ok = format!(
        "{base}\n[[events]]\nat = {{ time_s = 1.5 }}\naction = {{ kind = \"impulse\", impulse_ns = [0.0, 0.0, 0.01] }}\n"
    );
    assert!(parse_scenario(&ok, Path::new("x.toml")).is_ok());
}

fn sdh2(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sdh2"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn check_and_run_exit_2_on_bad_files() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        cylinder_text().replace("mass_kg = 0.05", "mass_kg = \"heavy\""),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let bad_s = bad.to_string_lossy().into_owned();
    let (code, _, err) = sdh2(&["check", &bad_s]);
    assert_eq!(code, 2);
    assert!(
        err.contains("bad.toml:") && err.contains("mass_kg"),
        "{err}"
    );
    let (code, _, err) = sdh2(&["run", &bad_s]);
    assert_eq!(code, 2);
    assert!(err.contains("bad.toml"), "{err}");
    let (code, _, err) = sdh2(&["run", "/nonexistent/none.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("none.toml"), "{err}");
    let binary = dir.path().join("binary.toml");
    std::fs::write(&binary, [0xffu8, 0xfe, 0x00, 0x41]).unwrap_or_else(|e| panic!("{e}"));
    let (code, _, _) = sdh2(&["check", &binary.to_string_lossy()]);
    assert_eq!(code, 2);
    let files: Vec<String> = shipped()
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let mut args = vec!["check"];
    args.extend(files.iter().map(String::as_str));
    let (code, out, err) = sdh2(&args);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), files.len());
}

#[test]
fn hardware_backend_without_connection_flags_is_bad_input() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cylinder.toml");
    let (code, _, err) = sdh2(&["run", &p.to_string_lossy(), "--backend", "sdh2"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--tcp"), "{err}");
}
