//! How deep the object presses into the layer at one sample: the object's extent along the
//! sample's inward normal from the sample's rest point (Johnson's elastic foundation deflects
//! along the layer's normal), or, outside the object, a lower bound of the distance to it
//! (which lets the patch skip the sample until it has moved that far, see
//! [`super::compliant`]).
//!
//! The object's rapier collider decides the geometry. Its query is built once per world:
//! - a ball, a cuboid, a cylinder or the exact ellipsoid: closed forms (a ray leaving a
//!   quadric or a box), tested against parry's own queries;
//! - a convex polyhedron of up to [`MAX_PLANES`] faces (the two-curvature body): its face
//!   planes, the largest violation a bound of the distance outside, the nearest plane ahead
//!   the exit;
//! - a larger one (a mesh object's hull): parry's triangle mesh of its faces, with its
//!   bounding-volume tree: a ray cast that hits only faces seen from behind finds where the
//!   ray leaves, one that hits only faces seen from the front finds where it enters (an
//!   outside point), and a point projection gives the distance;
//! - any other shape (a convex decomposition): parry's generic point projection and ray cast.
//!
//! Everything here is in the object's frame, mm, f64 (parry's f32 inside).

use super::super::ellipsoid::Ellipsoid;
use super::super::two_curvature::TwoCurvatureHull;
use crate::sim::units::Units;
use nalgebra::{Point3, Vector3};
use rapier3d::parry::query::RayCullingMode;
use rapier3d::parry::shape::TriMesh;
use rapier3d::prelude::*;

/// The object's geometry as the pads query it.
#[derive(Clone)]
pub(crate) enum ObjectQuery {
    /// A ball of this radius, mm.
    Ball(f64),
    /// A box of these half extents, mm.
    Cuboid(Vector3<f64>),
    /// rapier's cylinder: along y, half height and radius, mm.
    Cylinder { half_height: f64, radius: f64 },
    /// An ellipsoid of these semi-axes, mm.
    Ellipsoid(Vector3<f64>),
    /// A convex polyhedron of few faces as its face planes, mm: inside where every
    /// `n . q < d`.
    Planes(Planes),
    /// A closed convex triangle mesh, mm.
    Hull(Box<TriMesh>),
    /// parry's queries on the collider's shape in the world's unit.
    Generic(SharedShape, Units),
}

impl std::fmt::Debug for ObjectQuery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ObjectQuery::Ball(r) => write!(f, "Ball({r})"),
            ObjectQuery::Cuboid(h) => write!(f, "Cuboid({h:?})"),
            ObjectQuery::Cylinder {
                half_height,
                radius,
            } => write!(f, "Cylinder({half_height}, {radius})"),
            ObjectQuery::Ellipsoid(a) => write!(f, "Ellipsoid({a:?})"),
            ObjectQuery::Planes(p) => write!(f, "Planes({})", p.d.len()),
            ObjectQuery::Hull(m) => write!(f, "Hull({} triangles)", m.indices().len()),
            ObjectQuery::Generic(..) => write!(f, "Generic"),
        }
    }
}

/// Up to this many faces a hull is queried plane by plane; beyond, through its BVH.
const MAX_PLANES: usize = 512;

/// Face planes (outward unit normals and offsets, mm), one array per component so that the
/// loop over them vectorises.
#[derive(Debug, Clone, Default)]
pub(crate) struct Planes {
    nx: Vec<f64>,
    ny: Vec<f64>,
    nz: Vec<f64>,
    d: Vec<f64>,
}

impl Planes {
    /// (how far `q` is outside the farthest plane, 0 inside all; the distance along `u` to
    /// the nearest plane ahead).
    fn outside_and_exit(&self, q: &Point3<f64>, u: &Vector3<f64>) -> (f64, f64) {
        let (mut outside, mut exit) = (0.0f64, f64::INFINITY);
        for i in 0..self.d.len() {
            let s = self.d[i] - (self.nx[i] * q.x + self.ny[i] * q.y + self.nz[i] * q.z);
            outside = outside.max(-s);
            let along = self.nx[i] * u.x + self.ny[i] * u.y + self.nz[i] * u.z;
            let t = if along > 0.0 {
                s / along
            } else {
                f64::INFINITY
            };
            exit = exit.min(t);
        }
        (outside, exit)
    }
}

