//! The shapes the simulator builds its world from, as parry shapes and pure geometry: the
//! generated fingertip hull and faceted objects' vertices (`geometry`), cached convex hulls
//! (`hulls`), the exact ellipsoid (`ellipsoid`), the two-curvature body's hull with its
//! closed-form bounds (`two_curvature`) and a user's mesh as the object (`mesh_object`).

pub(crate) mod climbing_hull;
pub(crate) mod ellipsoid;
pub(crate) mod geometry;
pub(crate) mod hulls;
pub(crate) mod mesh_object;
pub(crate) mod two_curvature;
