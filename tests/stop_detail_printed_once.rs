//! Regression: `sdh2 run` printed the stop reason's name and then its detail in parentheses,
//! and the detail restates the reason with its own parentheses, so a stop read
//! "quality_worsened (quality worsened (Qc a -> b); ...)". The name and the detail are now
//! joined by a colon, and the reason appears once in words.

mod support;

use support::cli::{root, sdh2, text};

#[test]
fn the_stop_line_names_the_reason_once() {
    let scenario = root().join("scenarios/cylinder.toml");
    let out = sdh2(&["run", scenario.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("stop:"))
        .unwrap_or_else(|| panic!("no stop line\n{}", text(&out)));
    assert!(
        line.contains("stop:   quality_worsened: quality worsened (Qc "),
        "{line}"
    );
    assert_eq!(line.matches("quality worsened").count(), 1, "{line}");
    assert_eq!(line.matches('(').count(), 1, "{line}");
}
