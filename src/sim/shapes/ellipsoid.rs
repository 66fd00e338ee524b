//! An exact ellipsoid for parry: a support map in closed form instead of a convex hull of
//! thousands of vertices (whose support function is a search over every vertex, 85 % of an
//! ellipsoid run with the 3 deg hull).
//!
//! The ellipsoid is `{A u : |u| <= 1}` with `A = diag(a, b, c)`, so its support point toward
//! `d` is `A² d / |A d|`. It offers parry a polygonal feature map whose features are empty: a
//! smooth convex body touches a face in one point, which parry's convex-convex manifold
//! (`contact_manifold_pfm_pfm`) adds from GJK/EPA after clipping the two features.
//!
//! Limitation: parry's half-space and triangle-mesh manifolds take their points from the
//! support features alone, so against a `HalfSpace` (or a trimesh whose normal constraints
//! bend the normal) this shape gets no contact. The hand world has neither.

use rapier3d::parry::bounding_volume::details::{local_support_map_aabb, support_map_aabb};
use rapier3d::parry::bounding_volume::{Aabb, BoundingSphere};
use rapier3d::parry::mass_properties::MassProperties;
use rapier3d::parry::math::{Pose, Real, Vector};
use rapier3d::parry::query::details::local_ray_intersection_with_support_map_with_params;
use rapier3d::parry::query::gjk::VoronoiSimplex;
use rapier3d::parry::query::point::local_point_projection_on_support_map;
use rapier3d::parry::query::{PointProjection, PointQuery, Ray, RayCast, RayIntersection};
use rapier3d::parry::shape::{
    FeatureId, PolygonalFeature, PolygonalFeatureMap, Shape, ShapeType, SupportMap, TypedShape,
};

/// An ellipsoid centred at the origin with semi-axes along x, y and z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ellipsoid {
    /// Semi-axes (x, y, z), all positive.
    pub semi_axes: Vector,
}

impl Ellipsoid {
    /// `None` unless every semi-axis is finite and positive.
    pub fn new(semi_axes: Vector) -> Option<Ellipsoid> {
        (semi_axes.is_finite() && semi_axes.min_element() > 0.0).then_some(Ellipsoid { semi_axes })
    }
}

impl SupportMap for Ellipsoid {
    fn local_support_point(&self, dir: Vector) -> Vector {
        let ad = self.semi_axes * dir;
        let n = ad.length();
        if n > 0.0 {
            self.semi_axes * ad / n
        } else {
            Vector::ZERO
        }
    }
}

impl PolygonalFeatureMap for Ellipsoid {
    fn local_support_feature(&self, _dir: Vector, out: &mut PolygonalFeature) {
        // No polygon: the manifold gets the single GJK/EPA point.
        *out = PolygonalFeature::default();
    }
}

impl PointQuery for Ellipsoid {
    fn project_local_point(&self, pt: Vector, solid: bool) -> PointProjection {
        let a = self.semi_axes.to_array().map(f64::from);
        let p = pt.to_array().map(f64::from);
        let f = |t: f64| {
            (0..3)
                .map(|i| (a[i] * p[i] / (a[i] * a[i] + t)).powi(2))
                .sum::<f64>()
                - 1.0
        };
        if f(0.0) <= 0.0 {
            return if solid {
                PointProjection::new(true, pt)
            } else {
                // Inside, onto the boundary: EPA on the support map, to 0.5 % of the size
                // (used by ball-ellipsoid contacts, which the hand world does not have).
                local_point_projection_on_support_map(self, &mut VoronoiSimplex::new(), pt, false)
            };
        }
        // Outside: the closest point is p_i a_i^2 / (a_i^2 + t) for the root t > 0 of f, which
        // decreases in t and is <= 0 at t = |A p|. Bisection to f64 precision.
        let (mut lo, mut hi) = (
            0.0,
            (0..3).map(|i| (a[i] * p[i]).powi(2)).sum::<f64>().sqrt(),
        );
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if f(mid) > 0.0 { lo = mid } else { hi = mid }
        }
        let t = 0.5 * (lo + hi);
        let q = [0, 1, 2].map(|i| (p[i] * a[i] * a[i] / (a[i] * a[i] + t)) as Real);
        PointProjection::new(false, Vector::from_array(q))
    }

    fn project_local_point_and_get_feature(&self, pt: Vector) -> (PointProjection, FeatureId) {
        (self.project_local_point(pt, false), FeatureId::Face(0))
    }
}

