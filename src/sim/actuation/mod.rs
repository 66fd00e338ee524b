//! The fingers' actuation: one geared servo drive per SDH2 axis (`drive`), the trapezoidal
//! reference it tracks (`servo`), and the fingers as kinematic chains that turn the drives'
//! angles into link poses and the contacts into axis loads (`chain`). Pure math.

pub(crate) mod chain;
pub(crate) mod drive;
pub(crate) mod servo;
