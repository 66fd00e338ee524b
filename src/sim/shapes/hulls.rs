//! Convex hulls (plain, or climbing: [`ClimbingHull`]), computed once per process for each
//! distinct point set.
//!
//! Every run builds its world from scratch, and the hand's link and pad-strip hulls were 6 % of
//! a cylinder run. A hull is a pure function of its points, so a cached one is the same shape
//! bit for bit. Randomised objects make new point sets, so the cache is bounded.

use super::climbing_hull::ClimbingHull;
use rapier3d::prelude::{SharedShape, Vector};
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// Distinct point sets kept; the cache is emptied when it would grow beyond this.
const CAPACITY: usize = 64;

/// A cache of shapes keyed by a point set's bits and the kind of shape made from it.
type Cache = Mutex<HashMap<(Kind, Vec<u32>), Option<SharedShape>>>;

/// What a cached shape is of its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Kind {
    Hull,
    Climbing,
}

fn cache() -> &'static Cache {
    static CACHE: OnceLock<Cache> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// The shape `make` builds from `points`, computed once per point set and kind.
fn cached(
    kind: Kind,
    points: &[Vector],
    make: impl FnOnce() -> Option<SharedShape>,
) -> Option<SharedShape> {
    let key = (
        kind,
        points
            .iter()
            .flat_map(|p| p.to_array().map(f32::to_bits))
            .collect::<Vec<u32>>(),
    );
    // A poisoned lock only means another thread panicked mid-insert; the map is still valid.
    let lock = || cache().lock().unwrap_or_else(|e| e.into_inner());
    if let Some(hit) = lock().get(&key) {
        return hit.clone();
    }
    // Computed outside the lock, so that parallel runs do not wait on each other; two
    // threads computing the same shape insert equal shapes.
    let shape = make();
    let mut map = lock();
    if map.len() >= CAPACITY {
        map.clear();
    }
    map.insert(key, shape.clone());
    shape
}

/// The convex hull of `points` (`None` if degenerate), as [`SharedShape::convex_hull`].
pub(crate) fn convex_hull(points: &[Vector]) -> Option<SharedShape> {
    cached(Kind::Hull, points, || SharedShape::convex_hull(points))
}

/// The convex hull of `points` with a climbing support map ([`ClimbingHull`]), or the plain
/// hull where the climb cannot be built; `None` if degenerate.
pub(crate) fn climbing_hull(points: &[Vector]) -> Option<SharedShape> {
    cached(Kind::Climbing, points, || {
        let hull = convex_hull(points)?;
        Some(
            hull.as_convex_polyhedron()
                .and_then(ClimbingHull::new)
                .map_or(hull.clone(), SharedShape::new),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(s: f32) -> Vec<Vector> {
        (0..8)
            .map(|i| {
                Vector::new(
                    (i & 1) as f32 * s,
                    (i >> 1 & 1) as f32 * s,
                    (i >> 2) as f32 * s,
                )
            })
            .collect()
    }

    #[test]
    fn a_cached_hull_is_the_computed_one() {
        let pts = cube(2.0);
        let first = convex_hull(&pts).unwrap_or_else(|| panic!("hull"));
        let again = convex_hull(&pts).unwrap_or_else(|| panic!("hull"));
        let fresh = SharedShape::convex_hull(&pts).unwrap_or_else(|| panic!("hull"));
        let verts = |s: &SharedShape| {
            s.as_convex_polyhedron()
                .map(|c| c.points().to_vec())
                .unwrap_or_default()
        };
        assert_eq!(verts(&first), verts(&fresh));
        assert_eq!(verts(&again), verts(&fresh));
        // A different point set is a different entry.
        let other = convex_hull(&cube(3.0)).unwrap_or_else(|| panic!("hull"));
        assert_ne!(verts(&other), verts(&fresh));
    }

    #[test]
    fn a_full_cache_is_emptied_and_still_answers() {
        let first = cube(10.0);
        let want = SharedShape::convex_hull(&first).unwrap_or_else(|| panic!("hull"));
        let _ = convex_hull(&first);
        for k in 0..CAPACITY + 1 {
            let _ = convex_hull(&cube(20.0 + k as f32));
        }
        assert!(cache().lock().map_or(0, |m| m.len()) <= CAPACITY);
        let again = convex_hull(&first).unwrap_or_else(|| panic!("hull"));
        assert_eq!(
            again.as_convex_polyhedron().map(|c| c.points().to_vec()),
            want.as_convex_polyhedron().map(|c| c.points().to_vec())
        );
    }

    #[test]
    fn a_degenerate_set_has_no_hull_twice() {
        let flat = [Vector::ZERO, Vector::X, Vector::X * 2.0];
        assert!(convex_hull(&flat).is_none());
        assert!(convex_hull(&flat).is_none());
    }
}
