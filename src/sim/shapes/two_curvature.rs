//! The two-curvature body's hull with a closed-form bounding box.
//!
//! parry bounds a convex polyhedron in a given frame by transforming every vertex, and it does
//! so for the object against each fingertip pad's compound on every step: 16 % of a
//! two-curvature run. The hull's vertices lie on the two circles at the prism's two ends, so
//! the box of the exact shape (two discs swept along y) contains the hull's and exceeds it by
//! at most `max(ra, rb) (1 - cos(facet / 2))` (0.009 mm at 3 deg on the 26 mm circle). Everything else
//! (support map, polygonal features, queries, mass) is the polyhedron's own, so contacts are
//! the hull's.

use rapier3d::parry::bounding_volume::{Aabb, BoundingSphere};
use rapier3d::parry::mass_properties::MassProperties;
use rapier3d::parry::math::{Pose, Real, Vector};
use rapier3d::parry::query::{PointProjection, PointQuery, Ray, RayCast, RayIntersection};
use rapier3d::parry::shape::{
    ConvexPolyhedron, FeatureId, PolygonalFeatureMap, Shape, ShapeType, SupportMap, TypedShape,
};

/// The two-curvature prism's convex hull (see `ObjectShape::TwoCurvature`), in the object
/// frame: circles of radius `radius_a` at the origin and `radius_b` at `(0, 0, center_b_z)`,
/// swept over `|y| <= half_length`.
#[derive(Debug, Clone)]
pub(crate) struct TwoCurvatureHull {
    pub hull: ConvexPolyhedron,
    pub radius_a: Real,
    pub radius_b: Real,
    pub center_b_z: Real,
    pub half_length: Real,
}

impl TwoCurvatureHull {
    /// The exact prism's extent along unit direction `d` (object frame): its support value.
    fn extent(&self, d: Vector) -> Real {
        let lateral = (d.x * d.x + d.z * d.z).sqrt();
        let a = self.radius_a * lateral;
        let b = self.center_b_z * d.z + self.radius_b * lateral;
        a.max(b) + self.half_length * d.y.abs()
    }
}

impl PointQuery for TwoCurvatureHull {
    fn project_local_point(&self, pt: Vector, solid: bool) -> PointProjection {
        self.hull.project_local_point(pt, solid)
    }

    fn project_local_point_and_get_feature(&self, pt: Vector) -> (PointProjection, FeatureId) {
        self.hull.project_local_point_and_get_feature(pt)
    }
}

impl RayCast for TwoCurvatureHull {
    fn cast_local_ray_and_get_normal(
        &self,
        ray: &Ray,
        max_time_of_impact: Real,
        solid: bool,
    ) -> Option<RayIntersection> {
        self.hull
            .cast_local_ray_and_get_normal(ray, max_time_of_impact, solid)
    }
}

impl Shape for TwoCurvatureHull {
    fn compute_local_aabb(&self) -> Aabb {
        self.hull.compute_local_aabb()
    }

    fn compute_local_bounding_sphere(&self) -> BoundingSphere {
        self.hull.compute_local_bounding_sphere()
    }

    fn compute_aabb(&self, position: &Pose) -> Aabb {
        // Along world axis i the extent is the support value toward R^T e_i.
        let inv = position.rotation.inverse();
        let t = position.translation;
        let mut mins = Vector::ZERO;
        let mut maxs = Vector::ZERO;
        for (i, e) in [Vector::X, Vector::Y, Vector::Z].into_iter().enumerate() {
            let d = inv * e;
            maxs[i] = t[i] + self.extent(d);
            mins[i] = t[i] - self.extent(-d);
        }
        Aabb::new(mins, maxs)
    }

    fn clone_dyn(&self) -> Box<dyn Shape> {
        Box::new(self.clone())
    }

    fn scale_dyn(&self, _scale: Vector, _num_subdivisions: u32) -> Option<Box<dyn Shape>> {
        // A scaled prism of circles is a prism of ellipses: not this shape.
        None
    }

