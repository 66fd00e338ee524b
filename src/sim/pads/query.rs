//! How deep the object presses into the layer at one sample: the object's extent along the
//! sample's inward normal from the sample's rest point (Johnson's elastic foundation deflects
//! along the layer's normal), or, outside the object, a lower bound of the distance to it
//! (which lets the patch skip the sample until it has moved that far, see
//! [`super::compliant`]).
//!
//! The object's rapier collider decides the geometry. Its query is built once per world:
//! - a ball, a cuboid, a cylinder or the exact ellipsoid: closed forms (a ray leaving a
//!   quadric or a box), tested against parry's own queries;
//! - a convex polyhedron of up to [`MAX_PLANES`] hull triangles (the two-curvature body, a
//!   mesh object's hull): the triangles' planes and edges (the hull's own triangles: parry's
//!   faces merge triangles up to 1.5 deg apart and are not flat). A sample keeps the
//!   triangles its line crossed last time and walks from them across the edges the new
//!   crossings lie beyond; the line through an inside point crosses the hull once each way,
//!   so the two crossed triangles decide inside or out, and the crossing ahead is the chord
//!   (a property test holds the walk to the loop over every plane, and a test the planes to
//!   the two-curvature profile's own hull). Where a walk fails (the line misses the hull),
//!   the loop over every plane answers: the largest violation bounds the distance outside,
//!   the nearest plane ahead is the exit;
//! - a larger one: parry's triangle mesh of the same triangles, with its bounding-volume
//!   tree: a ray cast that hits only faces seen from behind finds where the ray leaves, one
//!   that hits only faces seen from the front finds where it enters (an outside point), and
//!   a point projection gives the distance;
//! - any other shape (a convex decomposition): parry's generic point projection and ray cast.
//!
//! Everything here is in the object's frame, mm, f64 (parry's f32 inside).

use super::super::ellipsoid::Ellipsoid;
use crate::sim::shapes::climbing_hull::ClimbingHull;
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

/// Up to this many triangles a hull is queried by their planes and the walk (the loop over
/// every plane seeds a sample's walk); beyond, through its BVH.
const MAX_PLANES: usize = 65536;

/// The hull triangles' planes (outward unit normals and offsets, mm), one array per
/// component so that the loop over them vectorises, and their edges for the walk.
#[derive(Debug, Clone, Default)]
pub(crate) struct Planes {
    nx: Vec<f64>,
    ny: Vec<f64>,
    nz: Vec<f64>,
    d: Vec<f64>,
    /// The triangles' edges (`None` if the hull's adjacency is not closed): the walk.
    walk: Option<FaceWalk>,
}

/// Each face's (triangle's) edges: the range of face `f` is `start[f]..start[f + 1]`; per
/// edge its in-face outward unit normal `m` and offset `e` (a point p of the face's plane is
/// inside the triangle where every `m . p <= e`) and the face across it.
#[derive(Debug, Clone, Default)]
struct FaceWalk {
    start: Vec<usize>,
    m: Vec<Vector3<f64>>,
    e: Vec<f64>,
    across: Vec<usize>,
}

/// Faces a walk may visit before it gives up (the full loop then answers).
const MAX_WALK: usize = 64;
/// How far outside a polygon's edge (mm) a crossing still counts as on the face.
const WALK_TOL_MM: f64 = 1e-9;

