//! The real SDH2: transports, pure protocol codecs, typed link layers, and [`Sdh2Hand`],
//! the hardware implementation of the backend trait.
//!
//! Two rooms, one per controller in the hand, over shared parts (fact sheet `sdh2-hardware.md`):
//! - [`sdh`]: the joint controller: [`sdh::ascii`] lines, [`sdh::binary`] frames,
//!   [`sdh::types`] (axis states, controller kinds, velocity profiles) and [`sdh::link`].
//! - [`dsa`]: the DSACON32m tactile controller: [`dsa::packet`] framing, [`dsa::frame`]
//!   (raw/RLE frames), [`dsa::info`] and [`dsa::link`].
//! - shared: [`transport`] (bytes with read timeouts: RS232 (115200 8N1, raw, no flow
//!   control), TCP (TCP_NODELAY), pseudo-terminals; SDH binary frames carry a CRC on serial
//!   links only), [`crc`] and [`link_error`].
//!
//! Layers, bottom up: transport; pure codecs (`crc`, `sdh::ascii`, `sdh::binary`,
//! `dsa::packet`, `dsa::frame`, `dsa::info`; no I/O, property-tested on arbitrary bytes); the
//! links `sdh::link` and `dsa::link` (typed commands with timeouts, 3 attempts and re-sync,
//! frame interleaving in push mode, newest-frame draining, tactile reconnect); then
//! [`backend`]: [`Sdh2Hand`] (connect sequence, `tpap` + `m` per cycle, stop + power off on
//! `stop()` and on drop). Time is the device's: `advance` also waits for the tactile
//! controller's clock (frame timestamps), and a cycle whose joints read still gets a frame
//! captured after they were read, so a lagging device slows the loop instead of changing
//! what the controller sees.
//!
//! On the real hand: `sdh2 run SCENARIO --backend sdh2 --port /dev/ttyUSB0 --tactile-port
//! /dev/ttyUSB1` (RS232) or `--tcp 192.168.1.42` (Ethernet; `--sdh-port 23 --dsa-port 13000`
//! are the defaults). Against the virtual hand, start `sdh2 emulate --sdh-port N --dsa-port M`
//! and pass `--tcp 127.0.0.1 --sdh-port N --dsa-port M`.

pub mod backend;
pub mod crc;
pub mod dsa;
pub mod link_error;
pub mod options;
pub mod sdh;
pub mod transport;

pub use backend::Sdh2Hand;
pub use link_error::LinkError;
pub use options::{
    Connection, HardwareConfig, HardwareOption, HardwareOptions, HardwareOptionsError, Sdh2Settings,
};

/// Byte vectors of the fact sheet, written as hex with any separators.
#[cfg(test)]
mod test_hex {
    pub fn hex(s: &str) -> Vec<u8> {
        let s: String = s.chars().filter(|c| c.is_ascii_hexdigit()).collect();
        (0..s.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap_or(0))
            .collect()
    }
}
