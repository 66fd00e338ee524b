//! The manipulated object in rapier: its shape (exact primitives or convex hulls) and body.

use super::config::{ObjectShape, SimConfig};
use super::geometry::{ellipsoid_points_mm, two_curvature_points_mm};
use super::world::{BuildError, rpy_deg, to_pose};
use nalgebra::{Isometry3, Translation3};
use rapier3d::prelude::*;

fn vec_m(p_mm: [f64; 3]) -> Vector {
    Vector::new(
        (p_mm[0] / 1000.0) as f32,
        (p_mm[1] / 1000.0) as f32,
        (p_mm[2] / 1000.0) as f32,
    )
}

/// The rapier shape of the object, in the object frame.
pub(crate) fn object_shape(shape: &ObjectShape) -> Option<SharedShape> {
    let m = |v: f64| (v / 1000.0) as f32;
    let hull = |pts: Vec<[f64; 3]>| {
        let pts: Vec<Vector> = pts.into_iter().map(vec_m).collect();
        SharedShape::convex_hull(&pts)
    };
    match *shape {
        ObjectShape::Cylinder {
            radius_mm,
            length_mm,
        } => Some(SharedShape::cylinder(m(0.5 * length_mm), m(radius_mm))),
        ObjectShape::Ellipsoid {
            semi_axes_mm,
            facet_deg,
        } => hull(ellipsoid_points_mm(semi_axes_mm, facet_deg)),
        ObjectShape::TwoCurvature {
            radius_a_mm,
            radius_b_mm,
            center_distance_mm,
            length_mm,
            facet_deg,
        } => hull(two_curvature_points_mm(
            radius_a_mm,
            radius_b_mm,
            center_distance_mm,
            length_mm,
            facet_deg,
        )),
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
            .pose(to_pose(&pose_mm))
            .can_sleep(false)
            .angular_damping(config.physics.object_angular_damping_per_s as f32),
    );
    let shape =
        object_shape(&o.shape).ok_or_else(|| BuildError::DegenerateShape("object".to_owned()))?;
    let c = ColliderBuilder::new(shape)
        .mass(o.mass_kg as f32)
        .friction(o.friction as f32)
        .collision_groups(InteractionGroups::new(
            own,
            others,
            InteractionTestMode::And,
        ));
    pw.colliders.insert_with_parent(c, body, &mut pw.bodies);
    Ok(body)
}