impl Planes {
    /// Where the line from `q` along `u` crosses the face whose outward normal faces `u`,
    /// walking from face `from` across the edges the crossing lies beyond: (the face, `q`'s
    /// signed clearance inside its plane, the distance along `u`). `None` if the walk meets a
    /// face turned away from `u` or gives up (the line may miss the hull).
    fn walk(&self, q: &Point3<f64>, u: &Vector3<f64>, from: usize) -> Option<(usize, f64, f64)> {
        let w = self.walk.as_ref()?;
        let mut f = if from < self.d.len() { from } else { 0 };
        for _ in 0..MAX_WALK {
            let along = self.nx[f] * u.x + self.ny[f] * u.y + self.nz[f] * u.z;
            if along.is_nan() || along <= 0.0 {
                return None;
            }
            let s = self.d[f] - (self.nx[f] * q.x + self.ny[f] * q.y + self.nz[f] * q.z);
            let t = s / along;
            let p = q.coords + u * t;
            let mut next = None;
            let mut worst = WALK_TOL_MM;
            for k in w.start[f]..w.start[f + 1] {
                let beyond = w.m[k].dot(&p) - w.e[k];
                if beyond > worst {
                    worst = beyond;
                    next = Some(w.across[k]);
                }
            }
            match next {
                None => return Some((f, s, t)),
                Some(g) => f = g,
            }
        }
        None
    }

    /// As [`ObjectQuery::indentation_mm`] for the hull, warm-started: `hint` holds the faces
    /// where the sample's line left the hull along `u` and along `-u` the last time, and is
    /// updated. The line through an inside point crosses the hull once each way, so two
    /// walks settle it: `q` is inside where it is inside both crossed faces' planes, and the
    /// chord is the crossing ahead; outside, a violated plane bounds the distance. When a
    /// walk fails, the loop over every plane answers.
    fn indentation_hinted(
        &self,
        q: &Point3<f64>,
        u: &Vector3<f64>,
        hint: &mut [usize; 2],
    ) -> Result<f64, f64> {
        if let Some((fa, sa, ta)) = self.walk(q, u, hint[0])
            && let Some((fb, sb, _)) = self.walk(q, &(-u), hint[1])
        {
            *hint = [fa, fb];
            return if sa >= 0.0 && sb >= 0.0 {
                Ok(ta.max(0.0))
            } else {
                Err((-sa).max(-sb))
            };
        }
        let (outside, exit, faces) = self.every_plane(q, u);
        *hint = faces;
        if outside > 0.0 {
            Err(outside)
        } else {
            Ok(exit.max(0.0))
        }
    }

    /// The loop over every plane: (how far `q` is outside the farthest plane, 0 inside all;
    /// the distance along `u` to the nearest plane ahead; the faces whose planes the line
    /// crosses first ahead and first behind, the walks' starting faces, 0 where none is).
    fn every_plane(&self, q: &Point3<f64>, u: &Vector3<f64>) -> (f64, f64, [usize; 2]) {
        let mut outside = 0.0f64;
        let (mut best, mut faces) = ([f64::INFINITY; 2], [0; 2]);
        for i in 0..self.d.len() {
            let s = self.d[i] - (self.nx[i] * q.x + self.ny[i] * q.y + self.nz[i] * q.z);
            outside = outside.max(-s);
            let along = self.nx[i] * u.x + self.ny[i] * u.y + self.nz[i] * u.z;
            let (side, t) = if along > 0.0 {
                (0, s / along)
            } else if along < 0.0 {
                (1, -s / along)
            } else {
                continue;
            };
            if t < best[side] {
                best[side] = t;
                faces[side] = i;
            }
        }
        (outside, best[0], faces)
    }
}

/// A convex polyhedron's boundary as triangles, mm: parry's hull of its vertices, each
/// triangle wound outward. `None` if parry refuses the vertices or a triangle has no area.
///
/// These are the hull's own triangles, not the polyhedron's faces: parry merges adjacent
/// triangles whose normals are within sqrt(f32::EPSILON) (1.5 deg) into one face, and such a
/// face is not flat (next to the two-curvature body's tangent lines such a face's plane is
/// 0.012 mm off the hull), so its plane is not a supporting plane of the hull.
fn hull_triangles(p: &ConvexPolyhedron, u: Units) -> Option<HullTriangles> {
    let (points, tris) = rapier3d::parry::transformation::try_convex_hull(p.points()).ok()?;
    wound_outward(&points, &tris, u)
}