/// A convex polyhedron's face planes in mm (`None` if a face has no vertex).
fn hull_planes(p: &ConvexPolyhedron, u: Units) -> Option<Planes> {
    let adj = p.vertices_adj_to_face();
    let mut out = Planes::default();
    for f in p.faces() {
        let v = p.points()[*adj.get(f.first_vertex_or_edge as usize)? as usize];
        let n = Vector3::new(
            f64::from(f.normal.x),
            f64::from(f.normal.y),
            f64::from(f.normal.z),
        )
        .try_normalize(1e-12)?;
        out.nx.push(n.x);
        out.ny.push(n.y);
        out.nz.push(n.z);
        out.d.push(n.dot(&Vector3::from(u.mm(v))));
    }
    Some(out)
}

/// A convex polyhedron's faces as a triangle mesh in mm (`None` if parry refuses it).
fn hull_mesh(p: &ConvexPolyhedron, u: Units) -> Option<TriMesh> {
    let (points, indices) = p.to_trimesh();
    let points = points
        .iter()
        .map(|v| {
            let [x, y, z] = u.mm(*v);
            Vector::new(x as f32, y as f32, z as f32)
        })
        .collect();
    TriMesh::new(points, indices).ok()
}

impl ObjectQuery {
    /// The query for a collider shape given in unit `u`.
    pub fn of(shape: &SharedShape, u: Units) -> ObjectQuery {
        let mm = |x: f32| u.length_mm(x);
        let v = |x: Vector| Vector3::from(u.mm(x));
        if let Some(b) = shape.as_ball() {
            return ObjectQuery::Ball(mm(b.radius));
        }
        if let Some(c) = shape.as_cuboid() {
            return ObjectQuery::Cuboid(v(c.half_extents));
        }
        if let Some(c) = shape.as_cylinder() {
            return ObjectQuery::Cylinder {
                half_height: mm(c.half_height),
                radius: mm(c.radius),
            };
        }
        if let Some(e) = shape.as_shape::<Ellipsoid>() {
            return ObjectQuery::Ellipsoid(v(e.semi_axes));
        }
        let hull = shape
            .as_convex_polyhedron()
            .or_else(|| shape.as_shape::<TwoCurvatureHull>().map(|t| &t.hull));
        if let Some(planes) = hull
            .filter(|p| p.faces().len() <= MAX_PLANES)
            .and_then(|p| hull_planes(p, u))
        {
            return ObjectQuery::Planes(planes);
        }
        match hull.and_then(|p| hull_mesh(p, u)) {
            Some(m) => ObjectQuery::Hull(Box::new(m)),
            None => ObjectQuery::Generic(shape.clone(), u),
        }
    }

