//! A user's triangle mesh as the object (`shape.kind = "mesh"`): read once per file content,
//! collided as its convex hull or as a convex decomposition (parry's VHACD), weighed as the
//! closed mesh it is.
//!
//! The mesh's coordinates times `mm_per_unit` are the object frame in mm, as the primitives'.
//! Mass properties come from the mesh itself (parry's tetrahedron sums over the closed
//! surface, unit density), scaled to the scenario's `mass_kg`: so a mesh must be closed and
//! consistently wound, whichever collider it gets; the collider only decides where it can be
//! touched.

use super::hulls;
use crate::mesh::{IndexedMesh, MeshFileError, parse_mesh, unmatched_edges};
use crate::sim::units::Units;
use rapier3d::parry::mass_properties::MassProperties;
use rapier3d::parry::math::Matrix;
use rapier3d::prelude::{Pose, SharedShape, Vector};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};
use thiserror::Error;

/// Why a mesh cannot be the object.
#[derive(Debug, Error)]
pub enum MeshObjectError {
    /// The file is missing, unreadable, malformed or empty.
    #[error(transparent)]
    File(#[from] MeshFileError),
    /// The surface has holes, or edges shared by more than two triangles, or triangles wound
    /// against their neighbours.
    #[error(
        "{path}: the mesh is not a closed surface ({edges} edges are not shared by exactly two triangles running them in opposite directions); its volume, mass and inertia need one",
        path = path.display()
    )]
    NotClosed {
        /// The file.
        path: PathBuf,
        /// Directed edges without exactly one opposite partner.
        edges: usize,
    },
    /// The closed surface encloses no volume (or is far too small or too big).
    #[error("{path}: the mesh encloses {volume_mm3} mm^3 (scaled by mm_per_unit), not a solid between 1 mm^3 and 1 m^3", path = path.display())]
    Volume {
        /// The file.
        path: PathBuf,
        /// Its volume, mm^3.
        volume_mm3: f64,
    },
    /// The convex hull or the decomposition has no volume.
    #[error("{path}: {what} of the mesh is degenerate", path = path.display())]
    Degenerate {
        /// The file.
        path: PathBuf,
        /// "the convex hull" or "the convex decomposition".
        what: &'static str,
    },
}

/// A mesh ready to be the object: its surface, collider pieces and mass properties, mm.
#[derive(Debug)]
pub struct ObjectMesh {
    /// The file it was read from.
    pub path: PathBuf,
    /// Vertices in the object frame, mm.
    pub vertices_mm: Vec<[f64; 3]>,
    /// Triangles (indices into `vertices_mm`), as wound in the file.
    pub triangles: Vec<[u32; 3]>,
    /// Enclosed volume, mm^3.
    pub volume_mm3: f64,
    /// Centre of the enclosed volume in the object frame, mm.
    pub center_of_mass_mm: [f64; 3],
    /// Inertia tensor about the centre of mass per kg of mass, object axes, kg*mm^2 / kg.
    pub inertia_per_kg_mm2: [[f64; 3]; 3],
    /// The collider's convex pieces, as the points whose hull each is, mm: one piece (the
    /// mesh's convex hull) or the pieces of the convex decomposition.
    pub pieces_mm: Vec<Vec<[f64; 3]>>,
}

impl ObjectMesh {
    /// Build from a welded mesh in file units; `path` names it in errors.
    pub fn from_mesh(
        mesh: &IndexedMesh,
        mm_per_unit: f64,
        decompose: bool,
        path: &Path,
    ) -> Result<ObjectMesh, MeshObjectError> {
        let edges = unmatched_edges(mesh);
        if edges > 0 {
            return Err(MeshObjectError::NotClosed {
                path: path.to_path_buf(),
                edges,
            });
        }
        let vertices_mm: Vec<[f64; 3]> = mesh
            .vertices
            .iter()
            .map(|v| v.map(|c| f64::from(c) * mm_per_unit))
            .collect();
        let points: Vec<Vector> = vertices_mm.iter().map(|&p| vec_mm(p)).collect();
        // Unit density: the mass is the volume (parry takes either winding, by its sign).
        let unit = MassProperties::from_trimesh(1.0, &points, &mesh.triangles);
        let volume_mm3 = f64::from(unit.mass());
        if !(1.0..=1e9).contains(&volume_mm3) {
            return Err(MeshObjectError::Volume {
                path: path.to_path_buf(),
                volume_mm3,
            });
        }
        let inertia = unit.reconstruct_inertia_matrix();
        let inertia_per_kg_mm2 = std::array::from_fn(|r| {
            std::array::from_fn(|c| f64::from(inertia.col(c)[r]) / volume_mm3)
        });
        let com = unit.local_com;
        let degenerate = |what| MeshObjectError::Degenerate {
            path: path.to_path_buf(),
            what,
        };
        let pieces: Vec<SharedShape> = if decompose {
            let compound = SharedShape::convex_decomposition(&points, &mesh.triangles);
            let parts: Vec<SharedShape> = compound
                .as_compound()
                .map(|c| c.shapes().iter().map(|(_, s)| s.clone()).collect())
                .unwrap_or_default();
            if parts.is_empty() || parts.iter().any(|s| s.as_convex_polyhedron().is_none()) {
                return Err(degenerate("the convex decomposition"));
            }
            parts
        } else {
            vec![SharedShape::convex_hull(&points).ok_or_else(|| degenerate("the convex hull"))?]
        };
        let pieces_mm = pieces
            .iter()
            .filter_map(|s| s.as_convex_polyhedron())
            .map(|c| {
                c.points()
                    .iter()
                    .map(|p| [p.x, p.y, p.z].map(f64::from))
                    .collect()
            })
            .collect();
        Ok(ObjectMesh {
            path: path.to_path_buf(),
            vertices_mm,
            triangles: mesh.triangles.clone(),
            volume_mm3,
            center_of_mass_mm: [com.x, com.y, com.z].map(f64::from),
            inertia_per_kg_mm2,
            pieces_mm,
        })
    }

