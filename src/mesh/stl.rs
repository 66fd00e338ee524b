//! The crate's STL reader (binary and ASCII: the hand model's meshes, users' object meshes) and
//! its binary STL writer (the generated fingertip asset).

use std::path::{Path, PathBuf};
use thiserror::Error;

/// Bytes of a binary STL header plus the triangle count.
const BINARY_HEADER_BYTES: usize = 84;
/// Bytes per triangle record in a binary STL.
const BINARY_TRIANGLE_BYTES: usize = 50;

/// Why an STL file could not be read.
#[derive(Debug, Error)]
pub enum StlError {
    /// The file could not be read.
    #[error("cannot read STL file {path}: {source}", path = path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Neither a complete binary STL nor an ASCII STL.
    #[error(
        "{path} is not an STL file: {len_bytes} bytes, neither a binary STL of its announced size nor ASCII starting with 'solid'",
        path = path.display()
    )]
    Format {
        /// The file.
        path: PathBuf,
        /// File size.
        len_bytes: usize,
    },
    /// An ASCII STL with a malformed vertex line or a facet without three vertices.
    #[error("{path} line {line}: {problem}", path = path.display())]
    Ascii {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong there.
        problem: &'static str,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("{path}: triangle {triangle} has a non-finite vertex coordinate", path = path.display())]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// 0-based triangle index.
        triangle: usize,
    },
}

