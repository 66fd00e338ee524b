//! `sdh2 kin` as a user calls it: JSON on stdout, exit status 1 for no solution, 2 for bad
//! arguments, negative values written as people type them.

use std::process::Command;

fn sdh2(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sdh2"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run sdh2: {e}"));
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s.trim()).unwrap_or_else(|e| panic!("not JSON ({e}): {s}"))
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn fk_all_zero_is_the_golden_point() {
    let (code, out, _) = sdh2(&[
        "kin", "fk", "--finger", "1", "--prox", "0", "--dist", "0", "--cgx", "0",
    ]);
    assert_eq!(code, 0);
    let v = json(&out);
    assert!((num(&v["contact_mm"][0]) - 15.0).abs() < 1e-9);
    assert!((num(&v["contact_mm"][1]) - 104.0).abs() < 1e-9);
    assert!((num(&v["normal"][0]) - 1.0).abs() < 1e-12);
    assert!((num(&v["r_mm"]) - 531.25f64.sqrt()).abs() < 1e-9);
    assert!((num(&v["phi_deg"]) - 17.5f64.atan2(15.0).to_degrees()).abs() < 1e-9);
}

#[test]
fn negative_angles_round_trip_through_ik() {
    let (code, out, err) = sdh2(&[
        "kin", "fk", "--finger", "2", "--prox", "30", "--dist", "-20", "--cgx", "10",
    ]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    let (x, z) = (num(&v["contact_mm"][0]), num(&v["contact_mm"][1]));
    assert!((x - 3.202558818976).abs() < 1e-9 && (z - 99.388687970186).abs() < 1e-9);
    let (xs, zs) = (format!("{x}"), format!("{z}"));
    let (code, out, err) = sdh2(&[
        "kin", "ik", "--finger", "2", "--x", &xs, "--z", &zs, "--cgx", "10",
    ]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert!((num(&v["prox_deg"]) - 30.0).abs() < 1e-6);
    assert!((num(&v["dist_deg"]) + 20.0).abs() < 1e-6);
}

#[test]
fn unreachable_point_exits_1_with_one_line() {
    let (code, out, err) = sdh2(&[
        "kin", "ik", "--finger", "1", "--x", "0", "--z", "300", "--cgx", "5",
    ]);
    assert_eq!(code, 1);
    assert!(out.is_empty());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("between"), "{err}");
}

#[test]
fn bad_arguments_exit_2() {
    for args in [
        vec![
            "kin", "fk", "--finger", "3", "--prox", "0", "--dist", "0", "--cgx", "0",
        ],
        vec![
            "kin", "fk", "--finger", "1", "--prox", "nan", "--dist", "0", "--cgx", "0",
        ],
        vec![
            "kin", "fk", "--finger", "1", "--prox", "abc", "--dist", "0", "--cgx", "0",
        ],
        vec![
            "kin", "ik", "--finger", "1", "--x", "inf", "--z", "0", "--cgx", "0",
        ],
        vec!["kin", "fk", "--finger", "1"],
    ] {
        let (code, _, err) = sdh2(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(!err.is_empty());
    }
}

#[test]
fn off_surface_cgx_is_a_clean_failure() {
    let (code, _, err) = sdh2(&[
        "kin", "fk", "--finger", "1", "--prox", "0", "--dist", "0", "--cgx", "70",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("cgx"), "{err}");
}