    /// The indentation (mm) at a sample whose rest point is `q` with outward unit normal `n`:
    /// the length of the object's chord from `q` along `-n`. `Err` with a lower bound of the
    /// distance from `q` to the object (mm) when `q` is outside it.
    pub fn indentation_mm(&self, q: &Point3<f64>, n: &Vector3<f64>) -> Result<f64, f64> {
        let u = -n;
        match self {
            ObjectQuery::Ball(r) => {
                let d = q.coords.norm();
                if d >= *r {
                    return Err(d - r);
                }
                Ok(exit_of_quadric(&(q.coords / *r), &u) * r)
            }
            ObjectQuery::Cuboid(h) => {
                let out = (q.coords.abs() - h).map(|x| x.max(0.0));
                if out.iter().any(|x| *x > 0.0) || (0..3).any(|i| q[i].abs() >= h[i]) {
                    return Err(out.norm());
                }
                Ok((0..3)
                    .filter(|&i| u[i] != 0.0)
                    .map(|i| (h[i] * u[i].signum() - q[i]) / u[i])
                    .fold(f64::INFINITY, f64::min))
            }
            ObjectQuery::Cylinder {
                half_height,
                radius,
            } => {
                let rho = q.x.hypot(q.z);
                let (radial, axial) = (rho - radius, q.y.abs() - half_height);
                if radial >= 0.0 || axial >= 0.0 {
                    return Err(radial.max(0.0).hypot(axial.max(0.0)));
                }
                // Leaving the side: |(q + t u)_xz| = r; leaving a cap: |q_y + t u_y| = h.
                let (a, b) = (u.x * u.x + u.z * u.z, q.x * u.x + q.z * u.z);
                let side = if a > 0.0 {
                    (-b + (b * b - a * (rho * rho - radius * radius)).sqrt()) / a
                } else {
                    f64::INFINITY
                };
                let cap = if u.y != 0.0 {
                    (half_height * u.y.signum() - q.y) / u.y
                } else {
                    f64::INFINITY
                };
                Ok(side.min(cap))
            }
            ObjectQuery::Ellipsoid(a) => {
                let s = q.coords.component_div(a);
                let norm = s.norm();
                if norm >= 1.0 {
                    // Scaling by 1/a_min or less: the distance is at least a_min (|s| - 1).
                    let a_min = a.min();
                    return Err((a_min * (norm - 1.0)).max(q.coords.norm() - a.max()));
                }
                Ok(exit_of_quadric(&s, &u.component_div(a)))
            }
            ObjectQuery::Planes(planes) => {
                // Outside a face's plane by s: at least s from the polyhedron (it lies in
                // every face's half-space). Inside all: leave through the nearest plane ahead.
                let (outside, exit) = planes.outside_and_exit(q, &u);
                if outside > 0.0 {
                    Err(outside)
                } else {
                    Ok(exit.max(0.0))
                }
            }
            ObjectQuery::Hull(m) => {
                let o = Vector::new(q.x as f32, q.y as f32, q.z as f32);
                let dir = Vector::new(u.x as f32, u.y as f32, u.z as f32);
                let ray = Ray::new(o, dir);
                let leave = m.cast_local_ray_with_culling(
                    &ray,
                    Real::MAX,
                    RayCullingMode::IgnoreFrontfaces,
                );
                let enter = leave.and_then(|l| {
                    m.cast_local_ray_with_culling(
                        &ray,
                        l.time_of_impact,
                        RayCullingMode::IgnoreBackfaces,
                    )
                });
                match (leave, enter) {
                    (Some(l), None) => Ok(f64::from(l.time_of_impact)),
                    _ => {
                        let p = m.project_local_point(o, false).point;
                        Err(f64::from((p - o).length()))
                    }
                }
            }
            ObjectQuery::Generic(shape, units) => generic_indentation_mm(&**shape, *units, q, &u),
        }
    }
}

/// Where a ray from `s` inside the unit sphere along `v` leaves it (the parameter t of
/// `|s + t v| = 1`, in units of `v`).
fn exit_of_quadric(s: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    let (a, b, c) = (v.norm_squared(), s.dot(v), s.norm_squared() - 1.0);
    (-b + (b * b - a * c).max(0.0).sqrt()) / a
}

