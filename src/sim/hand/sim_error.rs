//! Why the simulated hand cannot start or go on.

use crate::model::ModelError;
use crate::sim::config::SimConfigError;
use crate::sim::error::BuildError;
use crate::sim::shapes::mesh_object::MeshObjectError;
use thiserror::Error;

/// Why the simulator cannot start or go on.
#[derive(Debug, Error)]
pub enum SimError {
    /// The configuration is invalid.
    #[error("invalid simulator configuration: {0}")]
    Config(#[from] SimConfigError),
    /// The hand model is invalid.
    #[error("invalid hand model: {0}")]
    Model(#[from] ModelError),
    /// The object's mesh cannot be used.
    #[error("the object's mesh: {0}")]
    Mesh(#[from] MeshObjectError),
    /// The rapier world could not be built.
    #[error("cannot build the physics world: {detail}")]
    Build {
        /// What failed.
        detail: String,
    },
    /// The object can only be moved by hand while it is still a fixture.
    #[error("the object was already released; it can no longer be moved as a fixture")]
    ObjectReleased,
    /// A pose that is not finite.
    #[error("a fixture pose must be finite")]
    NonFinitePose,
    /// The object is still a fixture: it cannot be spun.
    #[error("the object is still a fixture; it can only be spun once released")]
    ObjectNotReleased,
    /// An angular velocity that is not finite.
    #[error("an angular velocity must be finite")]
    NonFiniteVelocity,
    /// A body left the finite numbers (the physics blew up).
    #[error("the simulation diverged at t = {time_s} s: {what} is not finite")]
    Diverged {
        /// Simulated time, s.
        time_s: f64,
        /// Which quantity.
        what: &'static str,
    },
}

impl From<BuildError> for SimError {
    fn from(e: BuildError) -> Self {
        let detail = match e {
            BuildError::DegenerateShape(s) => format!("degenerate convex hull for the {s}"),
            BuildError::Joint(s) => s,
        };
        SimError::Build { detail }
    }
}
