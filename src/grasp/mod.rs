//! Grasp measures of the paper: the two-contact friction (force-closure) test, the contact
//! distance (Eq. 16) and the comfort index Qc (Eq. 17).

mod comfort;
mod friction;

pub use comfort::{JOINT_RANGE_DEG, comfort_index, contact_distance_mm};
pub use friction::{FrictionCheck, friction_check};
