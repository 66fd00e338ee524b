//! A little-endian CDR (XCDR1) encoder, what ROS 2 middlewares put on the wire and rosbag2
//! stores: a 4-byte encapsulation header, then each primitive aligned to its own size
//! (counted from the end of the header), strings as a length with the NUL, then the bytes
//! and the NUL, sequences as a `u32` count and their elements, fixed arrays without a count.

/// Encapsulation header of plain little-endian CDR.
const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Builds one CDR message.
#[derive(Debug, Clone)]
pub struct CdrWriter {
    buf: Vec<u8>,
}

impl Default for CdrWriter {
    fn default() -> Self {
        Self::new()
    }
}

impl CdrWriter {
    /// An empty message (just the encapsulation header).
    pub fn new() -> Self {
        CdrWriter {
            buf: CDR_LE_HEADER.to_vec(),
        }
    }

    fn align(&mut self, n: usize) {
        while !(self.buf.len() - CDR_LE_HEADER.len()).is_multiple_of(n) {
            self.buf.push(0);
        }
    }

    /// A `uint8`.
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    /// A `uint16`.
    pub fn u16(&mut self, v: u16) {
        self.align(2);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// An `int16`.
    pub fn i16(&mut self, v: i16) {
        self.align(2);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `uint32`.
    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// An `int32`.
    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float32`.
    pub fn f32(&mut self, v: f32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `bool`.
    pub fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }

    /// A `string`: length including the NUL, the UTF-8 bytes, the NUL.
    pub fn string(&mut self, s: &str) {
        self.seq_len(s.len() + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    /// The element count that starts a sequence (`T[]`).
    ///
    /// # Panics
    /// Never for the messages of this crate: a count above `u32::MAX` cannot be built in
    /// memory first.
    pub fn seq_len(&mut self, n: usize) {
        self.u32(u32::try_from(n).expect("a sequence fits a u32 count"));
    }

    /// A `float64[]` sequence.
    pub fn f64_seq(&mut self, v: &[f64]) {
        self.seq_len(v.len());
        for &x in v {
            self.f64(x);
        }
    }

    /// An `int16[]` sequence.
    pub fn i16_seq(&mut self, v: &[i16]) {
        self.seq_len(v.len());
        for &x in v {
            self.i16(x);
        }
    }

    /// A `string[]` sequence.
    pub fn string_seq(&mut self, v: &[&str]) {
        self.seq_len(v.len());
        for s in v {
            self.string(s);
        }
    }

    /// Raw bytes of a `uint8[]` sequence.
    pub fn u8_seq(&mut self, v: &[u8]) {
        self.seq_len(v.len());
        self.buf.extend_from_slice(v);
    }

    /// The finished message.
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Golden bytes worked out by hand from the CDR rules (OMG DDS-XTypes 1.3, 7.4.1, XCDR1):
    /// a `uint8`, then a `float64` padded to offset 8, then a string "ab" with its NUL.
    #[test]
    fn alignment_and_strings_follow_the_rules() {
        let mut w = CdrWriter::new();
        w.u8(7);
        w.f64(1.0);
        w.string("ab");
        w.i16(-2);
        let expected: Vec<u8> = [
            vec![0, 1, 0, 0],
            vec![7, 0, 0, 0, 0, 0, 0, 0],
            1.0f64.to_le_bytes().to_vec(),
            vec![3, 0, 0, 0, b'a', b'b', 0],
            vec![0], // the i16 aligned to 2: offset 23 -> 24
            (-2i16).to_le_bytes().to_vec(),
        ]
        .concat();
        assert_eq!(w.into_bytes(), expected);
    }

    #[test]
    fn sequences_carry_a_count() {
        let mut w = CdrWriter::new();
        w.i16_seq(&[1, 2]);
        w.f64_seq(&[0.5]);
        let expected: Vec<u8> = [
            vec![0, 1, 0, 0],
            vec![2, 0, 0, 0, 1, 0, 2, 0],
            vec![1, 0, 0, 0, 0, 0, 0, 0], // count 1, then pad to 8 (offset 12 -> 16)
            0.5f64.to_le_bytes().to_vec(),
        ]
        .concat();
        assert_eq!(w.into_bytes(), expected);
    }
}
