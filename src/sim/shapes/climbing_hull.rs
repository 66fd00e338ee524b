//! A hull whose support map climbs its vertex graph (the two-curvature body's, a mesh object's).
//!
//! parry's convex polyhedron finds its support point, and bounds itself in a given frame, by
//! visiting every vertex: on the 4,000-vertex egg those two were 45 % of a run's instructions
//! (GJK against the palm and the proximal links, and the broad phase). On a convex polytope a
//! vertex that no neighbour beats along a direction is the support vertex along it (a linear
//! function has no other local maximum on a polytope's vertex graph), so a climb from a good
//! start visits a few dozen vertices. The graph is that of the hull's own triangles (parry's
//! hull of the polyhedron's vertices), not of its faces, which merge triangles up to 1.5 deg
//! apart and are not flat. The starts are the support vertices along the 26 directions of a
//! cube's faces, edges and corners. The box in a frame is the support values along the
//! frame's axes, as exact as the polyhedron's own; the box and sphere in the hull's own frame
//! are computed once. Everything else (polygonal features,
//! queries, mass) is the polyhedron's, so contacts are the hull's.

use rapier3d::parry::bounding_volume::{Aabb, BoundingSphere};
use rapier3d::parry::mass_properties::MassProperties;
use rapier3d::parry::math::{Pose, Real, Vector};
use rapier3d::parry::query::{PointProjection, PointQuery, Ray, RayCast, RayIntersection};
use rapier3d::parry::shape::{
    ConvexPolyhedron, FeatureId, PolygonalFeature, PolygonalFeatureMap, Shape, ShapeType,
    SupportMap, TypedShape,
};
use std::collections::HashMap;

/// A convex polyhedron with a climbing support map (see the module doc).
#[derive(Debug, Clone)]
pub(crate) struct ClimbingHull {
    pub hull: ConvexPolyhedron,
    /// Vertex `v`'s neighbours (indices into `hull.points()`) are
    /// `neighbours[first[v]..first[v + 1]]`.
    first: Vec<u32>,
    neighbours: Vec<u32>,
    /// The climbs' starts: a direction and the support vertex along it.
    starts: Vec<(Vector, u32)>,
    /// parry's triangulation of the hull, as indices into `hull.points()`.
    triangles: Vec<[u32; 3]>,
    /// The polyhedron's own box and sphere in its frame, computed once (parry visits every
    /// vertex for each).
    local_aabb: Aabb,
    local_sphere: BoundingSphere,
}