/// parry's generic queries: the inside test, then a ray cast from inside to the surface.
fn generic_indentation_mm(
    shape: &dyn Shape,
    u: Units,
    q: &Point3<f64>,
    dir: &Vector3<f64>,
) -> Result<f64, f64> {
    let at = u.point([q.x, q.y, q.z]);
    let pr = shape.project_local_point(at, true);
    if !pr.is_inside {
        return Err((Vector3::from(u.mm(pr.point)) - q.coords).norm());
    }
    let ray = Ray::new(at, Vector::new(dir.x as f32, dir.y as f32, dir.z as f32));
    Ok(shape
        .cast_local_ray(&ray, Real::MAX, false)
        .map_or(0.0, |toi| u.length_mm(toi)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// parry's queries are accurate to its f32 tolerances at the scale of one unit: the
    /// reference queries run in mm (in metres its ray cast from inside a hull is off by mm).
    const U: Units = Units::MILLIMETRES;

    fn shapes() -> Vec<SharedShape> {
        let u = U;
        let m = |mm: f64| u.length(mm);
        let hull_pts: Vec<Vector> = [
            [-20.0, -15.0, -10.0],
            [25.0, -12.0, -8.0],
            [0.0, 30.0, -5.0],
            [5.0, 0.0, 28.0],
            [-15.0, 10.0, 12.0],
            [18.0, 14.0, 9.0],
        ]
        .iter()
        .map(|p| u.point(*p))
        .collect();
        vec![
            SharedShape::ball(m(20.0)),
            SharedShape::cuboid(m(15.0), m(10.0), m(25.0)),
            SharedShape::cylinder(m(30.0), m(26.0)),
            SharedShape::new(
                Ellipsoid::new(u.point([25.0, 18.0, 32.0])).unwrap_or_else(|| unreachable!()),
            ),
            SharedShape::convex_hull(&hull_pts).unwrap_or_else(|| unreachable!()),
        ]
    }

    proptest! {
        /// Each closed form agrees with parry's generic queries (to parry's f32 GJK, 0.05 mm): inside or not, the chord
        /// along the direction, and the distance bound never above the true distance.
        #[test]
        fn the_closed_forms_agree_with_parrys_queries(
            p in prop::array::uniform3(-40.0f64..40.0),
            d in prop::array::uniform3(-1.0f64..1.0),
        ) {
            let n = Vector3::from(d);
            prop_assume!(n.norm() > 0.1);
            let n = n.normalize();
            let q = Point3::from(p);
            for shape in shapes() {
                // Points on the surface (to parry's tolerance) are either side of it.
                let on_surface = shape
                    .project_local_point(U.point(p), false)
                    .point
                    .distance(U.point(p))
                    < 0.05;
                if on_surface {
                    continue;
                }
                let fast = ObjectQuery::of(&shape, U);
                prop_assert!(!matches!(fast, ObjectQuery::Generic(..)));
                // The hull's plane form and its BVH form agree.
                if let Some(p) = shape.as_convex_polyhedron() {
                    let mesh = ObjectQuery::Hull(Box::new(hull_mesh(p, U).unwrap_or_else(|| unreachable!())));
                    match (fast.indentation_mm(&q, &n), mesh.indentation_mm(&q, &n)) {
                        (Ok(x), Ok(y)) => prop_assert!((x - y).abs() < 1e-3, "planes {x} vs mesh {y}"),
                        (Err(x), Err(y)) => prop_assert!(x <= y + 1e-3, "planes {x} vs mesh {y}"),
                        (a, b) => prop_assert!(false, "planes {a:?} vs mesh {b:?}"),
                    }
                }
                let slow = ObjectQuery::Generic(shape.clone(), U);
                let (a, b) = (fast.indentation_mm(&q, &n), slow.indentation_mm(&q, &n));
                match (a, b) {
                    (Ok(x), Ok(y)) => prop_assert!((x - y).abs() < 0.05 + 1e-3 * y, "{fast:?}: {x} vs {y}"),
                    (Err(x), Err(y)) => prop_assert!(x <= y + 0.02, "{fast:?}: {x} vs {y}"),
                    // On the surface, to parry's f32 and tolerance.
                    (Ok(x), Err(y)) | (Err(y), Ok(x)) => {
                        prop_assert!(y < 0.05 || x < 0.05, "{fast:?}: {a:?} vs {b:?}")
                    }
                }
            }
        }
    }

    /// A ball of radius R pressed d into a flat layer: the chord under its centre is d, and
    /// at x from the centre it is sqrt(R^2 - x^2) - (R - d).
    #[test]
    fn a_ball_indents_the_layer_by_its_cap() {
        let (r, d) = (20.0, 1.5);
        let ball = ObjectQuery::Ball(r);
        let up = Vector3::z();
        for x in [0.0, 2.0, 5.0, 7.0] {
            // The layer's rest plane at z = -(r - d) in the ball's frame.
            let q = Point3::new(x, 0.0, -(r - d));
            let expected = (r * r - x * x).sqrt() - (r - d);
            let got = ball.indentation_mm(&q, &up);
            assert!(
                matches!(got, Ok(v) if (v - expected).abs() < 1e-12),
                "{x}: {got:?}"
            );
        }
        assert!(
            ball.indentation_mm(&Point3::new(8.0, 0.0, -(r - d)), &up)
                .is_err()
        );
    }
}
