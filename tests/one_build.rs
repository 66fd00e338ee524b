//! One dependency build: the normal build (`cargo build --release`, what `cargo run` builds)
//! and the test build (`cargo test --release`, `cargo clippy --all-targets`) resolve the same
//! features for every package they share, so the second compiles no dependency again.
//!
//! Cargo's resolver (edition 2024) unifies dev-dependency features only into builds that have
//! dev units, so a dev-dependency that turns on a feature in a shared package (proptest, tempfile
//! and criterion did: `serde/alloc`, `getrandom/std`, `rustix/fs`) makes the test build recompile
//! that package and everything above it. `Cargo.toml` turns those features on in the normal
//! dependencies; this test fails when a new dev-dependency (or an update) brings such a split back.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

/// `cargo tree` over the given edge kinds: package id -> the features it is built with.
fn features(edges: &str) -> BTreeMap<String, BTreeSet<String>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let out = Command::new(cargo)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "tree", "--locked", "--prefix", "none", "-f", "{p}|{f}", "-e",
        ])
        .arg(format!("{edges},features"))
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo tree -e {edges},features failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8(out.stdout).expect("utf-8").lines() {
        let Some((package, feats)) = line.split_once('|') else {
            continue;
        };
        // "name vX.Y.Z (/path)" or "name vX.Y.Z (proc-macro)": keep "name vX.Y.Z".
        let id: String = package
            .split(" (")
            .next()
            .unwrap_or(package)
            .trim()
            .to_string();
        let entry = map.entry(id).or_default();
        entry.extend(
            feats
                .trim_end_matches(" (*)")
                .split(',')
                .filter(|f| !f.is_empty())
                .map(str::to_string),
        );
    }
    map
}

#[test]
fn normal_and_test_builds_share_every_feature_set() {
    assert!(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("Cargo.lock")
            .exists()
    );
    let normal = features("normal,build");
    let test = features("normal,build,dev");
    assert!(
        normal.len() > 100,
        "the normal tree has {} packages",
        normal.len()
    );
    let mut differ = Vec::new();
    for (id, feats) in &normal {
        let Some(test_feats) = test.get(id) else {
            panic!("{id} is in the normal build but not in the test build");
        };
        if feats != test_feats {
            let only_test: Vec<_> = test_feats.difference(feats).cloned().collect();
            let only_normal: Vec<_> = feats.difference(test_feats).cloned().collect();
            differ.push(format!(
                "{id}: test build only {only_test:?}, normal build only {only_normal:?}"
            ));
        }
    }
    assert!(
        differ.is_empty(),
        "the test build would recompile these packages (turn the features on in \
         [dependencies]):\n{}",
        differ.join("\n")
    );
}
