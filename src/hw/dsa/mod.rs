//! The DSACON32m tactile controller (fact sheet 3): pure packet, frame and info codecs, and
//! the typed link over any transport.

pub mod frame;
pub mod info;
pub mod link;
pub mod packet;

pub use link::DsaLink;
pub use packet::{Acquisition, DsaError, DsaPacket};
