//! [`Recorder::log_setup`]: the static scene (the hand's URDF visuals and vendor meshes,
//! object geometry, gravity).

use super::draw::{flat_mesh, rotation_z_to};
use super::error::RecordError;
use super::paths;
use super::recorder::Recorder;
use super::scene::{ObjectVisual, SceneSetup};
use crate::model::{HandModel, Primitive, WORLD_FROM_PALM_MM, vendor_meshes};
use nalgebra::Isometry3;

/// Metres per millimetre.
pub(super) const M_PER_MM: f64 = 1e-3;
/// Millimetres per metre.
const MM_PER_M: f64 = 1000.0;
/// Length of the gravity arrow, m.
const GRAVITY_ARROW_M: f64 = 0.05;
/// Colour of visuals without a URDF material.
const DEFAULT_LINK_RGBA: [u8; 4] = [160, 160, 170, 255];
/// Colour of the vendor meshes (its `Schunk/LightGrey`).
const VENDOR_MESH_RGBA: [u8; 4] = [190, 190, 196, 255];
/// Smallest hull volume drawn (1 mm^3), m^3.
const MIN_HULL_VOLUME_M3: f64 = 1e-9;
/// Colour of the object.
const OBJECT_RGBA: [u8; 4] = [200, 150, 90, 200];

/// A pose as a rerun transform (translation in metres).
pub(super) fn transform(iso: &Isometry3<f64>) -> rerun::Transform3D {
    let t = iso.translation.vector;
    let q = iso.rotation.coords;
    rerun::Transform3D::from_translation_rotation(
        [t.x as f32, t.y as f32, t.z as f32],
        rerun::Quaternion::from_xyzw([q.x as f32, q.y as f32, q.z as f32, q.w as f32]),
    )
}

/// A pose in mm as a rerun transform (translation in metres).
pub(super) fn transform_mm(iso: &Isometry3<f64>) -> rerun::Transform3D {
    let mut m = *iso;
    m.translation.vector /= MM_PER_M;
    transform(&m)
}

fn color([r, g, b, a]: [u8; 4]) -> rerun::Color {
    rerun::Color::from_unmultiplied_rgba(r, g, b, a)
}

fn mm_to_m(v: [f64; 3]) -> [f32; 3] {
    v.map(|c| (c * M_PER_MM) as f32)
}

