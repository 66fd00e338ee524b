//! DSACON32m full-frame payloads (fact sheet 3.4): timestamp, flags, raw or RLE cells.
//!
//! RLE units are u16 LE: the low 12 bits are the value, the high 4 bits the repeat count
//! (1..=15). The decoded count must equal the frame's cell count.

use crate::tactile::{CELLS_PER_FRAME, MAX_VALUE, TactileFrame};
use thiserror::Error;

/// Bytes before the cells: timestamp u32 + flags u8.
pub const FRAME_HEADER_LEN: usize = 5;
/// Payload length of a raw SDH2 frame.
pub const RAW_FRAME_PAYLOAD_LEN: usize = FRAME_HEADER_LEN + 2 * CELLS_PER_FRAME;

/// A frame payload that does not decode to 486 cells.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum DsaFrameError {
    /// Shorter than the header.
    #[error("frame payload of {got} bytes is shorter than its 5-byte header")]
    NoHeader {
        /// Bytes present.
        got: usize,
    },
    /// A raw frame of the wrong length.
    #[error("raw frame carries {got} cell bytes, expected {expected}")]
    RawLength {
        /// Expected bytes.
        expected: usize,
        /// Received bytes.
        got: usize,
    },
    /// RLE data decoding to the wrong number of cells.
    #[error("RLE frame decodes to {got} cells, expected {expected}")]
    RleCount {
        /// Expected cells.
        expected: usize,
        /// Decoded so far (may stop early when the data overflows).
        got: usize,
    },
    /// An RLE unit with repeat count 0 or an odd trailing byte.
    #[error("RLE frame is malformed at byte {offset}")]
    RleMalformed {
        /// Byte offset in the payload.
        offset: usize,
    },
}

/// Decode a frame payload (packet id 0x00) into a [`TactileFrame`].
pub fn decode_frame(payload: &[u8]) -> Result<TactileFrame, DsaFrameError> {
    let &[t0, t1, t2, t3, flags, ..] = payload else {
        return Err(DsaFrameError::NoHeader { got: payload.len() });
    };
    let timestamp_ms = u32::from_le_bytes([t0, t1, t2, t3]);
    let data = &payload[FRAME_HEADER_LEN..];
    let mut frame = TactileFrame {
        timestamp_ms,
        cells: [0; CELLS_PER_FRAME],
    };
    if flags & 1 == 0 {
        if data.len() != 2 * CELLS_PER_FRAME {
            return Err(DsaFrameError::RawLength {
                expected: 2 * CELLS_PER_FRAME,
                got: data.len(),
            });
        }
        for (cell, pair) in frame.cells.iter_mut().zip(data.chunks_exact(2)) {
            *cell = u16::from_le_bytes([pair[0], pair[1]]) & MAX_VALUE;
        }
        return Ok(frame);
    }
    if !data.len().is_multiple_of(2) {
        return Err(DsaFrameError::RleMalformed {
            offset: payload.len() - 1,
        });
    }
    let mut n = 0usize;
    for (k, pair) in data.chunks_exact(2).enumerate() {
        let unit = u16::from_le_bytes([pair[0], pair[1]]);
        let count = usize::from(unit >> 12);
        if count == 0 {
            return Err(DsaFrameError::RleMalformed {
                offset: FRAME_HEADER_LEN + 2 * k,
            });
        }
        let end = n + count;
        if end > CELLS_PER_FRAME {
            return Err(DsaFrameError::RleCount {
                expected: CELLS_PER_FRAME,
                got: end,
            });
        }
        frame.cells[n..end].fill(unit & MAX_VALUE);
        n = end;
    }
    if n != CELLS_PER_FRAME {
        return Err(DsaFrameError::RleCount {
            expected: CELLS_PER_FRAME,
            got: n,
        });
    }
    Ok(frame)
}

fn header(frame: &TactileFrame, rle: bool) -> Vec<u8> {
    let mut out = Vec::with_capacity(RAW_FRAME_PAYLOAD_LEN);
    out.extend_from_slice(&frame.timestamp_ms.to_le_bytes());
    out.push(u8::from(rle));
    out
}

/// Encode a raw (non-RLE) frame payload: 977 bytes.
pub fn encode_frame_raw(frame: &TactileFrame) -> Vec<u8> {
    let mut out = header(frame, false);
    for &v in &frame.cells {
        out.extend_from_slice(&(v & MAX_VALUE).to_le_bytes());
    }
    out
}

/// Encode an RLE frame payload (runs of up to 15 equal values per unit).
pub fn encode_frame_rle(frame: &TactileFrame) -> Vec<u8> {
    let mut out = header(frame, true);
    let mut i = 0;
    while i < CELLS_PER_FRAME {
        let v = frame.cells[i] & MAX_VALUE;
        let mut run = 1;
        while run < 15 && i + run < CELLS_PER_FRAME && frame.cells[i + run] & MAX_VALUE == v {
            run += 1;
        }
        out.extend_from_slice(&(((run as u16) << 12) | v).to_le_bytes());
        i += run;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::dsa::packet::{encode_packet, ids};

    #[test]
    fn sizes_match_the_fact_sheet() {
        let zero = TactileFrame::default();
        // 985 bytes raw on the wire, 79 for an all-zero RLE frame.
        assert_eq!(
            encode_packet(ids::FRAME, &encode_frame_raw(&zero)).len(),
            985
        );
        let rle = encode_frame_rle(&zero);
        assert_eq!(rle.len(), 71);
        assert_eq!(encode_packet(ids::FRAME, &rle).len(), 79);
    }

    #[test]
    fn raw_and_rle_round_trip() {
        let mut f = TactileFrame {
            timestamp_ms: 123_456,
            cells: [0; CELLS_PER_FRAME],
        };
        for (i, c) in f.cells.iter_mut().enumerate() {
            *c = if (100..140).contains(&i) {
                4095
            } else {
                (i as u16 * 7) % 5
            };
        }
        assert_eq!(decode_frame(&encode_frame_raw(&f)), Ok(f.clone()));
        assert_eq!(decode_frame(&encode_frame_rle(&f)), Ok(f));
    }

    #[test]
    fn hand_built_rle_units_decode() {
        // 32 units of 15 zeros = 480 cells, then one unit "6 x 0x123".
        let mut p = vec![1, 0, 0, 0, 1];
        for _ in 0..32 {
            p.extend_from_slice(&0xF000u16.to_le_bytes());
        }
        p.extend_from_slice(&0x6123u16.to_le_bytes());
        let f = decode_frame(&p);
        assert!(matches!(&f, Ok(f) if f.timestamp_ms == 1 && f.cells[480..] == [0x123; 6]));
        p.extend_from_slice(&0x1001u16.to_le_bytes());
        assert!(matches!(
            decode_frame(&p),
            Err(DsaFrameError::RleCount { got: 487, .. })
        ));
    }
}
