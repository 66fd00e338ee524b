//! The shipped fingertip mesh is exactly what `sim::geometry` generates from the paper's
//! surface. Regenerate with `SDH2_WRITE_ASSETS=1 cargo test --release --test sim_assets`.

use sdh2_testbed::sim::{fingertip_mesh, read_stl_vertices_mm, write_stl_m};

#[test]
fn shipped_fingertip_mesh_matches_the_generator() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sdh2_fingertip.stl");
    let generated = write_stl_m(&fingertip_mesh());
    if std::env::var_os("SDH2_WRITE_ASSETS").is_some() {
        std::fs::write(&path, &generated)
            .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
    }
    let shipped =
        std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let a = read_stl_vertices_mm(&shipped).unwrap_or_else(|e| panic!("{e}"));
    let b = read_stl_vertices_mm(&generated).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(a.len(), b.len(), "regenerate the asset (see the file doc)");
    for (p, q) in a.iter().zip(&b) {
        assert!((0..3).all(|k| (p[k] - q[k]).abs() < 1e-6), "{p:?} vs {q:?}");
    }
}
