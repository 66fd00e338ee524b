//! Triangle-mesh files: binary and ASCII STL (our own reader) and OBJ (tobj), welded into one
//! indexed mesh, and the closed-surface check that a volume needs.
//!
//! The hand model's meshes (`model`), a user's object (`sim`, `shape.kind = "mesh"`) and the
//! generated fingertip asset (`sim::shapes::geometry`, written) go through here; nothing else
//! in the crate reads or writes a mesh file.

mod stl;

pub use stl::{StlError, parse_stl, read_stl, write_binary_stl};

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A triangle mesh with shared vertices, in the file's units.
#[derive(Debug, Clone, PartialEq)]
pub struct IndexedMesh {
    /// Distinct vertices (bit-identical corners of the file are one vertex).
    pub vertices: Vec<[f32; 3]>,
    /// Triangles as indices into `vertices`, in the file's winding; triangles whose corners
    /// weld into fewer than three vertices are dropped (they bound no area).
    pub triangles: Vec<[u32; 3]>,
}

/// The file formats a mesh can be read from, by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// `.stl`, binary or ASCII.
    Stl,
    /// `.obj` (Wavefront; faces are triangulated as fans, materials ignored).
    Obj,
}

impl MeshFormat {
    /// The format of `path`, from its extension (case-insensitive).
    pub fn of(path: &Path) -> Option<MeshFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Some(MeshFormat::Stl),
            "obj" => Some(MeshFormat::Obj),
            _ => None,
        }
    }
}

/// Why a mesh file cannot be used.
#[derive(Debug, Error)]
pub enum MeshFileError {
    /// The file cannot be read.
    #[error("cannot read the mesh file {path}: {source}", path = path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Neither `.stl` nor `.obj`.
    #[error("{path}: unknown mesh format (the file name must end in .stl or .obj)", path = path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// A malformed STL file.
    #[error(transparent)]
    Stl(#[from] StlError),
    /// A malformed OBJ file.
    #[error("{path} is not a readable OBJ file: {problem}", path = path.display())]
    Obj {
        /// The file.
        path: PathBuf,
        /// What tobj reported.
        problem: String,
    },
    /// A non-finite OBJ vertex coordinate.
    #[error("{path}: vertex {vertex} has a non-finite coordinate", path = path.display())]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// 0-based vertex index.
        vertex: usize,
    },
    /// No triangle with three distinct corners.
    #[error("{path} holds no triangles", path = path.display())]
    Empty {
        /// The file.
        path: PathBuf,
    },
}

