//! The real SDH2: transports, pure protocol codecs, typed link layers, and [`Sdh2Hand`],
//! the hardware implementation of the backend trait.

pub mod backend;
pub mod crc;
pub mod dsa;
pub mod dsa_frame;
pub mod dsa_info;
pub mod dsa_link;
pub mod link_error;
pub mod options;
pub mod sdh_ascii;
pub mod sdh_binary;
pub mod sdh_link;
pub mod sdh_types;
pub mod transport;

pub use backend::Sdh2Hand;
pub use link_error::LinkError;
pub use options::{Connection, HardwareArgs, HardwareArgsError, HardwareConfig, Sdh2Settings};