    fn mass_properties(&self, density: Real) -> MassProperties {
        self.hull.mass_properties(density)
    }

    fn is_convex(&self) -> bool {
        true
    }

    fn shape_type(&self) -> ShapeType {
        ShapeType::Custom
    }

    fn as_typed_shape(&self) -> TypedShape<'_> {
        TypedShape::Custom(self)
    }

    fn ccd_thickness(&self) -> Real {
        self.hull.ccd_thickness()
    }

    fn ccd_angular_thickness(&self) -> Real {
        self.hull.ccd_angular_thickness()
    }

    fn as_support_map(&self) -> Option<&dyn SupportMap> {
        Some(&self.hull as &dyn SupportMap)
    }

    fn as_polygonal_feature_map(&self) -> Option<(&dyn PolygonalFeatureMap, Real)> {
        Some((&self.hull as &dyn PolygonalFeatureMap, 0.0))
    }

    fn feature_normal_at_point(
        &self,
        part_id: u32,
        feature: FeatureId,
        point: Vector,
    ) -> Option<Vector> {
        self.hull.feature_normal_at_point(part_id, feature, point)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::two_curvature_points_mm;
    use proptest::prelude::*;

    fn body(facet_deg: f64) -> TwoCurvatureHull {
        let pts: Vec<Vector> = two_curvature_points_mm(26.0, 14.0, 16.0, 60.0, facet_deg)
            .into_iter()
            .map(|p| Vector::new(p[0] as f32, p[1] as f32, p[2] as f32))
            .collect();
        TwoCurvatureHull {
            hull: ConvexPolyhedron::from_convex_hull(&pts).unwrap_or_else(|| panic!("hull")),
            radius_a: 26.0,
            radius_b: 14.0,
            center_b_z: 16.0,
            half_length: 30.0,
        }
    }

    #[test]
    fn the_box_at_the_identity_is_the_prisms() {
        // x: +-26 (circle a); y: +-30; z: from -26 (circle a) to 16 + 14 = 30 (circle b).
        let aabb = body(3.0).compute_aabb(&Pose::IDENTITY);
        let want_max = Vector::new(26.0, 30.0, 30.0);
        let want_min = Vector::new(-26.0, -30.0, -26.0);
        assert!(
            (aabb.maxs - want_max).abs().max_element() < 1e-4,
            "{aabb:?}"
        );
        assert!(
            (aabb.mins - want_min).abs().max_element() < 1e-4,
            "{aabb:?}"
        );
    }

    proptest! {
        /// In any pose the box contains the hull's own (vertex) box, and exceeds it by no more
        /// than the facets' sagitta.
        #[test]
        fn the_box_bounds_the_hull_tightly(
            ax in -1.0f32..1.0, ay in -1.0f32..1.0, az in -1.0f32..1.0, angle in 0.0f32..3.0,
            tx in -50.0f32..50.0, tz in -50.0f32..50.0,
        ) {
            let axis = Vector::new(ax, ay, az);
            prop_assume!(axis.length() > 1e-2);
            let pose = Pose::from_parts(
                Vector::new(tx, 1.0, tz),
                rapier3d::parry::math::Rotation::from_axis_angle(axis.normalize(), angle),
            );
            let b = body(3.0);
            let ours = b.compute_aabb(&pose);
            let hull = b.hull.compute_aabb(&pose);
            // 26 mm * (1 - cos 1.5 deg) = 0.0089 mm, plus f32 rounding.
            for i in 0..3 {
                prop_assert!(ours.maxs[i] >= hull.maxs[i] - 1e-4 && ours.mins[i] <= hull.mins[i] + 1e-4);
                prop_assert!(ours.maxs[i] - hull.maxs[i] < 0.01 && hull.mins[i] - ours.mins[i] < 0.01);
            }
        }
    }
}
