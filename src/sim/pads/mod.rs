//! The fingertip pads as the simulator's own compliant contact: an elastic-foundation layer
//! sampled on the DSACON32m cells, Hunt-Crossley pressure, stick anchors bounded by Coulomb
//! friction, one linearly implicit 6x6 step over the object's dof, and the same per-sample
//! forces as the tactile image.
//!
//! - [`layer`]: the rubber's pressure and friction laws (pure math).
//! - [`samples`]: where the layer is sampled (the cells, sub-cell samples, border rows).
//! - [`implicit`]: the linearly implicit step of the object (pure math).
//! - [`compliant`]: the patches in the rapier world: indentation from parry's point queries,
//!   the impulse on the object, the reaction for the drives, the forces for the image.
//! - [`coupling`]: the same patches on dynamic finger links (the pinch bench), handed to
//!   rapier's solver as implicit soft joints.

pub(crate) mod compliant;
pub(crate) mod coupling;
pub(crate) mod implicit;
pub(crate) mod layer;
pub(crate) mod query;
pub(crate) mod samples;

pub(crate) use compliant::{CompliantPads, StepInput};
pub(crate) use layer::Layer;
