//! The shipped fingertip mesh is exactly what `sim::geometry` generates from the paper's
//! surface. Regenerate with
//! `cargo test --release --test sim_assets -- --ignored write_the_fingertip_asset`, then run
//! the comparison again: it only reads the shipped file, so it never compares a file with
//! itself.

use sdh2_testbed::sim::{fingertip_mesh, read_stl_vertices_mm, write_stl_m};
use std::path::PathBuf;

fn asset() -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sdh2_fingertip.stl")
}

#[test]
fn shipped_fingertip_mesh_matches_the_generator() {
    let path = asset();
    let generated = write_stl_m(&fingertip_mesh());
    let shipped =
        std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let a = read_stl_vertices_mm(&shipped).unwrap_or_else(|e| panic!("{e}"));
    let b = read_stl_vertices_mm(&generated).unwrap_or_else(|e| panic!("{e}"));
    assert!(!a.is_empty(), "{} has no triangles", path.display());
    assert_eq!(a.len(), b.len(), "regenerate the asset (see the file doc)");
    for (p, q) in a.iter().zip(&b) {
        assert!((0..3).all(|k| (p[k] - q[k]).abs() < 1e-6), "{p:?} vs {q:?}");
    }
}

/// Writes the generator's mesh over the shipped asset (run by hand, see the file doc).
#[test]
#[ignore = "writes assets/sdh2_fingertip.stl; run by hand to regenerate it"]
fn write_the_fingertip_asset() {
    let path = asset();
    std::fs::write(&path, write_stl_m(&fingertip_mesh()))
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}
