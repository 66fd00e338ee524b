//! The simulated SDH2 in rapier: URDF hand model, servo-driven fingers, objects, and tactile
//! pads that produce frames in the real DSACON layout.
//!
//! - Frames and units: rapier runs in the paper's world frame (x0 from f1 toward f2, z0 along
//!   the stretched fingers), f32 inside, in millimetres (`units`), `length_unit` 0.1 m;
//!   everything public is mm and f64. The URDF palm frame maps to the world by the translation
//!   [`crate::model::WORLD_FROM_PALM_MM`] ([`palm_to_world_mm`]).
//! - Hand ([`crate::model::HandModel`]): `assets/sdh2.urdf` read by the crate's one URDF
//!   loader; a fixed palm and kinematic finger links posed by the model's forward kinematics
//!   (`actuation::chain` holds the poses and the loads) from one axis
//!   drive per SDH2 axis (`actuation::drive`: a geared joint with the diagonal of the mass matrix as
//!   inertia, a PI position servo saturated at the current-limited torque, loaded by the
//!   pads' contact forces and the links' weight; the base mimic is the kinematics'), the
//!   servo reference rate-limited to the velocity limits; joint limits from the URDF. The
//!   thumb starts folded back (-90 deg), clear of the object.
//! - Fingertip pads (`pads`): the simulator's own compliant contact, not rapier's. Each
//!   fingertip's sensor surface (16 mm flat + 60 mm arc) is an elastic-foundation layer
//!   sampled on the DSACON32m cells; the object's indentation at each sample (parry's
//!   geometry, closed forms for the primitives) gives a Hunt-Crossley pressure and a stick
//!   anchor bounded by Coulomb friction; the pads' forces are linearised over the object's
//!   6 dof and stepped implicitly, their reaction loads the axis drives. The palm and the
//!   proximal links are rapier colliders (sleeping off, contact recycling off, Coulomb
//!   friction).
//! - Object: cylinder and ellipsoid (exact), two-curvature body (convex hull, `facet_deg`),
//!   sphere, box, or a user's closed mesh (`shapes::mesh_object`: convex hull or VHACD pieces, the
//!   mesh's own mass properties). It is a fixture until both opposed fingers press it with
//!   `physics.object_release_force_n`, then dynamic for good.
//! - Tactile: when a frame is due (`frame_rate_hz`, held in between), each fingertip pad's
//!   samples' forces are summed into the cells that read them (the same pressure field that
//!   pushes the object), each proximal pad's solver contacts are spread by the B-spline
//!   kernel; then noise, threshold, 12-bit. `tactile::extract_contact` with the same
//!   `newtons_per_count` reads the force back.
//! - Speed anchor ([`Pinch`]): MuJoCo's two-finger pinch (`bench/mujoco/pinch.xml`)
//!   rebuilt value for value (a rapier multibody, as MuJoCo's articulated fingers, with the
//!   hand's solver settings but its own substeps and sweeps), timed by
//!   `sdh2 bench pinch`.
//!
//! Rooms, bottom to top (each imports only those before it; `tests/layering.rs` checks):
//! `units` (rapier's length unit), `error`, `contact` (pad contacts from rapier's manifolds),
//! `shapes` (generated geometry, hulls, the exact ellipsoid, the two-curvature hull, a user's
//! mesh), `config` (the options), `patch` (the tactile image), `actuation` (servo reference,
//! axis drives, kinematic chains), `pads` (the compliant fingertip contact), `world` (the
//! rapier world and the object in it), `pinch` (the speed anchor), `hand` (`SimHand`, the
//! backend).

mod actuation;
mod config;
mod contact;
mod error;
mod hand;
mod pads;
mod patch;
mod pinch;
mod shapes;
mod units;
mod world;

// The pads (and the pinch bench) name these by their sim-level paths.
use shapes::{ellipsoid, geometry};

pub use actuation::servo::Reference as ServoReference;
pub use config::{
    MotorOptions, ObjectShape, ObjectSpec, PadOptions, PatchKernel, PhysicsOptions, SimConfig,
    SimConfigError, TactileOptions,
};
pub use hand::{LinkPose, SimError, SimHand, SolverContact, palm_to_world_mm};
pub use patch::{PadCoordinates, pad_coordinates, pad_point_link_mm};
pub use pinch::{Pinch, PinchOptions, PinchPads, PinchState, pinch_holds};
pub use shapes::geometry::{
    FINGERTIP_ARC_STEP_DEG, PAD_HALF_WIDTH_MM, PROXIMAL_PAD_START_Z_MM, PROXIMAL_PAD_X_MM, TriMesh,
    fingertip_mesh, fingertip_stl, two_curvature_points_mm,
};
pub use shapes::mesh_object::{LoadedMesh, MeshObjectError, ObjectMesh, load_object_mesh};
