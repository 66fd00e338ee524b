//! DSACON32m packet framing (fact sheet 3.1): preamble `AA AA AA`, id, u16 LE size, payload,
//! CRC16 (only when size > 0). An incremental parser with preamble search and bounded memory.

use crate::hw::crc::crc16;
use thiserror::Error;

/// The three preamble bytes.
pub const PREAMBLE: [u8; 3] = [0xAA; 3];
/// How many bytes the receiver scans for a preamble before it reports an error.
pub const MAX_PREAMBLE_SEARCH: usize = 988;
/// Largest payload accepted (a raw SDH2 frame has 977 bytes).
pub const MAX_PAYLOAD: usize = 2048;
/// Most bytes the parser ever buffers.
const MAX_BUFFER: usize = 4 * (MAX_PAYLOAD + 8);

/// Packet ids used by the SDH2 library.
pub mod ids {
    /// Full frame (device to host).
    pub const FRAME: u8 = 0x00;
    /// Query controller configuration.
    pub const CONTROLLER_INFO: u8 = 0x01;
    /// Query sensor configuration.
    pub const SENSOR_INFO: u8 = 0x02;
    /// Configure data acquisition.
    pub const ACQUISITION: u8 = 0x03;
    /// Read a matrix mask.
    pub const MATRIX_MASK: u8 = 0x04;
    /// Query matrix configuration.
    pub const MATRIX_INFO: u8 = 0x0B;
    /// Adjust matrix sensitivity.
    pub const SET_SENSITIVITY: u8 = 0x0F;
    /// Get sensitivity adjustment info.
    pub const GET_SENSITIVITY: u8 = 0x12;
    /// Set matrix threshold.
    pub const SET_THRESHOLD: u8 = 0x13;
    /// Get matrix threshold.
    pub const GET_THRESHOLD: u8 = 0x14;
}

/// One DSA packet.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DsaPacket {
    /// Packet id.
    pub id: u8,
    /// Payload bytes.
    pub payload: Vec<u8>,
}

/// A framing error; the parser has already resynchronised past it.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum DsaError {
    /// No preamble in the scanned bytes.
    #[error("no DSA preamble in {scanned} bytes")]
    NoPreamble {
        /// Bytes discarded.
        scanned: usize,
    },
    /// A size field above [`MAX_PAYLOAD`].
    #[error("DSA packet 0x{id:02x} declares {size} payload bytes (at most {MAX_PAYLOAD})")]
    BadSize {
        /// Packet id.
        id: u8,
        /// Declared size.
        size: usize,
    },
    /// CRC mismatch.
    #[error(
        "DSA packet 0x{id:02x} CRC mismatch: computed 0x{computed:04x}, received 0x{received:04x}"
    )]
    Crc {
        /// Packet id.
        id: u8,
        /// Computed over the received bytes.
        computed: u16,
        /// In the packet.
        received: u16,
    },
    /// A payload shorter than its structure.
    #[error("DSA payload for {what} is {got} bytes, need {need}")]
    ShortPayload {
        /// Which structure.
        what: &'static str,
        /// Bytes needed.
        need: usize,
        /// Bytes present.
        got: usize,
    },
}

/// Bytes of one packet, CRC appended when the payload is not empty.
pub fn encode_packet(id: u8, payload: &[u8]) -> Vec<u8> {
    let size = payload.len().min(usize::from(u16::MAX)) as u16;
    let mut out = Vec::with_capacity(8 + payload.len());
    out.extend_from_slice(&PREAMBLE);
    out.push(id);
    out.extend_from_slice(&size.to_le_bytes());
    out.extend_from_slice(&payload[..usize::from(size)]);
    if size > 0 {
        let crc = crc16(&out[3..]);
        out.extend_from_slice(&crc.to_le_bytes());
    }
    out
}

/// Payload of an acknowledgement: the error code (0 = success).
pub fn encode_ack(error_code: u16) -> Vec<u8> {
    error_code.to_le_bytes().to_vec()
}