impl ClimbingHull {
    /// The climbing form of `hull`; `None` if parry refuses to triangulate its vertices (a
    /// degenerate hull keeps parry's own support map). A vertex the triangulation leaves out
    /// (within parry's tolerance of the others' hull) is never a start, so no climb visits it.
    pub fn new(hull: &ConvexPolyhedron) -> Option<ClimbingHull> {
        let pts = hull.points();
        let index: HashMap<[u32; 3], u32> = pts
            .iter()
            .enumerate()
            .map(|(i, p)| (p.to_array().map(f32::to_bits), i as u32))
            .collect();
        let (tri_pts, tris) = rapier3d::parry::transformation::try_convex_hull(pts).ok()?;
        let of = |i: u32| index.get(&tri_pts.get(i as usize)?.to_array().map(f32::to_bits));
        let triangles: Vec<[u32; 3]> = tris
            .iter()
            .map(|t| Some([*of(t[0])?, *of(t[1])?, *of(t[2])?]))
            .collect::<Option<_>>()?;
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); pts.len()];
        for t in &triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                adj[a as usize].push(b);
                adj[b as usize].push(a);
            }
        }
        let (mut first, mut neighbours) = (Vec::with_capacity(pts.len() + 1), Vec::new());
        for n in &mut adj {
            n.sort_unstable();
            n.dedup();
            first.push(neighbours.len() as u32);
            neighbours.extend_from_slice(n);
        }
        first.push(neighbours.len() as u32);
        let brute = |d: Vector| {
            (0..pts.len() as u32)
                .filter(|&v| !adj[v as usize].is_empty())
                .max_by(|&a, &b| pts[a as usize].dot(d).total_cmp(&pts[b as usize].dot(d)))
        };
        let mut starts = Vec::with_capacity(26);
        for x in -1i8..=1 {
            for y in -1i8..=1 {
                for z in -1i8..=1 {
                    if (x, y, z) != (0, 0, 0) {
                        let d = Vector::new(x.into(), y.into(), z.into()).normalize();
                        starts.push((d, brute(d)?));
                    }
                }
            }
        }
        Some(ClimbingHull {
            hull: hull.clone(),
            first,
            neighbours,
            starts,
            triangles,
            local_aabb: hull.compute_local_aabb(),
            local_sphere: hull.compute_local_bounding_sphere(),
        })
    }

    /// parry's triangulation of the hull (indices into `hull.points()`, as parry winds them).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The index of the support vertex along `dir`: from the start whose direction is
    /// nearest `dir`, to the best neighbour while one is better.
    fn support_vertex(&self, dir: Vector) -> usize {
        let pts = self.hull.points();
        let mut at = self
            .starts
            .iter()
            .max_by(|a, b| a.0.dot(dir).total_cmp(&b.0.dot(dir)))
            .map_or(0, |s| s.1 as usize);
        let mut best = pts[at].dot(dir);
        loop {
            let mut next = None;
            let range = self.first[at] as usize..self.first[at + 1] as usize;
            for &n in &self.neighbours[range] {
                let v = pts[n as usize].dot(dir);
                if v > best {
                    best = v;
                    next = Some(n as usize);
                }
            }
            match next {
                Some(n) => at = n,
                None => return at,
            }
        }
    }
}

impl SupportMap for ClimbingHull {
    fn local_support_point(&self, dir: Vector) -> Vector {
        self.hull.points()[self.support_vertex(dir)]
    }
}

impl PolygonalFeatureMap for ClimbingHull {
    fn local_support_feature(&self, dir: Vector, out_feature: &mut PolygonalFeature) {
        self.hull.local_support_feature(dir, out_feature)
    }
}

impl PointQuery for ClimbingHull {
    fn project_local_point(&self, pt: Vector, solid: bool) -> PointProjection {
        self.hull.project_local_point(pt, solid)
    }

    fn project_local_point_and_get_feature(&self, pt: Vector) -> (PointProjection, FeatureId) {
        self.hull.project_local_point_and_get_feature(pt)
    }
}

impl RayCast for ClimbingHull {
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

impl Shape for ClimbingHull {
    fn compute_local_aabb(&self) -> Aabb {
        self.local_aabb
    }

    fn compute_local_bounding_sphere(&self) -> BoundingSphere {
        self.local_sphere
    }

    fn compute_aabb(&self, position: &Pose) -> Aabb {
        // Along world axis i the extent is the support value toward R^T e_i.
        let inv = position.rotation.inverse();
        let t = position.translation;
        let pts = self.hull.points();
        let mut mins = Vector::ZERO;
        let mut maxs = Vector::ZERO;
        for (i, e) in [Vector::X, Vector::Y, Vector::Z].into_iter().enumerate() {
            let d = inv * e;
            maxs[i] = t[i] + pts[self.support_vertex(d)].dot(d);
            mins[i] = t[i] + pts[self.support_vertex(-d)].dot(d);
        }
        Aabb::new(mins, maxs)
    }

    fn clone_dyn(&self) -> Box<dyn Shape> {
        Box::new(self.clone())
    }

    fn scale_dyn(&self, scale: Vector, _num_subdivisions: u32) -> Option<Box<dyn Shape>> {
        let scaled = self.hull.clone().scaled(scale)?;
        ClimbingHull::new(&scaled).map(|s| Box::new(s) as Box<dyn Shape>)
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
        Some(self as &dyn SupportMap)
    }

