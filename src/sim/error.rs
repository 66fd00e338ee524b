//! Why a simulated world could not be built (shared by the world and the kinematic chains).

/// Why the world could not be built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum BuildError {
    /// A convex hull could not be built (degenerate point set).
    DegenerateShape(String),
    /// The model's joints do not form a tree rooted at the palm.
    Joint(String),
}
