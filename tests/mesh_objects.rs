//! A user's mesh as the object (`shape.kind = "mesh"`): bad files exit `sdh2` with status 2
//! naming the file; volume, centre of mass and inertia match closed forms; STL binary, STL
//! ASCII and OBJ give the same collider; a decomposition follows a body that is not convex;
//! the shipped egg is what its profile says and its scenario runs.

mod support;

use sdh2_testbed::mesh::weld;
use sdh2_testbed::scenario::Scenario;
use sdh2_testbed::sim::{ObjectMesh, ObjectShape, load_object_mesh};
use std::path::{Path, PathBuf};
use support::cli::{root, sdh2, text};

type Tri = [[f32; 3]; 3];

/// The closed, outward-wound surface of the box `lo`..`hi`, 12 triangles.
fn box_triangles(lo: [f32; 3], hi: [f32; 3]) -> Vec<Tri> {
    let c = |i: usize| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    // Faces as corner quads, counter-clockwise seen from outside.
    let quads = [
        [0, 2, 3, 1], // z = lo
        [4, 5, 7, 6], // z = hi
        [0, 1, 5, 4], // y = lo
        [2, 6, 7, 3], // y = hi
        [0, 4, 6, 2], // x = lo
        [1, 3, 7, 5], // x = hi
    ];
    quads
        .iter()
        .flat_map(|q| [[c(q[0]), c(q[1]), c(q[2])], [c(q[0]), c(q[2]), c(q[3])]])
        .collect()
}

/// The regular octahedron |x| + |y| + |z| <= a, outward wound.
fn octahedron(a: f32) -> Vec<Tri> {
    let mut out = Vec::new();
    for sx in [-1.0f32, 1.0] {
        for sy in [-1.0f32, 1.0] {
            for sz in [-1.0f32, 1.0] {
                let (x, y, z) = ([sx * a, 0.0, 0.0], [0.0, sy * a, 0.0], [0.0, 0.0, sz * a]);
                // x, y, z is counter-clockwise from outside when the octant is right-handed.
                out.push(if sx * sy * sz > 0.0 {
                    [x, y, z]
                } else {
                    [x, z, y]
                });
            }
        }
    }
    out
}

