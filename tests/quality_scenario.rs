//! The `[controller.quality]` keys: old files keep the paper's defaults, good tables load, and
//! bad ones are refused with the field and the line named (exit 2 from `sdh2 check`).

mod support;

use sdh2_testbed::controller::GradientSource;
use sdh2_testbed::scenario::{ScenarioError, parse_scenario};
use std::path::Path;

fn cylinder_text() -> String {
    let p = support::cli::root().join("scenarios/cylinder.toml");
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The cylinder with a `[controller.quality]` table (inserted before `[expect]`), and the
/// 1-based line of the table's line that starts with `key`.
fn with_quality(table: &str, key: &str) -> (String, usize) {
    let base = cylinder_text();
    let text = base.replacen(
        "[expect]",
        &format!("[controller.quality]\n{table}\n\n[expect]"),
        1,
    );
    assert_ne!(text, base, "[expect] not found");
    let header = text
        .lines()
        .position(|l| l == "[controller.quality]")
        .unwrap_or_else(|| panic!("no table"));
    let line = text
        .lines()
        .enumerate()
        .skip(header)
        .find(|(_, l)| l.starts_with(key))
        .map_or(header + 1, |(i, _)| i + 1);
    (text, line)
}

#[test]
fn old_files_get_comfort_and_analytic() {
    let s = parse_scenario(&cylinder_text(), Path::new("cylinder.toml")).unwrap();
    assert!(s.controller.quality.is_paper_default());
    assert_eq!(s.controller.quality.measure().name(), "comfort");
}

#[test]
fn good_tables_load() {
    let (text, _) = with_quality(
        "measure = \"weighted\"\ngradient = \"online\"\nterms = { comfort = 1.0, friction_margin = 0.5 }\nforgetting = 0.85\nsqueeze_dither_mm = 0.3",
        "measure",
    );
    let s = parse_scenario(&text, Path::new("w.toml")).unwrap_or_else(|e| panic!("{e}"));
    let q = s.controller.quality;
    assert_eq!(q.measure().name(), "weighted");
    assert_eq!(q.gradient, GradientSource::Online);
    // Not the defaults (0.8 and 0.2), so the keys are read.
    assert_eq!(q.online.forgetting, 0.85);
    assert_eq!(q.online.squeeze_dither_mm, 0.3);
    let (text, _) = with_quality("measure = \"joint_limit_distance\"", "measure");
    let s = parse_scenario(&text, Path::new("j.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.controller.quality.gradient, GradientSource::Analytic);
}

#[test]
fn bad_tables_name_the_field_and_the_line() {
    for (table, key, needle) in [
        ("measure = \"grace\"", "measure", "grace"),
        (
            "measure = \"weighted\"\ngradient = \"online\"\nterms = { comfort = -1.0 }",
            "terms",
            "weight",
        ),
        (
            "measure = \"weighted\"\ngradient = \"online\"\nterms = { comfort = 0.0, manipulability = 0.0 }",
            "terms",
            "controller.quality.terms",
        ),
        (
            "measure = \"weighted\"\ngradient = \"online\"\nterms = { elegance = 1.0 }",
            "terms",
            "elegance",
        ),
        (
            "measure = \"friction_margin\"\ngradient = \"analytic\"",
            "gradient",
            "controller.quality.gradient",
        ),
        (
            "measure = \"weighted\"\nterms = { comfort = 1.0, manipulability = 1.0 }",
            "measure",
            "controller.quality.gradient",
        ),
        (
            "measure = \"comfort\"\nterms = { comfort = 1.0 }",
            "terms",
            "controller.quality.terms",
        ),
        (
            "measure = \"comfort\"\ngradient = \"sideways\"",
            "gradient",
            "sideways",
        ),
    ] {
        let (text, line) = with_quality(table, key);
        match parse_scenario(&text, Path::new("bad.toml")) {
            Err(ScenarioError::Parse {
                line: l, message, ..
            }) => {
                assert_eq!(l, line, "{table}: {message}");
                assert!(message.contains(needle), "{table}: {message}");
            }
            other => panic!("{table}: expected a parse error, got {other:?}"),
        }
    }
}

#[test]
fn estimator_constants_out_of_range_name_the_field() {
    let (text, _) = with_quality(
        "measure = \"manipulability\"\ngradient = \"online\"\nforgetting = 1.5",
        "forgetting",
    );
    match parse_scenario(&text, Path::new("bad.toml")) {
        Err(ScenarioError::Invalid { field, .. }) => {
            assert_eq!(field, "controller.quality.forgetting")
        }
        other => panic!("expected an invalid-field error, got {other:?}"),
    }
}

#[test]
fn check_exits_2_naming_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let (text, line) = with_quality(
        "measure = \"manipulability\"\ngradient = \"analytic\"",
        "gradient",
    );
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, text).unwrap_or_else(|e| panic!("{e}"));
    let out = support::cli::sdh2(&["check", &bad.to_string_lossy()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{}", support::cli::text(&out));
    assert!(
        err.contains(&format!("bad.toml:{line}:")) && err.contains("controller.quality.gradient"),
        "{err}"
    );
}