/// Triangles of an STL file, in the file's units, as three corners each.
pub fn read_stl(path: &Path) -> Result<Vec<[[f32; 3]; 3]>, StlError> {
    let bytes = std::fs::read(path).map_err(|source| StlError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_stl(&bytes, path)
}

/// Parse STL bytes; `path` only names the source in errors.
pub fn parse_stl(bytes: &[u8], path: &Path) -> Result<Vec<[[f32; 3]; 3]>, StlError> {
    let triangles = match binary_triangle_count(bytes) {
        Some(n) => parse_binary(bytes, n),
        None if bytes.trim_ascii_start().starts_with(b"solid") => parse_ascii(bytes, path)?,
        None => {
            return Err(StlError::Format {
                path: path.to_path_buf(),
                len_bytes: bytes.len(),
            });
        }
    };
    if let Some(triangle) = triangles
        .iter()
        .position(|t| t.iter().flatten().any(|v| !v.is_finite()))
    {
        return Err(StlError::NonFinite {
            path: path.to_path_buf(),
            triangle,
        });
    }
    Ok(triangles)
}

/// Binary STL of `triangles`: `title` (cut to the 80-byte header), then per triangle the unit
/// normal of its corners as given and the corners divided by `units_per_file_unit` (1000 to
/// write mm as the metres a URDF expects), both as f32.
pub fn write_binary_stl(
    title: &str,
    triangles: &[[[f64; 3]; 3]],
    units_per_file_unit: f64,
) -> Vec<u8> {
    let mut out = Vec::with_capacity(BINARY_HEADER_BYTES + BINARY_TRIANGLE_BYTES * triangles.len());
    let mut header = [0u8; 80];
    let title = &title.as_bytes()[..title.len().min(header.len())];
    header[..title.len()].copy_from_slice(title);
    out.extend_from_slice(&header);
    out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for p in triangles {
        let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
        let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
        let c = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt().max(1e-300);
        for v in c {
            out.extend_from_slice(&((v / len) as f32).to_le_bytes());
        }
        for v in p {
            for x in v {
                out.extend_from_slice(&((x / units_per_file_unit) as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&0u16.to_le_bytes());
    }
    out
}

/// The triangle count when `bytes` is exactly a binary STL of that many triangles.
fn binary_triangle_count(bytes: &[u8]) -> Option<usize> {
    let count: [u8; 4] = bytes.get(80..BINARY_HEADER_BYTES)?.try_into().ok()?;
    let n = usize::try_from(u32::from_le_bytes(count)).ok()?;
    let expected = n
        .checked_mul(BINARY_TRIANGLE_BYTES)?
        .checked_add(BINARY_HEADER_BYTES)?;
    (expected == bytes.len()).then_some(n)
}

fn parse_binary(bytes: &[u8], n: usize) -> Vec<[[f32; 3]; 3]> {
    let f32_at = |at: usize| -> f32 {
        let mut b = [0u8; 4];
        b.copy_from_slice(&bytes[at..at + 4]);
        f32::from_le_bytes(b)
    };
    (0..n)
        .map(|t| {
            // Record: normal (12 bytes), three vertices (36 bytes), attribute count (2 bytes).
            let base = BINARY_HEADER_BYTES + t * BINARY_TRIANGLE_BYTES + 12;
            std::array::from_fn(|v| std::array::from_fn(|c| f32_at(base + 12 * v + 4 * c)))
        })
        .collect()
}

fn parse_ascii(bytes: &[u8], path: &Path) -> Result<Vec<[[f32; 3]; 3]>, StlError> {
    let text = String::from_utf8_lossy(bytes);
    let err = |line: usize, problem: &'static str| StlError::Ascii {
        path: path.to_path_buf(),
        line,
        problem,
    };
    let mut triangles = Vec::new();
    let mut corners: Vec<[f32; 3]> = Vec::with_capacity(3);
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("vertex") => {
                let mut v = [0f32; 3];
                for c in &mut v {
                    *c = words
                        .next()
                        .and_then(|w| w.parse().ok())
                        .ok_or_else(|| err(i + 1, "a vertex needs three numbers"))?;
                }
                if corners.len() == 3 {
                    return Err(err(i + 1, "a facet has more than three vertices"));
                }
                corners.push(v);
            }
            Some("endfacet") => {
                let [a, b, c] = corners[..] else {
                    return Err(err(i + 1, "a facet needs exactly three vertices"));
                };
                triangles.push([a, b, c]);
                corners.clear();
            }
            _ => {}
        }
    }
    Ok(triangles)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let tris: Vec<[[f64; 3]; 3]> = tris.iter().map(|t| t.map(|v| v.map(f64::from))).collect();
        write_binary_stl("", &tris, 1.0)
    }

    const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.5]];

    #[test]
    fn binary_round_trip() {
        let bytes = binary(&[TRI, TRI]);
        let tris = parse_stl(&bytes, Path::new("t.stl")).unwrap();
        assert_eq!(tris, vec![TRI, TRI]);
    }

    #[test]
    fn written_stl_reads_back_scaled_with_unit_normals() {
        let tri_mm = [[0.0, 0.0, 0.0], [1000.0, 0.0, 0.0], [0.0, 1000.0, 500.0]];
        let bytes = write_binary_stl("t", &[tri_mm], 1000.0);
        assert_eq!(bytes.len(), 84 + 50);
        assert_eq!(&bytes[..1], b"t");
        assert_eq!(parse_stl(&bytes, Path::new("t.stl")).unwrap(), vec![TRI]);
        let normal: Vec<f32> = (0..3)
            .map(|k| f32::from_le_bytes(bytes[84 + 4 * k..88 + 4 * k].try_into().unwrap()))
            .collect();
        let len: f32 = normal.iter().map(|c| c * c).sum::<f32>().sqrt();
        assert!((len - 1.0).abs() < 1e-6 && normal[2] > 0.0, "{normal:?}");
    }

    #[test]
    fn ascii_facets() {
        let text = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                    vertex 0 1 0.5\nendloop\nendfacet\nendsolid t\n";
        let tris = parse_stl(text.as_bytes(), Path::new("t.stl")).unwrap();
        assert_eq!(tris, vec![TRI]);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(matches!(
            parse_stl(b"garbage", Path::new("g.stl")),
            Err(StlError::Format { len_bytes: 7, .. })
        ));
        let text = "solid t\nfacet\nvertex 0 0\nendfacet\n";
        assert!(matches!(
            parse_stl(text.as_bytes(), Path::new("t.stl")),
            Err(StlError::Ascii { line: 3, .. })
        ));
        let mut bytes = binary(&[TRI]);
        bytes.truncate(100);
        assert!(parse_stl(&bytes, Path::new("t.stl")).is_err());
    }
}
