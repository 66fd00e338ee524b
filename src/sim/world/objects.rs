//! The manipulated object in rapier: its shape (exact primitives, an exact ellipsoid, a
//! climbing hull for the two-curvature body, or a user's mesh's hull or convex pieces) and
//! body.

use super::scene::rpy_deg;
use crate::sim::config::{ObjectShape, SimConfig};
use crate::sim::error::BuildError;
use crate::sim::shapes::ellipsoid::Ellipsoid;
use crate::sim::shapes::geometry::two_curvature_points_mm;
use crate::sim::shapes::hulls;
use crate::sim::units::Units;
use nalgebra::{Isometry3, Translation3};
use rapier3d::prelude::*;

/// The rapier shape of the object, in the object frame, in units `u`.
pub(crate) fn object_shape(shape: &ObjectShape, u: Units) -> Option<SharedShape> {
    let m = |v: f64| u.length(v);
    match *shape {
        ObjectShape::Mesh { ref loaded, .. } => loaded.get()?.shape(u),
        ObjectShape::Cylinder {
            radius_mm,
            length_mm,
        } => Some(SharedShape::cylinder(m(0.5 * length_mm), m(radius_mm))),
        ObjectShape::Ellipsoid { semi_axes_mm, .. } => {
            Ellipsoid::new(u.point(semi_axes_mm)).map(SharedShape::new)
        }
        ObjectShape::TwoCurvature {
            radius_a_mm,
            radius_b_mm,
            center_distance_mm,
            length_mm,
            facet_deg,
        } => {
            let pts: Vec<Vector> = two_curvature_points_mm(
                radius_a_mm,
                radius_b_mm,
                center_distance_mm,
                length_mm,
                facet_deg,
            )
            .into_iter()
            .map(|p| u.point(p))
            .collect();
            hulls::climbing_hull(&pts)
        }
        ObjectShape::Sphere { radius_mm } => Some(SharedShape::ball(m(radius_mm))),
        ObjectShape::Box { size_mm } => Some(SharedShape::cuboid(
            m(0.5 * size_mm[0]),
            m(0.5 * size_mm[1]),
            m(0.5 * size_mm[2]),
        )),
    }
}