fn binary_stl(tris: &[Tri]) -> Vec<u8> {
    let mut out = vec![b' '; 80];
    out.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        out.extend_from_slice(&[0u8; 12]);
        for v in t {
            for c in v {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

fn ascii_stl(tris: &[Tri]) -> String {
    let mut s = String::from("solid test\n");
    for t in tris {
        s.push_str("  facet normal 0 0 0\n    outer loop\n");
        for v in t {
            // `{}` of an f32 is its shortest exact decimal: it reads back bit for bit.
            s.push_str(&format!("      vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid test\n");
    s
}

fn obj(tris: &[Tri]) -> String {
    let mesh = weld(tris);
    let mut s = String::from("# test\no body\n");
    for v in &mesh.vertices {
        s.push_str(&format!("v {} {} {}\n", v[0], v[1], v[2]));
    }
    for t in &mesh.triangles {
        s.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    s
}

fn prepared(tris: &[Tri], mm_per_unit: f64) -> ObjectMesh {
    ObjectMesh::from_mesh(&weld(tris), mm_per_unit, false, Path::new("test.stl"))
        .unwrap_or_else(|e| panic!("{e}"))
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-9)
}

#[test]
fn a_box_has_the_closed_form_volume_centre_and_inertia() {
    // 20 x 30 x 40 mm, centred at (1, 2, 3): V = abc, I_xx / m = (b^2 + c^2) / 12, ...
    let (a, b, c) = (20.0, 30.0, 40.0);
    let m = prepared(
        &box_triangles([-9.0, -13.0, -17.0], [11.0, 17.0, 23.0]),
        1.0,
    );
    assert!(close(m.volume_mm3, a * b * c, 1e-5), "{}", m.volume_mm3);
    for (got, want) in m.center_of_mass_mm.iter().zip([1.0, 2.0, 3.0]) {
        assert!((got - want).abs() < 1e-4, "{:?}", m.center_of_mass_mm);
    }
    let i = m.inertia_per_kg_mm2;
    let want = [
        (b * b + c * c) / 12.0,
        (a * a + c * c) / 12.0,
        (a * a + b * b) / 12.0,
    ];
    for k in 0..3 {
        assert!(close(i[k][k], want[k], 1e-4), "{i:?} against {want:?}");
        for l in 0..3 {
            if l != k {
                assert!(i[k][l].abs() < 1e-3 * want[0], "{i:?}");
            }
        }
    }
    // The same box written in metres with mm_per_unit = 1000 is the same object.
    let metres = box_triangles([-0.009, -0.013, -0.017], [0.011, 0.017, 0.023]);
    let m2 = prepared(&metres, 1000.0);
    assert!(close(m2.volume_mm3, m.volume_mm3, 1e-4));
    for (k, (row2, row)) in m2.inertia_per_kg_mm2.iter().zip(&i).enumerate() {
        assert!(close(row2[k], row[k], 1e-4));
    }
}

#[test]
fn an_octahedron_has_the_closed_form_volume_and_inertia() {
    // |x| + |y| + |z| <= a: V = 4 a^3 / 3, E[x^2] = a^2 / 10, so I_xx / m = a^2 / 5.
    let a = 25.0f64;
    let m = prepared(&octahedron(a as f32), 1.0);
    assert!(close(m.volume_mm3, 4.0 * a.powi(3) / 3.0, 1e-5));
    for k in 0..3 {
        assert!(close(m.inertia_per_kg_mm2[k][k], a * a / 5.0, 1e-4));
        assert!(m.center_of_mass_mm[k].abs() < 1e-4);
    }
    // A convex body is its own hull: the collider's points are the six corners.
    assert_eq!(m.pieces_mm.len(), 1);
    assert_eq!(m.pieces_mm[0].len(), 6);
}

#[test]
fn stl_binary_stl_ascii_and_obj_give_the_same_collider() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    // An irregular convex body: the octahedron with one corner pulled out, and a box corner.
    let mut tris = octahedron(17.25);
    for t in &mut tris {
        for v in t.iter_mut() {
            if v[0] > 17.0 {
                v[0] = 23.125;
                v[1] = 0.375;
            }
        }
    }
    let files: [(&str, Vec<u8>); 3] = [
        ("body.stl", binary_stl(&tris)),
        ("body_ascii.stl", ascii_stl(&tris).into_bytes()),
        ("body.obj", obj(&tris).into_bytes()),
    ];
    let loaded: Vec<_> = files
        .iter()
        .map(|(name, bytes)| {
            let p = dir.path().join(name);
            std::fs::write(&p, bytes).unwrap_or_else(|e| panic!("{e}"));
            load_object_mesh(&p, 2.0, false).unwrap_or_else(|e| panic!("{name}: {e}"))
        })
        .collect();
    let first = &loaded[0];
    assert_eq!(first.pieces_mm.len(), 1);
    for (m, (name, _)) in loaded.iter().zip(&files) {
        assert_eq!(m.vertices_mm, first.vertices_mm, "{name}");
        assert_eq!(m.triangles, first.triangles, "{name}");
        assert_eq!(m.pieces_mm, first.pieces_mm, "{name}: hull");
        assert_eq!(m.volume_mm3, first.volume_mm3, "{name}");
        assert_eq!(m.inertia_per_kg_mm2, first.inertia_per_kg_mm2, "{name}");
    }
    // mm_per_unit = 2 doubles every coordinate.
    assert!(first.vertices_mm.iter().any(|v| v[0] == 46.25));
}

/// The polygon `poly` ((x, z), counter-clockwise with x right and z up) extruded along y
/// from -`half_y` to `half_y`; `cap` triangulates it (indices into `poly`, counter-clockwise).
fn prism(poly: &[[f32; 2]], cap: &[[usize; 3]], half_y: f32) -> Vec<Tri> {
    let at = |i: usize, y: f32| [poly[i][0], y, poly[i][1]];
    let mut t = Vec::new();
    for c in cap {
        // Counter-clockwise in (x, z) faces -y.
        t.push([at(c[0], -half_y), at(c[1], -half_y), at(c[2], -half_y)]);
        t.push([at(c[0], half_y), at(c[2], half_y), at(c[1], half_y)]);
    }
    for i in 0..poly.len() {
        let j = (i + 1) % poly.len();
        let (a, b, c, d) = (at(i, -half_y), at(j, -half_y), at(j, half_y), at(i, half_y));
        t.push([a, c, b]);
        t.push([a, d, c]);
    }
    t
}

/// A U, 20 mm thick: a 60 x 20 mm bar with two 20 x 40 mm posts on its ends, 20 mm apart.
fn u_shape() -> Vec<Tri> {
    // The outline with a vertex at every corner of the five 20 mm blocks it is made of, so
    // that each cap triangle lies in one block.
    let poly = [
        [-30.0, 0.0],
        [-10.0, 0.0],
        [10.0, 0.0],
        [30.0, 0.0],
        [30.0, 20.0],
        [30.0, 60.0],
        [10.0, 60.0],
        [10.0, 20.0],
        [-10.0, 20.0],
        [-10.0, 60.0],
        [-30.0, 60.0],
        [-30.0, 20.0],
    ];
    let blocks = [
        [0, 1, 8, 11],
        [1, 2, 7, 8],
        [2, 3, 4, 7],
        [7, 4, 5, 6],
        [11, 8, 9, 10],
    ];
    let cap: Vec<[usize; 3]> = blocks
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    prism(&poly, &cap, 10.0)
}

#[test]
fn a_body_that_is_not_convex_weighs_as_the_mesh_and_its_pieces_follow_it() {
    use rapier3d::prelude::{SharedShape, Vector};
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let p = dir.path().join("u.stl");
    std::fs::write(&p, binary_stl(&u_shape())).unwrap_or_else(|e| panic!("{e}"));
    let hull = load_object_mesh(&p, 1.0, false).unwrap_or_else(|e| panic!("{e}"));
    let pieces = load_object_mesh(&p, 1.0, true).unwrap_or_else(|e| panic!("{e}"));
    // Area 60 x 20 + 2 x 20 x 40 = 2800 mm^2 times 20 mm; the centroid's height is
    // (1200 x 10 + 1600 x 40) / 2800 mm. The hull (a 60 x 60 x 20 block) is not what weighs.
    for m in [&hull, &pieces] {
        assert!(close(m.volume_mm3, 56_000.0, 1e-5), "{}", m.volume_mm3);
        assert!((m.center_of_mass_mm[2] - 76_000.0 / 2800.0).abs() < 1e-3);
        assert!(m.center_of_mass_mm[0].abs() < 1e-3 && m.center_of_mass_mm[1].abs() < 1e-3);
    }
    let shape = |pts: &[[f64; 3]]| {
        let v: Vec<Vector> = pts
            .iter()
            .map(|p| Vector::new(p[0] as f32, p[1] as f32, p[2] as f32))
            .collect();
        SharedShape::convex_hull(&v).unwrap_or_else(|| panic!("a degenerate piece"))
    };
    let gap = Vector::new(0.0, 0.0, 45.0);
    assert_eq!(hull.pieces_mm.len(), 1);
    assert!(shape(&hull.pieces_mm[0]).contains_local_point(gap));
    // The decomposition leaves the gap between the posts open and covers the U.
    assert!(
        pieces.pieces_mm.len() >= 2,
        "{} pieces",
        pieces.pieces_mm.len()
    );
    let shapes: Vec<SharedShape> = pieces.pieces_mm.iter().map(|p| shape(p)).collect();
    assert!(!shapes.iter().any(|s| s.contains_local_point(gap)));
    for inside in [[0.0, 0.0, 10.0], [-20.0, 0.0, 50.0], [20.0, 0.0, 50.0]] {
        let q = Vector::new(inside[0], inside[1], inside[2]);
        assert!(
            shapes.iter().any(|s| s.contains_local_point(q)),
            "{inside:?}"
        );
    }
}

#[test]
fn the_shipped_egg_is_its_profile_and_its_own_hull() {
    let path = root().join("objects/egg.stl");
    let m = load_object_mesh(&path, 1.0, false).unwrap_or_else(|e| panic!("{e}"));
    // The revolved profile r(t) = B sin t (1 + E cos t), z = -A cos t, integrated here by
    // the midpoint rule: V = int pi r^2 dz.
    let (a, b, e) = (30.0f64, 23.5f64, 0.12f64);
    let n = 20_000;
    let volume: f64 = (0..n)
        .map(|i| {
            let t = std::f64::consts::PI * (i as f64 + 0.5) / n as f64;
            let r = b * t.sin() * (1.0 + e * t.cos());
            std::f64::consts::PI * r * r * a * t.sin() * std::f64::consts::PI / n as f64
        })
        .sum();
    // The 36-gon inscribed in each ring holds sin(10 deg) / (10 deg) = 0.9949 of its circle.
    let ratio = m.volume_mm3 / volume;
    assert!(
        (0.990..=0.9965).contains(&ratio),
        "{} / {volume}",
        m.volume_mm3
    );
    // On its axis, and its centre of mass toward the blunt end (-z).
    assert!(m.center_of_mass_mm[0].abs() < 1e-3 && m.center_of_mass_mm[1].abs() < 1e-3);
    assert!(m.center_of_mass_mm[2] < -1.0, "{:?}", m.center_of_mass_mm);
    // Convex: the hull encloses what the mesh does, but for the few vertices parry's hull
    // leaves out as coplanar with their neighbours within its tolerance (0.14 % of the
    // volume, measured).
    assert_eq!(m.pieces_mm.len(), 1);
    let hull: Vec<rapier3d::prelude::Vector> = m.pieces_mm[0]
        .iter()
        .map(|p| rapier3d::prelude::Vector::new(p[0] as f32, p[1] as f32, p[2] as f32))
        .collect();
    let hull_volume = rapier3d::prelude::SharedShape::convex_hull(&hull)
        .map(|s| f64::from(s.mass_properties(1.0).mass()))
        .unwrap_or(0.0);
    assert!(
        close(hull_volume, m.volume_mm3, 3e-3),
        "{hull_volume} / {}",
        m.volume_mm3
    );
}

// ---- bad input: exit status 2 naming the file -------------------------------------------

/// `scenarios/egg.toml` with its mesh path replaced, written into `dir`.
fn scenario_with_mesh(dir: &Path, mesh_path: &str) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenarios/egg.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .replace("\"../objects/egg.stl\"", &format!("{mesh_path:?}"));
    assert!(text.contains(mesh_path));
    let p = dir.join("scenario.toml");
    std::fs::write(&p, text).unwrap_or_else(|e| panic!("{e}"));
    p
}

fn assert_bad_mesh(file: &str, bytes: Option<&[u8]>, says: &str) {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    if let Some(b) = bytes {
        std::fs::write(dir.path().join(file), b).unwrap_or_else(|e| panic!("{e}"));
    }
    let scenario = scenario_with_mesh(dir.path(), file);
    let s = scenario.to_string_lossy().into_owned();
    for args in [vec!["check", &s], vec!["run", &s]] {
        let out = sdh2(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out));
        assert!(
            err.contains(&dir.path().join(file).display().to_string()),
            "{args:?} does not name the mesh: {}",
            text(&out)
        );
        assert!(err.contains(says), "{args:?}: {}", text(&out));
        assert!(!err.contains("panicked"), "{}", text(&out));
    }
}

#[test]
fn a_missing_mesh_file_exits_2_naming_it() {
    assert_bad_mesh("nowhere.stl", None, "cannot read the mesh file");
}

#[test]
fn an_unreadable_mesh_file_exits_2_naming_it() {
    assert_bad_mesh(
        "garbage.stl",
        Some(b"not a mesh at all"),
        "is not an STL file",
    );
    assert_bad_mesh(
        "bad.obj",
        Some(b"v 0 0 0\nv 1 0 0\nf 1 2 7\n"),
        "not a readable OBJ file",
    );
    assert_bad_mesh("body.ply", Some(b"ply\n"), "unknown mesh format");
}

#[test]
fn an_empty_mesh_exits_2_naming_it() {
    assert_bad_mesh(
        "empty.stl",
        Some(b"solid e\nendsolid e\n"),
        "holds no triangles",
    );
    assert_bad_mesh("empty.obj", Some(b"# nothing\n"), "holds no triangles");
    assert_bad_mesh(
        "zero.stl",
        Some(binary_stl(&[]).as_slice()),
        "holds no triangles",
    );
}

#[test]
fn an_open_mesh_exits_2_naming_it() {
    let mut tris = box_triangles([-20.0; 3], [20.0; 3]);
    tris.truncate(10); // one face missing
    assert_bad_mesh(
        "open.stl",
        Some(binary_stl(&tris).as_slice()),
        "not a closed surface",
    );
    let mut flipped = box_triangles([-20.0; 3], [20.0; 3]);
    flipped[0].swap(1, 2); // one triangle wound against its neighbours
    assert_bad_mesh(
        "flipped.stl",
        Some(binary_stl(&flipped).as_slice()),
        "not a closed surface",
    );
}

#[test]
fn a_mesh_path_is_relative_to_the_scenario_file_or_absolute() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let sub = dir.path().join("objects");
    std::fs::create_dir(&sub).unwrap_or_else(|e| panic!("{e}"));
    std::fs::copy(root().join("objects/egg.stl"), sub.join("egg.stl"))
        .unwrap_or_else(|e| panic!("{e}"));
    let relative = Scenario::load(&scenario_with_mesh(dir.path(), "objects/egg.stl"))
        .unwrap_or_else(|e| panic!("{e}"));
    let abs = sub.join("egg.stl").display().to_string();
    let absolute =
        Scenario::load(&scenario_with_mesh(dir.path(), &abs)).unwrap_or_else(|e| panic!("{e}"));
    for s in [&relative, &absolute] {
        match &s.world.object.shape {
            ObjectShape::Mesh { path, loaded, .. } => {
                assert_eq!(path, &sub.join("egg.stl"));
                assert_eq!(loaded.get().map(|m| m.triangles.len()), Some(4248));
            }
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn the_egg_scenario_meets_its_expectation() {
    let out = sdh2(&["run", &root().join("scenarios/egg.toml").to_string_lossy()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
}