/// `tris` over `points` in mm, each wound outward (`None` as [`hull_triangles`]).
fn wound_outward(points: &[Vector], tris: &[[u32; 3]], u: Units) -> Option<HullTriangles> {
    let pts: Vec<Vector3<f64>> = points.iter().map(|v| Vector3::from(u.mm(*v))).collect();
    let centre = pts.iter().sum::<Vector3<f64>>() / pts.len().max(1) as f64;
    let mut out = Vec::with_capacity(tris.len());
    for t in tris {
        let [a, b, c] = t.map(|i| i as usize);
        let (pa, pb, pc) = (*pts.get(a)?, *pts.get(b)?, *pts.get(c)?);
        let n = (pb - pa).cross(&(pc - pa)).try_normalize(1e-12)?;
        out.push(if n.dot(&(pa - centre)) >= 0.0 {
            [a, b, c]
        } else {
            [a, c, b]
        });
    }
    Some(HullTriangles { pts, tris: out })
}

/// A hull's vertices (mm) and its triangles (vertex indices, wound outward).
struct HullTriangles {
    pts: Vec<Vector3<f64>>,
    tris: Vec<[usize; 3]>,
}

/// The hull's triangle planes in mm, with the walk (`None` as [`hull_triangles`]).
#[cfg(test)]
fn hull_planes(p: &ConvexPolyhedron, u: Units) -> Option<Planes> {
    planes_of(&hull_triangles(p, u)?)
}

/// The planes of a hull's triangles, with the walk.
fn planes_of(HullTriangles { pts, tris }: &HullTriangles) -> Option<Planes> {
    let mut out = Planes::default();
    for &[a, b, c] in tris {
        let n = (pts[b] - pts[a])
            .cross(&(pts[c] - pts[a]))
            .try_normalize(1e-12)?;
        out.nx.push(n.x);
        out.ny.push(n.y);
        out.nz.push(n.z);
        out.d.push(n.dot(&pts[a]));
    }
    out.walk = face_walk(pts, tris, &out);
    Some(out)
}

/// The triangles' edges for the walk, mm (`None` if an edge does not join two triangles).
fn face_walk(pts: &[Vector3<f64>], tris: &[[usize; 3]], planes: &Planes) -> Option<FaceWalk> {
    // Each undirected edge's triangles.
    let mut by_edge: std::collections::HashMap<(usize, usize), Vec<usize>> =
        std::collections::HashMap::with_capacity(3 * tris.len() / 2);
    for (f, t) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            by_edge.entry((a.min(b), a.max(b))).or_default().push(f);
        }
    }
    let mut w = FaceWalk::default();
    for (f, t) in tris.iter().enumerate() {
        w.start.push(w.m.len());
        let n = Vector3::new(planes.nx[f], planes.ny[f], planes.nz[f]);
        for k in 0..3 {
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let mut m = (pts[b] - pts[a]).cross(&n).try_normalize(1e-12)?;
            if m.dot(&(pts[c] - pts[a])) > 0.0 {
                m = -m;
            }
            let across = match by_edge.get(&(a.min(b), a.max(b)))?.as_slice() {
                &[g, h] => {
                    if g == f {
                        h
                    } else {
                        g
                    }
                }
                _ => return None,
            };
            w.m.push(m);
            w.e.push(m.dot(&pts[a]));
            w.across.push(across);
        }
    }
    w.start.push(w.m.len());
    Some(w)
}

/// The hull's triangles as a triangle mesh in mm (`None` if parry refuses it).
#[cfg(test)]
fn hull_mesh(p: &ConvexPolyhedron, u: Units) -> Option<TriMesh> {
    mesh_of(hull_triangles(p, u)?)
}

