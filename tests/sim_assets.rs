//! The shipped fingertip mesh is exactly (byte for byte) what `sim::shapes::geometry`
//! generates from the paper's surface. Regenerate with
//! `cargo test --release --test sim_assets -- --ignored write_the_fingertip_asset`, then run
//! the comparison again: it only reads the shipped file, so it never compares a file with
//! itself.

use sdh2_testbed::mesh::parse_stl;
use sdh2_testbed::sim::{fingertip_mesh, fingertip_stl};
use std::path::PathBuf;

fn asset() -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sdh2_fingertip.stl")
}

#[test]
fn shipped_fingertip_mesh_matches_the_generator() {
    let path = asset();
    let generated = fingertip_stl();
    let shipped =
        std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let a = parse_stl(&shipped, &path).unwrap_or_else(|e| panic!("{e}"));
    assert!(!a.is_empty(), "{} has no triangles", path.display());
    assert_eq!(
        a.len(),
        fingertip_mesh().triangles.len(),
        "regenerate the asset (see the file doc)"
    );
    assert!(
        shipped == generated,
        "{} differs from the generator's bytes; regenerate it (see the file doc)",
        path.display()
    );
}

/// Writes the generator's mesh over the shipped asset (run by hand, see the file doc).
#[test]
#[ignore = "writes assets/sdh2_fingertip.stl; run by hand to regenerate it"]
fn write_the_fingertip_asset() {
    let path = asset();
    std::fs::write(&path, fingertip_stl())
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}