/// Insert the object: a kinematic fixture if a release force is set, else dynamic.
pub(crate) fn insert_object(
    pw: &mut PhysicsWorld,
    config: &SimConfig,
    u: Units,
    own: Group,
    others: Group,
) -> Result<RigidBodyHandle, BuildError> {
    let o = &config.object;
    let pose_mm = Isometry3::from_parts(
        Translation3::new(o.position_mm[0], o.position_mm[1], o.position_mm[2]),
        rpy_deg(o.orientation_rpy_deg),
    );
    let builder = if config.physics.object_release_force_n > 0.0 {
        RigidBodyBuilder::kinematic_position_based()
    } else {
        RigidBodyBuilder::dynamic()
    };
    let body = pw.bodies.insert(
        builder
            .pose(u.pose(&pose_mm))
            .can_sleep(false)
            // The compliant pads' step applies the object's weight (see `pads::StepInput`).
            .gravity_scale(0.0)
            .angular_damping(config.physics.object_angular_damping_per_s as f32),
    );
    let shape = object_shape(&o.shape, u)
        .ok_or_else(|| BuildError::DegenerateShape("object".to_owned()))?;
    let c = ColliderBuilder::new(shape);
    // A mesh weighs as the closed mesh, not as its collider (the hull of a body that is not
    // convex holds more volume, elsewhere).
    let c = match &o.shape {
        ObjectShape::Mesh { loaded, .. } => match loaded.get() {
            Some(m) => c.mass_properties(m.mass_properties(o.mass_kg, u)),
            None => c.mass(o.mass_kg as f32),
        },
        _ => c.mass(o.mass_kg as f32),
    };
    let c = c
        .friction(o.friction as f32)
        .collision_groups(InteractionGroups::new(
            own,
            others,
            InteractionTestMode::And,
        ));
    pw.colliders.insert_with_parent(c, body, &mut pw.bodies);
    Ok(body)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::fingertip_mesh;
    use rapier3d::parry::query::{
        ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher,
    };

    /// Signed distance of a link-frame point (mm) to the fingertip's sensing surface: the
    /// 16 mm flat at x = 15 up to z = 33.5, then the 60 mm arc centred at x = -45, z = 33.5.
    fn pad_front_sdf_mm(p: [f64; 3]) -> f64 {
        if p[2] <= 33.5 {
            p[0] - 15.0
        } else {
            (p[0] + 45.0).hypot(p[2] - 33.5) - 60.0
        }
    }

    /// The fingertip collision hull (the shipped mesh's vertices) in units `u`.
    fn fingertip_hull(u: Units) -> SharedShape {
        let pts: Vec<Vector> = fingertip_mesh()
            .vertices_mm
            .into_iter()
            .map(|p| u.point(p))
            .collect();
        SharedShape::convex_hull(&pts).unwrap()
    }

    /// The deepest contact rapier's narrow phase would report between the fingertip hull
    /// (at the identity) and `shape` at `pose_mm`, mm (negative = penetration).
    fn manifold_distance_mm(
        u: Units,
        pad: &SharedShape,
        shape: &SharedShape,
        pose_mm: &Isometry3<f64>,
    ) -> Option<f64> {
        let mut manifolds: Vec<ContactManifold<(), ()>> = Vec::new();
        DefaultQueryDispatcher
            .contact_manifolds(
                &u.pose(pose_mm),
                pad.as_ref(),
                shape.as_ref(),
                u.length(2.0),
                &mut manifolds,
                &mut None,
            )
            .ok()?;
        manifolds
            .iter()
            .flat_map(|m| m.points.iter().map(|p| u.length_mm(p.dist)))
            .reduce(f64::min)
    }

    /// The exact ellipsoid placed against the fingertip arc at a known gap (found by bisection
    /// on the analytic pad surface and dense points of the ellipsoid's surface facing it) gets
    /// its contact at that gap, in the length unit of its world. (With the former 3 deg hull
    /// in metres, parry got 66 of these 900 poses wrong, by up to 10 mm: penetrations
    /// reported as gaps.)
    #[test]
    fn ellipsoid_contacts_on_the_fingertip_arc_are_where_the_geometry_says() {
        let a = [24.0, 25.0, 30.0];
        let ellipsoid = ObjectShape::Ellipsoid { semi_axes_mm: a };
        // Surface points whose outward normal is within 12 deg of `dir` (object frame),
        // 0.3 deg apart: the support points A^2 d / |A d| of those directions.
        let facing = |dir: nalgebra::Vector3<f64>| {
            let dir = dir.normalize();
            let t1 = dir
                .cross(&nalgebra::Vector3::y())
                .try_normalize(1e-9)
                .unwrap_or_else(|| dir.cross(&nalgebra::Vector3::x()).normalize());
            let t2 = dir.cross(&t1);
            let mut pts = Vec::new();
            for i in -40..=40 {
                for j in -40..=40 {
                    let (p, q) = ((i as f64 * 0.3).to_radians(), (j as f64 * 0.3).to_radians());
                    let d = dir + t1 * p.tan() + t2 * q.tan();
                    let ad = nalgebra::Vector3::new(a[0] * d.x, a[1] * d.y, a[2] * d.z);
                    let n = ad.norm();
                    pts.push([a[0] * ad.x / n, a[1] * ad.y / n, a[2] * ad.z / n]);
                }
            }
            pts
        };
        let wrong = wrong_arc_contacts(facing, &ellipsoid);
        assert!(
            wrong.is_empty(),
            "{ellipsoid:?}: {} of 900 poses wrong: {:?}",
            wrong.len(),
            &wrong[..wrong.len().min(5)]
        );
    }

    /// A mesh object's hull (the shipped egg, in millimetres as every mesh world) gets its
    /// contacts on the fingertip arc at the gap the geometry says, as the exact ellipsoid.
    #[test]
    fn mesh_hull_contacts_on_the_fingertip_arc_are_where_the_geometry_says() {
        let mut egg = ObjectShape::mesh("objects/egg.stl", 1.0, false);
        egg.load_mesh(std::path::Path::new(env!("CARGO_MANIFEST_DIR")))
            .unwrap_or_else(|e| panic!("{e}"));
        let ObjectShape::Mesh { loaded, .. } = &egg else {
            panic!("not a mesh")
        };
        let mesh = loaded.get().unwrap_or_else(|| panic!("not loaded"));
        let v = |i: u32| nalgebra::Vector3::from(mesh.vertices_mm[i as usize]);
        // The facets facing `dir` (within 25 deg), sampled every fifth of their edges: the
        // pad's arc is within 0.002 mm of a facet's plane between two samples.
        let facing = |dir: nalgebra::Vector3<f64>| {
            let dir = dir.normalize();
            let mut pts = Vec::new();
            for t in &mesh.triangles {
                let (a, b, c) = (v(t[0]), v(t[1]), v(t[2]));
                let n = (b - a).cross(&(c - a)).normalize();
                if n.dot(&dir) < 25f64.to_radians().cos() {
                    continue;
                }
                for i in 0..=5 {
                    for j in 0..=5 - i {
                        let (s, r) = (i as f64 / 5.0, j as f64 / 5.0);
                        pts.push((a + (b - a) * s + (c - a) * r).into());
                    }
                }
            }
            pts
        };
        let wrong = wrong_arc_contacts(facing, &egg);
        assert!(
            wrong.is_empty(),
            "{} of 900 poses wrong: {:?}",
            wrong.len(),
            &wrong[..wrong.len().min(5)]
        );
    }

    /// Poses (arc step, rotation, gap) of `object` against the arc whose contact is not at
    /// the gap, in the world unit of `object`; `surface(dir)` gives the object's points that
    /// can touch the pad (object frame, mm), those whose outward normal is near `dir`.
    fn wrong_arc_contacts(
        surface: impl Fn(nalgebra::Vector3<f64>) -> Vec<[f64; 3]>,
        object: &ObjectShape,
    ) -> Vec<(i32, f64, f64, Option<f64>)> {
        let u = Units::MILLIMETRES;
        let pad = fingertip_hull(u);
        let shape = object_shape(object, u).unwrap();
        let mut wrong = Vec::new();
        for k in 0..60 {
            let th = (k as f64 * 0.5).to_radians();
            let (normal, foot) = if k == 0 {
                ([1.0, 0.0, 0.0], [15.0, 0.0, 25.5])
            } else {
                (
                    [th.cos(), 0.0, th.sin()],
                    [-45.0 + 60.0 * th.cos(), 0.0, 33.5 + 60.0 * th.sin()],
                )
            };
            for rot_deg in [0.0f64, 20.0, 45.0, 70.0, 90.0] {
                let rot = nalgebra::UnitQuaternion::from_axis_angle(
                    &nalgebra::Vector3::y_axis(),
                    rot_deg.to_radians(),
                );
                let at = |s: f64| {
                    Translation3::new(foot[0] + normal[0] * s, 0.0, foot[2] + normal[2] * s)
                };
                // The object's points that can touch: those facing the pad (-normal).
                let vertices = surface(rot.inverse() * -nalgebra::Vector3::from(normal));
                let gap_at = |s: f64| {
                    vertices
                        .iter()
                        .map(|v| {
                            pad_front_sdf_mm(
                                (at(s) * rot * nalgebra::Point3::from(*v)).coords.into(),
                            )
                        })
                        .fold(f64::MAX, f64::min)
                };
                for gap in [-0.5, -0.2, 0.3] {
                    let (mut lo, mut hi) = (0.0, 80.0);
                    for _ in 0..50 {
                        let mid = 0.5 * (lo + hi);
                        if gap_at(mid) < gap {
                            lo = mid
                        } else {
                            hi = mid
                        }
                    }
                    let pose = Isometry3::from_parts(at(0.5 * (lo + hi)), rot);
                    let got = manifold_distance_mm(u, &pad, &shape, &pose);
                    // The sampled truth is good to 0.0001 mm (0.3 deg apart on 30 mm).
                    if !got.is_some_and(|d| (d - gap).abs() < 0.01) {
                        wrong.push((k, rot_deg, gap, got));
                    }
                }
            }
        }
        wrong
    }

    /// The same for spheres (a sphere is a ball shape, which parry handles apart from hulls).
    #[test]
    fn spheres_touch_the_fingertip_arc_where_the_geometry_says() {
        let mut wrong = Vec::new();
        for r in [5.0, 20.0] {
            let sphere = ObjectShape::Sphere { radius_mm: r };
            let u = Units::MILLIMETRES;
            let pad = fingertip_hull(u);
            let ball = object_shape(&sphere, u).unwrap();
            for k in 0..40 {
                let th = (k as f64 * 0.75).to_radians();
                for gap in [-0.5, 0.5] {
                    let d = 60.0 + r + gap;
                    let pose =
                        Isometry3::translation(-45.0 + d * th.cos(), 0.0, 33.5 + d * th.sin());
                    let got = manifold_distance_mm(u, &pad, &ball, &pose);
                    if !got.is_some_and(|d| (d - gap).abs() < 0.1) {
                        wrong.push((r, k, gap, got));
                    }
                }
            }
        }
        assert!(
            wrong.is_empty(),
            "{} of 160 poses wrong: {:?}",
            wrong.len(),
            &wrong[..wrong.len().min(5)]
        );
    }
}
