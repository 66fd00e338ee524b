//! Grasp measures: the paper's two-contact friction (force-closure) test, the contact
//! distance (Eq. 16) and the comfort index Qc (Eq. 17), and the pluggable quality measures
//! that can drive the controller in Qc's place.

mod comfort;
mod friction;
mod quality;

pub use comfort::{JOINT_RANGE_DEG, comfort_index, contact_distance_mm};
pub use friction::{FrictionCheck, friction_check};
pub use quality::{
    BaseMeasure, Comfort, FrictionMargin, GraspState, JointLimitDistance, Manipulability, Measure,
    QualityMeasure, Weight, Weighted, Weights,
};