/// A hull's triangles as a triangle mesh (`None` if parry refuses it).
fn mesh_of(HullTriangles { pts, tris }: HullTriangles) -> Option<TriMesh> {
    let points = pts
        .iter()
        .map(|v| Vector::new(v.x as f32, v.y as f32, v.z as f32))
        .collect();
    let indices = tris.iter().map(|t| t.map(|i| i as u32)).collect();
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
        // A climbing hull carries parry's triangulation; the others are triangulated here.
        let tris = match shape.as_shape::<ClimbingHull>() {
            Some(c) => wound_outward(c.hull.points(), c.triangles(), u),
            None => shape
                .as_convex_polyhedron()
                .and_then(|p| hull_triangles(p, u)),
        };
        if let Some(planes) = tris
            .as_ref()
            .filter(|t| t.tris.len() <= MAX_PLANES)
            .and_then(planes_of)
        {
            return ObjectQuery::Planes(planes);
        }
        match tris.and_then(mesh_of) {
            Some(m) => ObjectQuery::Hull(Box::new(m)),
            None => ObjectQuery::Generic(shape.clone(), u),
        }
    }

    /// [`ObjectQuery::indentation_mm`] for a sample that keeps `hint` from query to query:
    /// a hull of few faces is walked from the faces found last time.
    pub fn indentation_hinted_mm(
        &self,
        q: &Point3<f64>,
        n: &Vector3<f64>,
        hint: &mut [usize; 2],
    ) -> Result<f64, f64> {
        match self {
            ObjectQuery::Planes(planes) => planes.indentation_hinted(q, &(-n), hint),
            _ => self.indentation_mm(q, n),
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
                let (outside, exit, _) = planes.every_plane(q, &u);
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
        /// along the direction (its end compared along parry's surface normal there), and the
        /// distance bound never above the true distance.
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
                    (Ok(x), Ok(y)) => {
                        // parry's f32 ray cast places the surface to about 0.05 mm along
                        // its normal; a ray leaving at a grazing angle turns that into a
                        // longer error along the ray, so the chords are compared along the
                        // normal where parry's ray leaves (1 when the ray leaves square on).
                        let ray = Ray::new(U.point(p), Vector::new(-n.x as f32, -n.y as f32, -n.z as f32));
                        let cos = shape
                            .cast_local_ray_and_get_normal(&ray, Real::MAX, false)
                            .map_or(1.0, |hit| {
                                let m = Vector3::new(f64::from(hit.normal.x), f64::from(hit.normal.y), f64::from(hit.normal.z));
                                m.dot(&(-n)).abs()
                            });
                        prop_assert!((x - y).abs() * cos < 0.05 + 1e-3 * y, "{fast:?}: {x} vs {y} (cos {cos})")
                    }
                    (Err(x), Err(y)) => prop_assert!(x <= y + 0.02, "{fast:?}: {x} vs {y}"),
                    // On the surface, to parry's f32 and tolerance.
                    (Ok(x), Err(y)) | (Err(y), Ok(x)) => {
                        prop_assert!(y < 0.05 || x < 0.05, "{fast:?}: {a:?} vs {b:?}")
                    }
                }
            }
        }
    }

    /// The two-curvature body as shipped (26 / 14 mm radii 16 mm apart, 60 mm long, 3 deg
    /// facets): its planes, with the walk.
    fn two_curvature_planes() -> Planes {
        let pts: Vec<Vector> = crate::sim::two_curvature_points_mm(26.0, 14.0, 16.0, 60.0, 3.0)
            .iter()
            .map(|p| U.point(*p))
            .collect();
        let shape = SharedShape::convex_hull(&pts).unwrap_or_else(|| unreachable!());
        let hull = shape
            .as_convex_polyhedron()
            .unwrap_or_else(|| unreachable!());
        let planes = hull_planes(hull, U).unwrap_or_else(|| unreachable!());
        assert!(planes.walk.is_some(), "the shipped hull's faces close");
        planes
    }

    proptest! {
        /// The warm-started walk gives the loop over every plane's answer, from any hint: the
        /// same chord inside (bit for bit where the same face is crossed, to 1e-9 mm at an
        /// edge), and outside a bound no larger than the loop's (both are violated planes).
        #[test]
        fn the_walk_answers_as_the_loop_over_every_plane(
            p in prop::array::uniform3(-40.0f64..40.0),
            d in prop::array::uniform3(-1.0f64..1.0),
            hint in prop::array::uniform2(0usize..400),
        ) {
            let n = Vector3::from(d);
            prop_assume!(n.norm() > 0.1);
            let u = -n.normalize();
            let q = Point3::from(p);
            let planes = two_curvature_planes();
            let (outside, exit, _) = planes.every_plane(&q, &u);
            // From the drawn hint, then again from where the first walk ended.
            let mut h = hint;
            for _ in 0..2 {
                match planes.indentation_hinted(&q, &u, &mut h) {
                    Ok(x) => {
                        prop_assert!(outside <= 1e-9, "walk inside at {x}, loop outside by {outside}");
                        prop_assert!((x - exit.max(0.0)).abs() < 1e-9, "walk {x} vs loop {exit}");
                    }
                    Err(b) => {
                        prop_assert!(outside > -1e-9, "walk outside by {b}, loop inside");
                        prop_assert!(b > 0.0 && b <= outside + 1e-9, "walk bound {b}, loop's {outside}");
                    }
                }
            }
        }
    }

    /// The hull's planes are its supporting planes: through the middle of the two-curvature
    /// body (y = 0, 30 mm from either cap), a line in the profile plane leaves it where it
    /// leaves the 2-D hull of the profile's points (computed here by Andrew's monotone
    /// chain, on the same f32 points), all round the body, from inside points near its
    /// surface (where parry's merged faces were up to 0.02 mm off).
    #[test]
    fn the_planes_leave_the_two_curvature_body_where_its_profile_hull_does() {
        let planes = two_curvature_planes();
        let f32_mm = |v: f64| f64::from(v as f32);
        let mut pts: Vec<(f64, f64)> =
            crate::sim::two_curvature_points_mm(26.0, 14.0, 16.0, 60.0, 3.0)
                .iter()
                .filter(|p| p[1] < 0.0)
                .map(|p| (f32_mm(p[0]), f32_mm(p[2])))
                .collect();
        pts.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
        let turn = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
            (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
        };
        // Counter-clockwise in (x, z).
        let mut hull: Vec<(f64, f64)> = Vec::new();
        for pass in 0..2 {
            let start = hull.len();
            let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
                Box::new(pts.iter())
            } else {
                Box::new(pts.iter().rev())
            };
            for &p in iter {
                while hull.len() >= start + 2
                    && turn(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
                {
                    hull.pop();
                }
                hull.push(p);
            }
            hull.pop();
        }
        let exit_2d = |q: (f64, f64), u: (f64, f64)| {
            let mut best = f64::INFINITY;
            for k in 0..hull.len() {
                let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
                // Outward normal of a counter-clockwise edge.
                let n = (b.1 - a.1, -(b.0 - a.0));
                let along = n.0 * u.0 + n.1 * u.1;
                if along > 0.0 {
                    let s = n.0 * (a.0 - q.0) + n.1 * (a.1 - q.1);
                    best = best.min(s / along);
                }
            }
            best
        };
        let mut worst = 0.0f64;
        for i in 0..720 {
            // A point 0.6 mm inside the profile's hull, below its surface at this bearing
            // from the body's middle, and a line through it at 40 deg to the bearing.
            let lam = std::f64::consts::TAU * i as f64 / 720.0;
            let (c, r) = ((0.0, 8.0), (lam.cos(), lam.sin()));
            let depth = exit_2d(c, r);
            let q = (c.0 + (depth - 0.6) * r.0, c.1 + (depth - 0.6) * r.1);
            let a = lam + 40f64.to_radians();
            let u = (a.cos(), a.sin());
            let expected = exit_2d(q, u);
            let (outside, exit, _) =
                planes.every_plane(&Point3::new(q.0, 0.0, q.1), &Vector3::new(u.0, 0.0, u.1));
            assert!(outside <= 1e-9, "bearing {i}: outside by {outside}");
            worst = worst.max((exit - expected).abs());
        }
        assert!(
            worst < 1e-4,
            "the planes' exit is off the profile hull's by up to {worst} mm"
        );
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