/// Read the mesh at `path` (format from the extension).
pub fn read_mesh(path: &Path) -> Result<IndexedMesh, MeshFileError> {
    let bytes = std::fs::read(path).map_err(|source| MeshFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_mesh(&bytes, path)
}

/// Parse mesh bytes; `path` gives the format (its extension) and names the file in errors.
pub fn parse_mesh(bytes: &[u8], path: &Path) -> Result<IndexedMesh, MeshFileError> {
    let mesh = match MeshFormat::of(path) {
        Some(MeshFormat::Stl) => weld(&parse_stl(bytes, path)?),
        Some(MeshFormat::Obj) => parse_obj(bytes, path)?,
        None => {
            return Err(MeshFileError::UnknownFormat {
                path: path.to_path_buf(),
            });
        }
    };
    if mesh.triangles.is_empty() {
        return Err(MeshFileError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(mesh)
}

/// Merge bit-identical corners into shared vertices (first occurrence order) and drop
/// triangles left with a repeated vertex.
pub fn weld(triangles: &[[[f32; 3]; 3]]) -> IndexedMesh {
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    let mut vertices = Vec::new();
    let mut out = Vec::with_capacity(triangles.len());
    for t in triangles {
        let ids = t.map(|v| {
            // -0.0 and 0.0 are the same point.
            let key = v.map(|c| (c + 0.0).to_bits());
            *index.entry(key).or_insert_with(|| {
                vertices.push(v);
                (vertices.len() - 1) as u32
            })
        });
        if ids[0] != ids[1] && ids[1] != ids[2] && ids[0] != ids[2] {
            out.push(ids);
        }
    }
    IndexedMesh {
        vertices,
        triangles: out,
    }
}

fn parse_obj(bytes: &[u8], path: &Path) -> Result<IndexedMesh, MeshFileError> {
    let options = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..tobj::LoadOptions::default()
    };
    let mut reader = std::io::BufReader::new(bytes);
    // Materials do not matter to a collider: any `mtllib` is not opened.
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| MeshFileError::Obj {
        path: path.to_path_buf(),
        problem: e.to_string(),
    })?;
    // Every model indexes its own positions; weld them all into one mesh by value, as STL.
    let mut soup = Vec::new();
    let mut seen = 0;
    for m in &models {
        let p = &m.mesh.positions;
        if let Some(i) = p.iter().position(|c| !c.is_finite()) {
            return Err(MeshFileError::NonFinite {
                path: path.to_path_buf(),
                vertex: seen + i / 3,
            });
        }
        seen += p.len() / 3;
        let corner = |i: u32| -> Option<[f32; 3]> {
            let i = 3 * i as usize;
            Some([*p.get(i)?, *p.get(i + 1)?, *p.get(i + 2)?])
        };
        for t in m.mesh.indices.chunks_exact(3) {
            let (Some(a), Some(b), Some(c)) = (corner(t[0]), corner(t[1]), corner(t[2])) else {
                return Err(MeshFileError::Obj {
                    path: path.to_path_buf(),
                    problem: "a face refers to a vertex that does not exist".to_owned(),
                });
            };
            soup.push([a, b, c]);
        }
    }
    Ok(weld(&soup))
}

/// Directed edges of `mesh` that are not matched by exactly one opposite edge of another
/// triangle (0 for a closed, consistently oriented surface: every edge is shared by exactly
/// two triangles that run it in opposite directions).
pub fn unmatched_edges(mesh: &IndexedMesh) -> usize {
    let mut count: HashMap<(u32, u32), i64> = HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            *count.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    count
        .iter()
        .map(|(&(a, b), &n)| {
            let back = count.get(&(b, a)).copied().unwrap_or(0);
            usize::from(n != 1 || back != 1)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit tetrahedron, outward winding.
    fn tetra() -> Vec<[[f32; 3]; 3]> {
        let (o, x, y, z) = ([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
        vec![[o, y, x], [o, x, z], [o, z, y], [x, y, z]]
    }

    #[test]
    fn welding_shares_corners_and_a_closed_surface_has_no_unmatched_edge() {
        let m = weld(&tetra());
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.triangles.len(), 4);
        assert_eq!(unmatched_edges(&m), 0);
    }

    #[test]
    fn a_missing_or_flipped_face_leaves_edges_unmatched() {
        let mut open = tetra();
        open.pop();
        assert_eq!(unmatched_edges(&weld(&open)), 3);
        let mut flipped = tetra();
        flipped[3].swap(0, 1);
        assert!(unmatched_edges(&weld(&flipped)) > 0);
    }

    #[test]
    fn degenerate_triangles_are_dropped() {
        let a = [1.0, 2.0, 3.0];
        let m = weld(&[[a, a, [0.0; 3]]]);
        assert!(m.triangles.is_empty());
    }

    #[test]
    fn obj_faces_are_triangulated_and_welded() {
        let text = "# a square pyramid\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n\
                    f 1 4 3 2\nf 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n";
        let m = parse_mesh(text.as_bytes(), Path::new("p.OBJ")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m.vertices.len(), 5);
        assert_eq!(m.triangles.len(), 6);
        assert_eq!(unmatched_edges(&m), 0);
    }

    #[test]
    fn bad_files_are_errors_naming_the_file() {
        let msg = |r: Result<IndexedMesh, MeshFileError>| r.err().map(|e| e.to_string());
        let m = msg(parse_mesh(b"v 0 0 0\nf 1 2 3\n", Path::new("a.obj")));
        assert!(m.as_deref().is_some_and(|m| m.contains("a.obj")), "{m:?}");
        let m = msg(parse_mesh(b"solid x\nendsolid x\n", Path::new("e.stl")));
        assert_eq!(m.as_deref(), Some("e.stl holds no triangles"));
        let m = msg(parse_mesh(b"v 0 0 0\n", Path::new("b.ply")));
        assert!(m.as_deref().is_some_and(|m| m.contains("b.ply")), "{m:?}");
        let m = msg(parse_mesh(
            b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            Path::new("n.obj"),
        ));
        assert!(
            m.as_deref().is_some_and(|m| m.contains("non-finite")),
            "{m:?}"
        );
    }
}