/// Error code of an acknowledgement payload.
pub fn decode_ack(payload: &[u8]) -> Result<u16, DsaError> {
    match payload {
        &[lo, hi, ..] => Ok(u16::from_le_bytes([lo, hi])),
        _ => Err(DsaError::ShortPayload {
            what: "acknowledgement",
            need: 2,
            got: payload.len(),
        }),
    }
}

/// Acquisition modes of packet 0x03 as the library uses them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Acquisition {
    /// Acquisition off, framerate 0.
    Stop,
    /// Acquisition on, framerate 0: one frame.
    Single,
    /// Acquisition on, framerate > 0: push mode.
    Push {
        /// Requested frames per second (the device goes as fast as it can).
        framerate: u16,
    },
}

/// Payload of a configure-acquisition packet (0x03).
pub fn encode_acquisition(mode: Acquisition, rle: bool) -> Vec<u8> {
    let (on, rate) = match mode {
        Acquisition::Stop => (false, 0),
        Acquisition::Single => (true, 0),
        Acquisition::Push { framerate } => (true, framerate.max(1)),
    };
    let flags = (if on { 0x80 } else { 0 }) | u8::from(rle);
    let mut p = vec![flags];
    p.extend_from_slice(&rate.to_le_bytes());
    p
}

/// Mode and RLE flag of a configure-acquisition payload.
pub fn decode_acquisition(payload: &[u8]) -> Result<(Acquisition, bool), DsaError> {
    let &[flags, lo, hi, ..] = payload else {
        return Err(DsaError::ShortPayload {
            what: "acquisition",
            need: 3,
            got: payload.len(),
        });
    };
    let rate = u16::from_le_bytes([lo, hi]);
    let mode = match (flags & 0x80 != 0, rate) {
        (false, _) => Acquisition::Stop,
        (true, 0) => Acquisition::Single,
        (true, framerate) => Acquisition::Push { framerate },
    };
    Ok((mode, flags & 1 != 0))
}

/// Incremental packet parser: feed bytes, take packets. Memory stays bounded whatever comes.
#[derive(Debug, Default, Clone)]
pub struct PacketParser {
    buf: Vec<u8>,
    discarded: usize,
}