    /// The collider in units `u`: the hull, or a compound of the decomposition's hulls.
    pub(crate) fn shape(&self, u: Units) -> Option<SharedShape> {
        let points =
            |pts: &Vec<[f64; 3]>| -> Vec<Vector> { pts.iter().map(|&p| u.point(p)).collect() };
        let hull = |pts: &Vec<[f64; 3]>| hulls::convex_hull(&points(pts));
        match &self.pieces_mm[..] {
            // One hull climbs its vertex graph for its support points and boxes.
            [one] => hulls::climbing_hull(&points(one)),
            many => {
                let parts: Option<Vec<(Pose, SharedShape)>> = many
                    .iter()
                    .map(|p| hull(p).map(|s| (Pose::IDENTITY, s)))
                    .collect();
                Some(SharedShape::compound(parts?))
            }
        }
    }

    /// The mesh's mass properties for a body of `mass_kg`, in units `u`.
    pub(crate) fn mass_properties(&self, mass_kg: f64, u: Units) -> MassProperties {
        let per_unit2 = u.inertia(1e-6); // kg*mm^2 -> kg*u^2
        let i = &self.inertia_per_kg_mm2;
        let m = |r: usize, c: usize| (i[r][c] * mass_kg) as f32 * per_unit2;
        let inertia = Matrix::from_cols(
            Vector::new(m(0, 0), m(1, 0), m(2, 0)),
            Vector::new(m(0, 1), m(1, 1), m(2, 1)),
            Vector::new(m(0, 2), m(1, 2), m(2, 2)),
        );
        MassProperties::with_inertia_matrix(
            u.point(self.center_of_mass_mm),
            mass_kg as f32,
            inertia,
        )
    }
}