impl RayCast for Ellipsoid {
    fn cast_local_ray_and_get_normal(
        &self,
        ray: &Ray,
        max_time_of_impact: Real,
        solid: bool,
    ) -> Option<RayIntersection> {
        local_ray_intersection_with_support_map_with_params(
            self,
            &mut VoronoiSimplex::new(),
            ray,
            max_time_of_impact,
            solid,
        )
    }
}

impl Shape for Ellipsoid {
    fn compute_local_aabb(&self) -> Aabb {
        local_support_map_aabb(self)
    }

    fn compute_local_bounding_sphere(&self) -> BoundingSphere {
        BoundingSphere::new(Vector::ZERO, self.semi_axes.max_element())
    }

    fn compute_aabb(&self, position: &Pose) -> Aabb {
        // Exact for any orientation: six support points.
        support_map_aabb(position, self)
    }

    fn clone_dyn(&self) -> Box<dyn Shape> {
        Box::new(*self)
    }

    fn scale_dyn(&self, scale: Vector, _num_subdivisions: u32) -> Option<Box<dyn Shape>> {
        Ellipsoid::new(self.semi_axes * scale.abs()).map(|e| Box::new(e) as Box<dyn Shape>)
    }

    fn mass_properties(&self, density: Real) -> MassProperties {
        let [a, b, c] = self.semi_axes.to_array();
        let mass = density * 4.0 / 3.0 * std::f32::consts::PI * a * b * c;
        let inertia = Vector::new(b * b + c * c, a * a + c * c, a * a + b * b) * (mass / 5.0);
        MassProperties::new(Vector::ZERO, mass, inertia)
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
        self.semi_axes.min_element()
    }

    fn ccd_angular_thickness(&self) -> Real {
        std::f32::consts::FRAC_PI_2
    }

    fn feature_normal_at_point(
        &self,
        _part_id: u32,
        _feature: FeatureId,
        point: Vector,
    ) -> Option<Vector> {
        // The gradient of |p / A|^2.
        (point / (self.semi_axes * self.semi_axes)).try_normalize()
    }

    fn as_support_map(&self) -> Option<&dyn SupportMap> {
        Some(self as &dyn SupportMap)
    }

