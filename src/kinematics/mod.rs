//! Pure planar kinematics of the paper: fingertip sensor surface, virtual contact link,
//! direct and inverse kinematics of f1 and f2.

mod finger;
mod fingertip;

pub use finger::{
    Branch, Contact, F2_BASE_X_MM, IkError, IkSolution, PROXIMAL_LENGTH_MM, fk, ik, ik_branch,
};
pub use fingertip::{
    ARC_CENTER_X3, ARC_CENTER_Y3, ARC_RADIUS_MM, CGX_MAX_MM, FLAT_LENGTH_MM, FLAT_START_X3,
    FLAT_Y3, FingertipError, SurfacePoint, SurfaceProjection, VirtualLink, project_onto_surface,
    surface_point, virtual_link,
};

/// A planar vector (x, z) in the paper's world frame, or (x3, y3) in a distal frame, mm.
pub type Vec2 = nalgebra::Vector2<f64>;
