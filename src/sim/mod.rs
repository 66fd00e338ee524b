//! The simulated SDH2 in rapier: URDF hand model, servo-driven fingers, objects, and tactile
//! pads that produce frames in the real DSACON layout.
//!
//! - Frames and units: rapier runs in the paper's world frame (x0 from f1 toward f2, z0 along
//!   the stretched fingers), f32 inside, in metres or millimetres depending on the object
//!   (`units`: parry's contacts on the fingertip arc need millimetres for hulls and balls,
//!   rapier's one-point line contacts need metres), `length_unit` 0.1 m; everything public is
//!   mm and f64. The URDF palm frame maps to the world by the translation
//!   [`crate::model::WORLD_FROM_PALM_MM`] ([`palm_to_world_mm`]).
//! - Hand ([`crate::model::HandModel`]): `assets/sdh2.urdf` read by the crate's one URDF
//!   loader; a fixed palm and kinematic finger links posed by the model's forward kinematics
//!   (`chain` holds the poses and the loads) from one axis
//!   drive per SDH2 axis (`drive`: a geared joint with the diagonal of the mass matrix as
//!   inertia, a PI position servo saturated at the current-limited torque, loaded by the
//!   pads' contact forces and the links' weight; the base mimic is the kinematics'), the
//!   servo reference rate-limited to the velocity limits; joint limits from the URDF. Each
//!   fingertip's colliders ride on a dynamic pad body on a spring joint (the elastomer), so
//!   rapier solves the pads and the object together. Fingertip collision hull = the paper's sensor surface (16 mm flat + 60 mm arc,
//!   vertices every 0.5 deg, `assets/sdh2_fingertip.stl`). Sleeping off, contact recycling
//!   off, Coulomb friction, plus soft-finger twist friction (`twist_friction_radius_mm`)
//!   about each pad's contact normal, which rapier's point contacts lack. The thumb
//!   starts folded back (-90 deg), clear of the object.
//! - Object: cylinder and ellipsoid (exact), two-curvature body (convex hull, `facet_deg`),
//!   sphere, box, or a user's closed mesh (`mesh_object`: convex hull or VHACD pieces, the
//!   mesh's own mass properties). It is a fixture until both opposed fingers press it with
//!   `physics.object_release_force_n`, then dynamic for good.
//! - Tactile: when a frame is due (`frame_rate_hz`, held in between), each pad's solver normal
//!   force (impulse / dt) is shared over its texels by the skin model (exact-shape
//!   penetration, see `skin`) or the B-spline kernel model, then noise, threshold, 12-bit.
//!   `tactile::extract_contact` with the same `newtons_per_count` reads the force back.
//! - Speed anchor ([`Pinch`]): MuJoCo's two-finger pinch (`bench/mujoco/pinch.xml`)
//!   rebuilt value for value (a rapier multibody, as MuJoCo's articulated fingers, with the
//!   hand's solver settings but its own substeps and sweeps), timed by
//!   `sdh2 bench pinch`.

mod chain;
mod config;
mod contact;
mod drive;
mod ellipsoid;
mod geometry;
mod hand;
mod hulls;
mod mesh_object;
mod objects;
mod pads;
mod patch;
mod pinch;
mod servo;
mod skin;
mod two_curvature;
mod units;
mod world;

pub use config::{
    MotorOptions, ObjectShape, ObjectSpec, PadModel, PadOptions, PatchKernel, PatchModelKind,
    PhysicsOptions, SimConfig, SimConfigError, TactileOptions,
};
pub use geometry::{
    FINGERTIP_ARC_STEP_DEG, PAD_HALF_WIDTH_MM, PROXIMAL_PAD_START_Z_MM, PROXIMAL_PAD_X_MM, TriMesh,
    fingertip_mesh, fingertip_stl, two_curvature_points_mm,
};
pub use hand::{LinkPose, SimError, SimHand, SolverContact, palm_to_world_mm};
pub use mesh_object::{LoadedMesh, MeshObjectError, ObjectMesh, load_object_mesh};
pub use patch::{PadCoordinates, pad_coordinates, pad_point_link_mm};
pub use pinch::{Pinch, PinchOptions, PinchState, pinch_holds};
pub use servo::Reference as ServoReference;