/// Triangles of the convex hull of `points_mm`, in metres; `None` when degenerate.
fn convex_hull_m(points_mm: &[[f64; 3]]) -> Option<Vec<[[f32; 3]; 3]>> {
    if points_mm.iter().flatten().any(|c| !c.is_finite()) {
        return None;
    }
    let points: Vec<parry3d::math::Vector3> = points_mm
        .iter()
        .map(|p| {
            let [x, y, z] = mm_to_m(*p);
            parry3d::math::Vector3::new(x, y, z)
        })
        .collect();
    let (vertices, triangles) = parry3d::transformation::try_convex_hull(&points).ok()?;
    let corner = |i: u32| vertices.get(i as usize).map(|v| [v.x, v.y, v.z]);
    let soup: Option<Vec<_>> = triangles
        .iter()
        .map(|t| Some([corner(t[0])?, corner(t[1])?, corner(t[2])?]))
        .collect();
    // A flat or collinear point set gives a hull without volume: refuse it.
    let volume_m3: f64 = soup
        .iter()
        .flatten()
        .map(|[a, b, c]| {
            let [a, b, c] = [a, b, c].map(|v| nalgebra::Vector3::from(v.map(f64::from)));
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum();
    soup.filter(|_| volume_m3.abs() > MIN_HULL_VOLUME_M3)
}

impl Recorder {
    /// Log the static scene once: the view coordinates, the hand's visuals from its URDF and
    /// the vendor's meshes, the object's geometry and gravity. Remembers the friction coefficient for the cones.
    pub fn log_setup(&mut self, setup: &SceneSetup) -> Result<(), RecordError> {
        self.log_static(paths::WORLD, &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        let hand = HandModel::load(&setup.urdf_path)?;
        self.log_static(
            paths::HAND,
            &rerun::Transform3D::from_translation(
                WORLD_FROM_PALM_MM.map(|c| (c / MM_PER_M) as f32),
            ),
        )?;
        self.log_hand_visuals(&hand)?;
        self.log_vendor_meshes(&hand)?;
        self.hand = Some(hand);
        self.friction_coefficient = if setup.friction_coefficient.is_finite() {
            setup.friction_coefficient.abs()
        } else {
            0.0
        };
        if let Some(object) = &setup.object {
            self.log_object_visual(object)?;
        }
        let g = setup.gravity_m_s2;
        let g_norm = g.iter().map(|c| c * c).sum::<f64>().sqrt();
        if g_norm.is_finite() && g_norm > 1e-9 {
            self.up = g.map(|c| -c / g_norm);
            let arrow = g.map(|c| (c / g_norm * GRAVITY_ARROW_M) as f32);
            self.log_static(
                paths::GRAVITY,
                &rerun::Arrows3D::from_vectors([arrow])
                    .with_origins([[0.0f32, 0.0, 0.0]])
                    .with_labels(["gravity"])
                    .with_colors([color([120, 120, 255, 255])]),
            )?;
        }
        Ok(())
    }

    fn log_hand_visuals(&self, hand: &HandModel) -> Result<(), RecordError> {
        let m = |mm: f64| (mm / MM_PER_M) as f32;
        for link in &hand.links {
            for (k, v) in link.visuals.iter().enumerate() {
                let entity = paths::link_visual(&link.name, k);
                self.log_static(&entity, &transform_mm(&v.shape.link_from_shape_mm))?;
                let c = color(v.rgba.unwrap_or(DEFAULT_LINK_RGBA));
                match &v.shape.primitive {
                    Primitive::Box { half_extents_mm } => self.log_static(
                        &entity,
                        &rerun::Boxes3D::from_half_sizes([half_extents_mm.map(m)])
                            .with_colors([c])
                            .with_fill_mode(rerun::FillMode::Solid),
                    )?,
                    Primitive::Cylinder {
                        radius_mm,
                        length_mm,
                    } => self.log_static(
                        &entity,
                        &rerun::Cylinders3D::from_lengths_and_radii(
                            [m(*length_mm)],
                            [m(*radius_mm)],
                        )
                        .with_colors([c])
                        .with_fill_mode(rerun::FillMode::Solid),
                    )?,
                    Primitive::Sphere { radius_mm } => self.log_static(
                        &entity,
                        &rerun::Ellipsoids3D::from_radii([m(*radius_mm)])
                            .with_colors([c])
                            .with_fill_mode(rerun::FillMode::Solid),
                    )?,
                    Primitive::ConvexMesh { vertices_mm, .. } => {
                        let triangles: Vec<[[f32; 3]; 3]> = vertices_mm
                            .chunks_exact(3)
                            .map(|t| [t[0].map(m), t[1].map(m), t[2].map(m)])
                            .collect();
                        self.log_mesh(&entity, &triangles, c)?
                    }
                }
            }
        }
        Ok(())
    }

    /// The vendor's meshes on the links that have one (see `model::vendor`).
    fn log_vendor_meshes(&self, hand: &HandModel) -> Result<(), RecordError> {
        for mesh in vendor_meshes(hand)? {
            let entity = paths::link_mesh(&hand.links[mesh.link].name);
            self.log_static(&entity, &transform_mm(&mesh.link_from_mesh_mm))?;
            self.log_mesh(&entity, &mesh.triangles_m, color(VENDOR_MESH_RGBA))?;
        }
        Ok(())
    }

    fn log_mesh(
        &self,
        entity: &str,
        triangles_m: &[[[f32; 3]; 3]],
        c: rerun::Color,
    ) -> Result<(), RecordError> {
        let (positions, normals) = flat_mesh(triangles_m);
        self.log_static(
            entity,
            &rerun::Mesh3D::new(positions)
                .with_vertex_normals(normals)
                .with_albedo_factor(c.0),
        )
    }

    fn log_object_visual(&self, object: &ObjectVisual) -> Result<(), RecordError> {
        let c = color(OBJECT_RGBA);
        match object {
            ObjectVisual::Cylinder {
                radius_mm,
                length_mm,
                axis,
            } => {
                let rotation = rerun::Quaternion::from_xyzw(rotation_z_to(*axis));
                self.log_static(
                    paths::OBJECT_SHAPE,
                    &rerun::Transform3D::from_rotation(rotation),
                )?;
                self.log_static(
                    paths::OBJECT_SHAPE,
                    &rerun::Cylinders3D::from_lengths_and_radii(
                        [(length_mm * M_PER_MM) as f32],
                        [(radius_mm * M_PER_MM) as f32],
                    )
                    .with_colors([c])
                    .with_fill_mode(rerun::FillMode::Solid),
                )
            }
            ObjectVisual::Ellipsoid { semi_axes_mm } => self.log_static(
                paths::OBJECT_SHAPE,
                &rerun::Ellipsoids3D::from_half_sizes([mm_to_m(*semi_axes_mm)])
                    .with_colors([c])
                    .with_fill_mode(rerun::FillMode::Solid),
            ),
            ObjectVisual::Sphere { radius_mm } => self.log_static(
                paths::OBJECT_SHAPE,
                &rerun::Ellipsoids3D::from_radii([(radius_mm * M_PER_MM) as f32])
                    .with_colors([c])
                    .with_fill_mode(rerun::FillMode::Solid),
            ),
            ObjectVisual::Box { half_sizes_mm } => self.log_static(
                paths::OBJECT_SHAPE,
                &rerun::Boxes3D::from_half_sizes([mm_to_m(*half_sizes_mm)])
                    .with_colors([c])
                    .with_fill_mode(rerun::FillMode::Solid),
            ),
            ObjectVisual::ConvexHull { points_mm } => {
                let soup = convex_hull_m(points_mm).ok_or(RecordError::ObjectHull {
                    points: points_mm.len(),
                })?;
                self.log_mesh(paths::OBJECT_SHAPE, &soup, c)
            }
            ObjectVisual::Mesh {
                vertices_mm,
                triangles,
            } => {
                let mut soup = Vec::with_capacity(triangles.len());
                for (t, tri) in triangles.iter().enumerate() {
                    let corner = |i: u32| {
                        vertices_mm.get(i as usize).map(|v| mm_to_m(*v)).ok_or(
                            RecordError::ObjectMeshIndex {
                                triangle: t,
                                index: i,
                                vertices: vertices_mm.len(),
                            },
                        )
                    };
                    soup.push([corner(tri[0])?, corner(tri[1])?, corner(tri[2])?]);
                }
                self.log_mesh(paths::OBJECT_SHAPE, &soup, c)
            }
        }
    }
}