    fn as_polygonal_feature_map(&self) -> Option<(&dyn PolygonalFeatureMap, Real)> {
        Some((self as &dyn PolygonalFeatureMap, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn e() -> Ellipsoid {
        Ellipsoid::new(Vector::new(15.0, 20.0, 25.0)).unwrap_or_else(|| panic!("ellipsoid"))
    }

    #[test]
    fn degenerate_semi_axes_are_refused() {
        assert!(Ellipsoid::new(Vector::new(1.0, 0.0, 1.0)).is_none());
        assert!(Ellipsoid::new(Vector::new(1.0, f32::NAN, 1.0)).is_none());
        assert!(Ellipsoid::new(Vector::new(-1.0, 1.0, 1.0)).is_none());
    }

    #[test]
    fn support_points_along_the_axes_are_the_vertices() {
        let e = e();
        assert_eq!(
            e.local_support_point(Vector::X),
            Vector::new(15.0, 0.0, 0.0)
        );
        assert_eq!(
            e.local_support_point(-Vector::Y),
            Vector::new(0.0, -20.0, 0.0)
        );
        assert_eq!(
            e.local_support_point(Vector::Z * 3.0),
            Vector::new(0.0, 0.0, 25.0)
        );
    }

    #[test]
    fn mass_properties_match_the_closed_form() {
        // Volume 4/3 pi 15*20*25 mm^3 = 31,415.9 mm^3; at 1e-3 g/mm^3, 31.416 g;
        // Ixx = m (20^2 + 25^2) / 5 = 31.416 * 1025 / 5 = 6440.3 g mm^2.
        let mp = e().mass_properties(1e-3);
        assert!((mp.mass() - 31.4159).abs() < 1e-3, "{}", mp.mass());
        let i = mp.principal_inertia();
        assert!((i.x - 6440.26).abs() < 0.1, "{i:?}");
        assert!((i.y - 31.4159 * (225.0 + 625.0) / 5.0).abs() < 0.1, "{i:?}");
        assert!((i.z - 31.4159 * (225.0 + 400.0) / 5.0).abs() < 0.1, "{i:?}");
    }

    #[test]
    fn a_rotated_aabb_is_tight() {
        // 90 deg about z swaps the x and y extents.
        let pose = Pose::rotation(Vector::Z * std::f32::consts::FRAC_PI_2);
        let aabb = e().compute_aabb(&pose);
        assert!(
            (aabb.maxs - Vector::new(20.0, 15.0, 25.0))
                .abs()
                .max_element()
                < 1e-4
        );
        assert!(
            (aabb.mins + Vector::new(20.0, 15.0, 25.0))
                .abs()
                .max_element()
                < 1e-4
        );
    }

    #[test]
    fn an_inside_point_projects_onto_itself_when_solid() {
        let p = Vector::new(3.0, -4.0, 5.0);
        let proj = e().project_local_point(p, true);
        assert!(proj.is_inside);
        assert_eq!(proj.point, p);
    }

    #[test]
    fn the_feature_normal_is_the_surface_normal() {
        let e = e();
        let n = e
            .feature_normal_at_point(0, FeatureId::Face(0), Vector::new(0.0, 0.0, 25.0))
            .unwrap_or_else(|| panic!("normal"));
        assert!((n - Vector::Z).length() < 1e-6);
        // On the surface point that supports direction d, the normal is d.
        let d = Vector::new(1.0, 2.0, -0.5).normalize();
        let n = e
            .feature_normal_at_point(0, FeatureId::Face(0), e.local_support_point(d))
            .unwrap_or_else(|| panic!("normal"));
        assert!((n - d).length() < 1e-5, "{n:?} vs {d:?}");
    }

    proptest! {
        /// The support point lies on the surface, maximises the direction over surface
        /// samples, and its outward normal is the direction.
        #[test]
        fn support_points_are_extreme_surface_points(
            x in -1.0f32..1.0, y in -1.0f32..1.0, z in -1.0f32..1.0,
            theta in 0.0f32..std::f32::consts::PI, phi in 0.0f32..std::f32::consts::TAU,
        ) {
            let d = Vector::new(x, y, z);
            prop_assume!(d.length() > 1e-3);
            let e = e();
            let s = e.local_support_point(d);
            let q = s / e.semi_axes;
            prop_assert!((q.length() - 1.0).abs() < 1e-5);
            let sample = e.semi_axes
                * Vector::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            prop_assert!(sample.dot(d) <= s.dot(d) + 1e-3);
            let normal = (s / (e.semi_axes * e.semi_axes)).normalize();
            prop_assert!((normal - d.normalize()).length() < 1e-4);
        }

        /// Projecting a point outside the ellipsoid lands on its surface, where the surface
        /// normal points back at the point.
        #[test]
        fn projections_land_on_the_surface(x in -60.0f32..60.0, y in -60.0f32..60.0, z in -60.0f32..60.0) {
            let p = Vector::new(x, y, z);
            prop_assume!((p / e().semi_axes).length() > 1.05);
            let proj = e().project_local_point(p, true);
            prop_assert!(!proj.is_inside);
            prop_assert!((((proj.point / e().semi_axes).length()) - 1.0).abs() < 1e-5);
            let normal = (proj.point / (e().semi_axes * e().semi_axes)).normalize();
            prop_assert!(((p - proj.point).normalize() - normal).length() < 1e-4);
        }
    }
}