    fn as_polygonal_feature_map(&self) -> Option<(&dyn PolygonalFeatureMap, Real)> {
        Some((self as &dyn PolygonalFeatureMap, 0.0))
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
    use proptest::prelude::*;

    /// 4,000 points on an egg-like surface (an ellipsoid of semi-axes 24, 24, 30 mm whose
    /// upper half is 15 % slimmer), jittered by up to 0.01 mm: many near-coplanar
    /// neighbours, as the shipped egg's mesh has.
    fn egg_like() -> ConvexPolyhedron {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut unit = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<Vector> = (0..4000)
            .map(|i| {
                // A Fibonacci sphere: even coverage.
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / 4000.0;
                let r = (1.0 - z * z).sqrt();
                let phi = 2.399_963_229_728_653 * i as f64;
                let slim = if z > 0.0 { 0.85 } else { 1.0 };
                let mut j = |v: f64| v + 0.01 * (2.0 * unit() - 1.0);
                Vector::new(
                    j(24.0 * slim * r * phi.cos()) as f32,
                    j(24.0 * slim * r * phi.sin()) as f32,
                    j(30.0 * z) as f32,
                )
            })
            .collect();
        ConvexPolyhedron::from_convex_hull(&pts).unwrap_or_else(|| panic!("hull"))
    }

    fn brute_max(hull: &ConvexPolyhedron, d: Vector) -> f32 {
        hull.points()
            .iter()
            .map(|p| p.dot(d))
            .fold(f32::NEG_INFINITY, f32::max)
    }

    proptest! {
        /// The climb ends on a vertex as far along the direction as any (the loop over every
        /// vertex), whatever the direction.
        #[test]
        fn the_climb_finds_the_support_vertex(
            x in -1.0f32..1.0, y in -1.0f32..1.0, z in -1.0f32..1.0,
        ) {
            let d = Vector::new(x, y, z);
            prop_assume!(d.length() > 1e-3);
            let hull = egg_like();
            let c = ClimbingHull::new(&hull).unwrap_or_else(|| panic!("climbing hull"));
            let got = c.local_support_point(d).dot(d);
            let want = brute_max(&hull, d);
            prop_assert!(got >= want - 1e-5 * want.abs().max(1.0), "climb {got} vs loop {want}");
        }

        /// In any pose the box is the polyhedron's own (its vertices' box).
        #[test]
        fn the_box_is_the_vertices_box(
            ax in -1.0f32..1.0, ay in -1.0f32..1.0, az in -1.0f32..1.0, angle in 0.0f32..3.0,
            tx in -50.0f32..50.0, tz in -50.0f32..50.0,
        ) {
            let axis = Vector::new(ax, ay, az);
            prop_assume!(axis.length() > 1e-2);
            let pose = Pose::from_parts(
                Vector::new(tx, 1.0, tz),
                rapier3d::parry::math::Rotation::from_axis_angle(axis.normalize(), angle),
            );
            let hull = egg_like();
            let ours = ClimbingHull::new(&hull).unwrap_or_else(|| panic!("climbing hull")).compute_aabb(&pose);
            let theirs = hull.compute_aabb(&pose);
            prop_assert!((ours.maxs - theirs.maxs).abs().max_element() < 1e-4, "{ours:?} vs {theirs:?}");
            prop_assert!((ours.mins - theirs.mins).abs().max_element() < 1e-4, "{ours:?} vs {theirs:?}");
        }
    }

    /// Every vertex of the egg-like hull is on the climb's graph, and the 26 starts are
    /// support vertices.
    #[test]
    fn every_vertex_has_neighbours_and_the_starts_are_supports() {
        let hull = egg_like();
        let c = ClimbingHull::new(&hull).unwrap_or_else(|| panic!("climbing hull"));
        assert_eq!(c.first.len(), hull.points().len() + 1);
        assert!(c.first.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(c.starts.len(), 26);
        for &(d, v) in &c.starts {
            assert_eq!(hull.points()[v as usize].dot(d), brute_max(&hull, d));
        }
    }
}