impl PacketParser {
    /// An empty parser.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feed received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
        if self.buf.len() > MAX_BUFFER {
            let excess = self.buf.len() - MAX_BUFFER;
            self.buf.drain(..excess);
            self.discarded += excess;
        }
    }

    /// Bytes currently buffered.
    pub fn buffered(&self) -> usize {
        self.buf.len()
    }

    /// Forget everything buffered.
    pub fn clear(&mut self) {
        self.buf.clear();
        self.discarded = 0;
    }

    fn discard(&mut self, n: usize) {
        self.buf.drain(..n);
        self.discarded += n;
    }

    /// The next complete packet, an error (after which parsing resumes), or `None` when more
    /// bytes are needed.
    pub fn next_packet(&mut self) -> Option<Result<DsaPacket, DsaError>> {
        let start = self.buf.windows(3).position(|w| w == PREAMBLE);
        let Some(start) = start else {
            let keep = self
                .buf
                .iter()
                .rev()
                .take(2)
                .take_while(|&&b| b == 0xAA)
                .count();
            let n = self.buf.len() - keep;
            self.discard(n);
            if self.discarded > MAX_PREAMBLE_SEARCH {
                let scanned = std::mem::take(&mut self.discarded);
                return Some(Err(DsaError::NoPreamble { scanned }));
            }
            return None;
        };
        self.discard(start);
        let &[_, _, _, id, lo, hi, ..] = self.buf.as_slice() else {
            return None;
        };
        let size = usize::from(u16::from_le_bytes([lo, hi]));
        if size > MAX_PAYLOAD {
            self.discard(1);
            return Some(Err(DsaError::BadSize { id, size }));
        }
        let total = 6 + size + if size > 0 { 2 } else { 0 };
        if self.buf.len() < total {
            return None;
        }
        if size > 0 {
            let computed = crc16(&self.buf[3..6 + size]);
            let received = u16::from_le_bytes([self.buf[6 + size], self.buf[7 + size]]);
            if computed != received {
                self.discard(1);
                return Some(Err(DsaError::Crc {
                    id,
                    computed,
                    received,
                }));
            }
        }
        let payload = self.buf[6..6 + size].to_vec();
        self.buf.drain(..total);
        self.discarded = 0;
        Some(Ok(DsaPacket { id, payload }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::test_hex::hex;

    #[test]
    fn set_framerate_golden_vectors() {
        let push = encode_packet(
            ids::ACQUISITION,
            &encode_acquisition(Acquisition::Push { framerate: 1 }, true),
        );
        assert_eq!(push, hex("aa aa aa 03 03 00 81 01 00 7c 5c"));
        let stop = encode_packet(
            ids::ACQUISITION,
            &encode_acquisition(Acquisition::Stop, true),
        );
        assert_eq!(stop, hex("aa aa aa 03 03 00 01 00 00 2f 6a"));
        let single = encode_packet(
            ids::ACQUISITION,
            &encode_acquisition(Acquisition::Single, true),
        );
        assert_eq!(single, hex("aa aa aa 03 03 00 81 00 00 2f 68"));
        assert_eq!(
            encode_packet(ids::ACQUISITION, &encode_ack(0)),
            hex("aa aa aa 03 02 00 00 00 4b b9")
        );
        assert_eq!(
            encode_packet(ids::MATRIX_INFO, &[0]),
            hex("aa aa aa 0b 01 00 00 cb fb")
        );
        assert_eq!(
            encode_packet(ids::CONTROLLER_INFO, &[]),
            hex("aa aa aa 01 00 00")
        );
    }

    #[test]
    fn parser_skips_noise_and_finds_interleaved_packets() {
        let mut bytes = vec![0x1b, 0x5b, 0x35, 0x6e, 0xAA, 0x00];
        bytes.extend(encode_packet(ids::FRAME, &[1, 2, 3]));
        bytes.extend(encode_packet(ids::ACQUISITION, &encode_ack(0)));
        let mut p = PacketParser::new();
        // byte by byte, as a slow link delivers them
        let mut got = Vec::new();
        for b in bytes {
            p.push(&[b]);
            while let Some(r) = p.next_packet() {
                got.push(r);
            }
        }
        assert_eq!(
            got,
            vec![
                Ok(DsaPacket {
                    id: ids::FRAME,
                    payload: vec![1, 2, 3]
                }),
                Ok(DsaPacket {
                    id: ids::ACQUISITION,
                    payload: vec![0, 0]
                }),
            ]
        );
        assert_eq!(
            decode_ack(
                &got[1]
                    .as_ref()
                    .map(|p| p.payload.clone())
                    .unwrap_or_default()
            ),
            Ok(0)
        );
    }

    #[test]
    fn crc_error_is_reported_and_parsing_resumes() {
        let mut bad = encode_packet(ids::FRAME, &[9, 9, 9]);
        let n = bad.len();
        bad[n - 1] ^= 0xFF;
        let mut p = PacketParser::new();
        p.push(&bad);
        p.push(&encode_packet(ids::SENSOR_INFO, &[]));
        assert!(matches!(
            p.next_packet(),
            Some(Err(DsaError::Crc { id: 0, .. }))
        ));
        assert_eq!(
            p.next_packet(),
            Some(Ok(DsaPacket {
                id: ids::SENSOR_INFO,
                payload: vec![]
            }))
        );
        assert_eq!(p.next_packet(), None);
    }

    #[test]
    fn long_garbage_reports_missing_preamble() {
        let mut p = PacketParser::new();
        p.push(&[0x55; 2000]);
        assert!(matches!(
            p.next_packet(),
            Some(Err(DsaError::NoPreamble { .. }))
        ));
        assert!(p.buffered() <= 2);
    }

    #[test]
    fn acquisition_round_trip() {
        for mode in [
            Acquisition::Stop,
            Acquisition::Single,
            Acquisition::Push { framerate: 30 },
        ] {
            for rle in [false, true] {
                assert_eq!(
                    decode_acquisition(&encode_acquisition(mode, rle)),
                    Ok((mode, rle))
                );
            }
        }
    }
}