fn vec_mm(p: [f64; 3]) -> Vector {
    Vector::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

/// Meshes kept; the cache is emptied when it would grow beyond this.
const CAPACITY: usize = 16;

type Key = (PathBuf, u64, bool);
type Cache = Mutex<HashMap<Key, (Vec<u8>, Arc<ObjectMesh>)>>;

fn cache() -> &'static Cache {
    static CACHE: OnceLock<Cache> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Read and prepare the mesh at `path`. Each campaign run loads its scenario again, and a
/// decomposition takes seconds, so a file whose bytes (and parameters) were seen before in
/// this process gives the same prepared mesh: the same result as preparing it again.
pub fn load_object_mesh(
    path: &Path,
    mm_per_unit: f64,
    decompose: bool,
) -> Result<Arc<ObjectMesh>, MeshObjectError> {
    let bytes = std::fs::read(path).map_err(|source| MeshFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let key = (path.to_path_buf(), mm_per_unit.to_bits(), decompose);
    let lock = || cache().lock().unwrap_or_else(|e| e.into_inner());
    if let Some((seen, mesh)) = lock().get(&key)
        && *seen == bytes
    {
        return Ok(Arc::clone(mesh));
    }
    let mesh = Arc::new(ObjectMesh::from_mesh(
        &parse_mesh(&bytes, path)?,
        mm_per_unit,
        decompose,
        path,
    )?);
    let mut map = lock();
    if map.len() >= CAPACITY {
        map.clear();
    }
    map.insert(key, (bytes, Arc::clone(&mesh)));
    Ok(mesh)
}

/// The prepared mesh of a `mesh` object shape, once loaded (see `ObjectShape::load_mesh`).
/// Not part of the scenario file; two shapes are equal when their file fields are.
#[derive(Clone, Default)]
pub struct LoadedMesh(pub(crate) Option<Arc<ObjectMesh>>);

impl LoadedMesh {
    /// The prepared mesh, if loaded.
    pub fn get(&self) -> Option<&ObjectMesh> {
        self.0.as_deref()
    }
}

impl PartialEq for LoadedMesh {
    fn eq(&self, _: &LoadedMesh) -> bool {
        true
    }
}

impl std::fmt::Debug for LoadedMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.0 {
            Some(m) => write!(f, "LoadedMesh({} triangles)", m.triangles.len()),
            None => f.write_str("LoadedMesh(not loaded)"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::weld;

    /// A 10 x 20 x 30 mm box from (0, 0, 0), outward wound.
    fn cuboid() -> IndexedMesh {
        let (a, b, c) = (10.0f32, 20.0f32, 30.0f32);
        let v = |i: usize| {
            [
                if i & 1 == 0 { 0.0 } else { a },
                if i & 2 == 0 { 0.0 } else { b },
                if i & 4 == 0 { 0.0 } else { c },
            ]
        };
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let tris: Vec<[[f32; 3]; 3]> = quads
            .iter()
            .flat_map(|q| [[v(q[0]), v(q[1]), v(q[2])], [v(q[0]), v(q[2]), v(q[3])]])
            .collect();
        weld(&tris)
    }

    #[test]
    fn the_body_gets_the_mass_centre_and_inertia_in_either_unit() {
        let m = ObjectMesh::from_mesh(&cuboid(), 1.0, false, Path::new("c.stl"))
            .unwrap_or_else(|e| panic!("{e}"));
        let kg = 0.2;
        // I_zz = m (a^2 + b^2) / 12 = 0.2 * 500 / 12 kg*mm^2.
        let want = [1300.0, 1000.0, 500.0].map(|s| kg * s / 12.0);
        for (u, mm_per_unit) in [(Units::MILLIMETRES, 1.0), (Units::METRES, 1000.0)] {
            let mp = m.mass_properties(kg, u);
            assert!((f64::from(mp.mass()) - kg).abs() < 1e-7);
            let com = u.mm(mp.local_com);
            for (g, w) in com.iter().zip([5.0, 10.0, 15.0]) {
                assert!((g - w).abs() < 1e-4, "{com:?}");
            }
            let mut got: Vec<f64> = [
                mp.principal_inertia().x,
                mp.principal_inertia().y,
                mp.principal_inertia().z,
            ]
            .iter()
            .map(|i| f64::from(*i) * mm_per_unit * mm_per_unit)
            .collect();
            got.sort_by(f64::total_cmp);
            let mut want = want.to_vec();
            want.sort_by(f64::total_cmp);
            for (g, w) in got.iter().zip(&want) {
                assert!((g - w).abs() < 1e-4 * w, "{got:?} against {want:?}");
            }
        }
    }

    /// The pads query the hull (a box: six face planes): the chord under a point 1 mm inside the top,
    /// and the distance from points outside.
    #[test]
    fn the_pads_query_the_hull() {
        use crate::sim::pads::query::ObjectQuery;
        use nalgebra::{Point3, Vector3};
        let m = ObjectMesh::from_mesh(&cuboid(), 1.0, false, Path::new("c.stl"))
            .unwrap_or_else(|e| panic!("{e}"));
        let shape = m
            .shape(Units::MILLIMETRES)
            .unwrap_or_else(|| panic!("hull"));
        let q = ObjectQuery::of(&shape, Units::MILLIMETRES);
        assert!(matches!(q, ObjectQuery::Planes(_)), "{q:?}");
        let down = -Vector3::z();
        let chord = q.indentation_mm(&Point3::new(5.0, 10.0, 29.0), &down);
        assert!(
            matches!(chord, Ok(d) if (d - 1.0).abs() < 1e-4),
            "{chord:?}"
        );
        for p in [[5.0, 10.0, 33.0], [-3.0, 10.0, 15.0]] {
            let d = q.indentation_mm(&Point3::from(p), &down);
            assert!(
                matches!(d, Err(d) if (d - 3.0).abs() < 1e-4),
                "{p:?}: {d:?}"
            );
        }
    }

    #[test]
    fn a_too_small_volume_is_refused() {
        let e = ObjectMesh::from_mesh(&cuboid(), 0.01, false, Path::new("c.stl")).err();
        assert!(matches!(e, Some(MeshObjectError::Volume { .. })), "{e:?}");
    }
}
