//! The shapes the simulator builds its world from, as parry shapes and pure geometry: the
//! generated fingertip hull and faceted objects' vertices (`geometry`), cached convex hulls
//! (`hulls`), the exact ellipsoid (`ellipsoid`), a hull whose support map climbs its vertex
//! graph (`climbing_hull`: the two-curvature body's and a mesh's) and a user's mesh as the
//! object (`mesh_object`).

pub(crate) mod climbing_hull;
pub(crate) mod ellipsoid;
pub(crate) mod geometry;
pub(crate) mod hulls;
pub(crate) mod mesh_object;
