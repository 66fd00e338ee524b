//! The manipulated object's options: its shape (primitives, the faceted bodies, a user's mesh)
//! and its mass, friction and initial pose.

use super::validate::{SimConfigError, check_positive, check_range};
use crate::sim::shapes::mesh_object::{LoadedMesh, MeshObjectError, load_object_mesh};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Shape of the manipulated object, in its own frame (see [`ObjectSpec`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectShape {
    /// A circular cylinder with its axis along the object's local y (with zero orientation:
    /// across the pads, perpendicular to the fingers' plane).
    Cylinder {
        /// Radius, mm.
        radius_mm: f64,
        /// Length along the axis, mm.
        length_mm: f64,
    },
    /// An ellipsoid with semi-axes along local x, y, z, exact in the physics (a closed-form
    /// support map; until December 2026 a convex hull with a `facet_deg` key, which is now
    /// refused as unknown).
    Ellipsoid {
        /// Semi-axes (x, y, z), mm.
        semi_axes_mm: [f64; 3],
    },
    /// The two-curvature body: a prism along local y whose cross-section in the fingers'
    /// plane is the convex hull of two circles (radius `radius_a_mm` at the object origin,
    /// `radius_b_mm` at `center_distance_mm` along local +z). Its sides have two different
    /// curvatures joined by flat tangent strips, so rolling it along the pads changes the
    /// contact curvature as in the paper's third object. Chosen because it is convex (rapier
    /// handles it as one hull) and every dimension has a plain meaning.
    TwoCurvature {
        /// Radius of the circle at the origin, mm.
        radius_a_mm: f64,
        /// Radius of the other circle, mm.
        radius_b_mm: f64,
        /// Distance between the two circle centres along local z, mm.
        center_distance_mm: f64,
        /// Length along local y, mm.
        length_mm: f64,
        /// Angular spacing of the hull's vertices around each circle, deg.
        facet_deg: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius, mm.
        radius_mm: f64,
    },
    /// A box with its edges along the local axes.
    Box {
        /// Edge lengths (x, y, z), mm.
        size_mm: [f64; 3],
    },
    /// A closed triangle mesh from a file (`sim::shapes::mesh_object`): binary or ASCII STL, or OBJ.
    /// Its coordinates times `mm_per_unit` are the object frame; the collider is its convex
    /// hull, or a convex decomposition (VHACD) with `decompose = true`; mass and inertia are
    /// the mesh's, scaled to `mass_kg`.
    Mesh {
        /// The file, relative to the scenario file (resolved when the scenario is loaded) or
        /// absolute.
        path: PathBuf,
        /// Millimetres per unit of the file's coordinates (1 for a file in mm, 1000 in m).
        mm_per_unit: f64,
        /// Collide with a convex decomposition instead of the convex hull (for a body that
        /// is not convex). Off when absent.
        #[serde(default)]
        decompose: bool,
        /// The prepared mesh, once loaded (not part of the file).
        #[serde(skip)]
        loaded: LoadedMesh,
    },
}

impl ObjectShape {
    /// A `mesh` shape for the file at `path` (load it with [`ObjectShape::load_mesh`]).
    pub fn mesh(path: impl Into<PathBuf>, mm_per_unit: f64, decompose: bool) -> ObjectShape {
        ObjectShape::Mesh {
            path: path.into(),
            mm_per_unit,
            decompose,
            loaded: LoadedMesh::default(),
        }
    }

    /// For a `mesh` shape: resolve a relative `path` against `base_dir` (a scenario file's
    /// folder) and read and prepare the mesh, unless that was done. Other shapes: nothing.
    pub fn load_mesh(&mut self, base_dir: &Path) -> Result<(), MeshObjectError> {
        if let ObjectShape::Mesh {
            path,
            mm_per_unit,
            decompose,
            loaded,
        } = self
            && loaded.0.is_none()
        {
            if path.is_relative() {
                *path = base_dir.join(&*path);
            }
            loaded.0 = Some(load_object_mesh(path, *mm_per_unit, *decompose)?);
        }
        Ok(())
    }

    fn validate(&self) -> Result<(), SimConfigError> {
        const MAX_MM: f64 = 500.0;
        let facet = |deg: f64| {
            check_range(
                "object.shape.facet_deg",
                deg,
                0.5,
                30.0,
                "must be within 0.5..30 deg",
            )
        };
        match *self {
            ObjectShape::Cylinder {
                radius_mm,
                length_mm,
            } => {
                check_positive("object.shape.radius_mm", radius_mm, MAX_MM)?;
                check_positive("object.shape.length_mm", length_mm, MAX_MM)
            }
            ObjectShape::Ellipsoid { semi_axes_mm } => {
                for (i, a) in semi_axes_mm.iter().enumerate() {
                    check_positive(&format!("object.shape.semi_axes_mm[{i}]"), *a, MAX_MM)?;
                }
                Ok(())
            }
            ObjectShape::TwoCurvature {
                radius_a_mm,
                radius_b_mm,
                center_distance_mm,
                length_mm,
                facet_deg,
            } => {
                check_positive("object.shape.radius_a_mm", radius_a_mm, MAX_MM)?;
                check_positive("object.shape.radius_b_mm", radius_b_mm, MAX_MM)?;
                check_positive("object.shape.length_mm", length_mm, MAX_MM)?;
                check_range(
                    "object.shape.center_distance_mm",
                    center_distance_mm,
                    0.0,
                    MAX_MM,
                    "must be finite and within 0..500 mm",
                )?;
                facet(facet_deg)
            }
            ObjectShape::Sphere { radius_mm } => {
                check_positive("object.shape.radius_mm", radius_mm, MAX_MM)
            }
            ObjectShape::Box { size_mm } => {
                for (i, a) in size_mm.iter().enumerate() {
                    check_positive(&format!("object.shape.size_mm[{i}]"), *a, MAX_MM)?;
                }
                Ok(())
            }
            ObjectShape::Mesh { mm_per_unit, .. } => check_range(
                "object.shape.mm_per_unit",
                mm_per_unit,
                1e-3,
                1e4,
                "must be finite and within 0.001..10000",
            ),
        }
    }
}

/// The manipulated object: shape, mass, friction and initial pose in the paper's world frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Shape and dimensions.
    pub shape: ObjectShape,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Coulomb friction coefficient of the pad/object pair (used on both sides).
    pub friction: f64,
    /// Initial position of the object frame's origin in the paper's world frame, mm.
    pub position_mm: [f64; 3],
    /// Initial orientation: roll, pitch, yaw about the world x0, y0, z0 axes (applied in that
    /// order, URDF convention), deg.
    pub orientation_rpy_deg: [f64; 3],
}

impl Default for ObjectSpec {
    fn default() -> Self {
        ObjectSpec {
            shape: ObjectShape::Cylinder {
                radius_mm: 15.0,
                length_mm: 60.0,
            },
            mass_kg: 0.05,
            friction: 0.7,
            position_mm: [33.0, 0.0, 112.0],
            orientation_rpy_deg: [0.0; 3],
        }
    }
}

impl ObjectSpec {
    /// Check every field.
    pub fn validate(&self) -> Result<(), SimConfigError> {
        self.shape.validate()?;
        check_positive("object.mass_kg", self.mass_kg, 20.0)?;
        check_range(
            "object.friction",
            self.friction,
            0.0,
            5.0,
            "must be finite and within 0..5",
        )?;
        for (i, p) in self.position_mm.iter().enumerate() {
            check_range(
                &format!("object.position_mm[{i}]"),
                *p,
                -1000.0,
                1000.0,
                "must be finite and within +-1000 mm",
            )?;
        }
        for (i, a) in self.orientation_rpy_deg.iter().enumerate() {
            check_range(
                &format!("object.orientation_rpy_deg[{i}]"),
                *a,
                -360.0,
                360.0,
                "must be finite and within +-360 deg",
            )?;
        }
        Ok(())
    }
}
