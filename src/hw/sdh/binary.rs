//! SDH binary frames (fact sheet 2.3): pure encode/decode, CRC16 on RS232 only.
//!
//! Request: `cmd, nb_data_bytes, nb_valid`, then nothing (getter) or 7 x f32 LE (setter),
//! then the CRC (RS232). Response: `cmd, nb_data_bytes, nb_valid, status`, 7 x f32 LE, then
//! the CRC (RS232): 34 bytes with CRC, 32 without.

use crate::hw::crc::crc16;
use thiserror::Error;

/// Number of f32 values in a binary frame.
pub const BINARY_VALUES: usize = 7;
/// Length of a response without CRC.
pub const RESPONSE_LEN_NO_CRC: usize = 4 + 4 * BINARY_VALUES;
/// Length of a response with CRC.
pub const RESPONSE_LEN_CRC: usize = RESPONSE_LEN_NO_CRC + 2;
/// Longest request (setter with CRC).
pub const MAX_REQUEST_LEN: usize = 3 + 4 * BINARY_VALUES + 2;

/// The commands the library sends in binary (all others stay ASCII).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BinaryCommand {
    /// Target velocities, deg/s.
    V = 128,
    /// Actual velocities, deg/s.
    Vel = 129,
    /// Reference velocities.
    Rvel = 130,
    /// Actual angles, deg.
    Pos = 131,
    /// Axis states.
    State = 132,
    /// Target angles, deg.
    P = 133,
    /// Target accelerations, deg/s^2.
    A = 134,
    /// Set target angles, reply actual angles.
    Tpap = 139,
    /// Set target velocities, reply actual velocities.
    Tvav = 140,
    /// Motor current limit for moves, A.
    Ilim = 163,
    /// Axis enable (0 or 1 per axis).
    Power = 164,
}

impl BinaryCommand {
    /// All binary commands.
    pub const ALL: [BinaryCommand; 11] = [
        BinaryCommand::V,
        BinaryCommand::Vel,
        BinaryCommand::Rvel,
        BinaryCommand::Pos,
        BinaryCommand::State,
        BinaryCommand::P,
        BinaryCommand::A,
        BinaryCommand::Tpap,
        BinaryCommand::Tvav,
        BinaryCommand::Ilim,
        BinaryCommand::Power,
    ];

    /// The command byte.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The command for a byte, if it is one of the binary commands.
    pub fn from_code(code: u8) -> Option<BinaryCommand> {
        Self::ALL.into_iter().find(|c| c.code() == code)
    }

    /// The ASCII name of the same command.
    pub const fn name(self) -> &'static str {
        match self {
            BinaryCommand::V => "v",
            BinaryCommand::Vel => "vel",
            BinaryCommand::Rvel => "rvel",
            BinaryCommand::Pos => "pos",
            BinaryCommand::State => "state",
            BinaryCommand::P => "p",
            BinaryCommand::A => "a",
            BinaryCommand::Tpap => "tpap",
            BinaryCommand::Tvav => "tvav",
            BinaryCommand::Ilim => "ilim",
            BinaryCommand::Power => "power",
        }
    }
}

/// A decoded binary request (what the firmware, or the emulator, receives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinaryRequest {
    /// The command.
    pub command: BinaryCommand,
    /// The 7 parameters of a setter, `None` for a getter.
    pub params: Option<[f32; BINARY_VALUES]>,
}

/// A decoded binary response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinaryResponse {
    /// The command echoed.
    pub command: BinaryCommand,
    /// The return code (0 = success, section 2.4).
    pub status: u8,
    /// The 7 values.
    pub values: [f32; BINARY_VALUES],
}

/// A malformed binary frame.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum SdhBinaryError {
    /// Fewer bytes than the frame needs.
    #[error("binary frame truncated: need {needed} bytes, have {have}")]
    Truncated {
        /// Bytes needed.
        needed: usize,
        /// Bytes present.
        have: usize,
    },
    /// The first byte is not a known binary command.
    #[error("byte 0x{code:02x} is not a binary SDH command")]
    UnknownCommand {
        /// The byte.
        code: u8,
    },
    /// The length byte does not match the frame shape.
    #[error("binary frame length byte {got} is invalid (expected {expected})")]
    BadLength {
        /// What the shape requires.
        expected: u8,
        /// What was received.
        got: u8,
    },
    /// The valid-parameter count is neither 0 nor 7.
    #[error("binary frame declares {got} valid parameters (0 or 7 allowed)")]
    BadValidCount {
        /// What was received.
        got: u8,
    },
    /// CRC mismatch.
    #[error("binary frame CRC mismatch: computed 0x{computed:04x}, received 0x{received:04x}")]
    Crc {
        /// CRC over the received bytes.
        computed: u16,
        /// CRC in the frame.
        received: u16,
    },
}

fn push_values(out: &mut Vec<u8>, values: &[f32; BINARY_VALUES]) {
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

fn read_values(bytes: &[u8]) -> [f32; BINARY_VALUES] {
    std::array::from_fn(|i| {
        let o = 4 * i;
        match bytes.get(o..o + 4) {
            Some(&[a, b, c, d]) => f32::from_le_bytes([a, b, c, d]),
            _ => f32::NAN,
        }
    })
}

fn push_crc(out: &mut Vec<u8>) {
    let crc = crc16(out);
    out.extend_from_slice(&crc.to_le_bytes());
}

fn check_crc(frame: &[u8]) -> Result<(), SdhBinaryError> {
    let (body, tail) = frame.split_at(frame.len().saturating_sub(2));
    let received = match tail {
        &[lo, hi] => u16::from_le_bytes([lo, hi]),
        _ => {
            return Err(SdhBinaryError::Truncated {
                needed: 2,
                have: tail.len(),
            });
        }
    };
    let computed = crc16(body);
    if computed == received {
        Ok(())
    } else {
        Err(SdhBinaryError::Crc { computed, received })
    }
}

/// Encode a request: a getter when `params` is `None`, else a setter with all 7 values.
pub fn encode_request(
    command: BinaryCommand,
    params: Option<&[f32; BINARY_VALUES]>,
    crc: bool,
) -> Vec<u8> {
    let data_len =
        1 + if params.is_some() {
            4 * BINARY_VALUES
        } else {
            0
        } + if crc { 2 } else { 0 };
    let mut out = Vec::with_capacity(2 + data_len);
    out.push(command.code());
    out.push(data_len as u8);
    out.push(if params.is_some() {
        BINARY_VALUES as u8
    } else {
        0
    });
    if let Some(p) = params {
        push_values(&mut out, p);
    }
    if crc {
        push_crc(&mut out);
    }
    out
}

/// Total length of the request that starts with `header = [cmd, nb_data_bytes]`.
pub fn request_len(nb_data_bytes: u8) -> usize {
    2 + usize::from(nb_data_bytes)
}

/// Decode one complete request frame (`bytes` must hold exactly one frame).
pub fn decode_request(bytes: &[u8], crc: bool) -> Result<BinaryRequest, SdhBinaryError> {
    let &[code, nb, valid, ..] = bytes else {
        return Err(SdhBinaryError::Truncated {
            needed: 3,
            have: bytes.len(),
        });
    };
    let command = BinaryCommand::from_code(code).ok_or(SdhBinaryError::UnknownCommand { code })?;
    let has_params = match valid {
        0 => false,
        7 => true,
        got => return Err(SdhBinaryError::BadValidCount { got }),
    };
    let expected = (1 + if has_params { 28 } else { 0 } + if crc { 2 } else { 0 }) as u8;
    if nb != expected {
        return Err(SdhBinaryError::BadLength { expected, got: nb });
    }
    let needed = request_len(nb);
    if bytes.len() < needed {
        return Err(SdhBinaryError::Truncated {
            needed,
            have: bytes.len(),
        });
    }
    let frame = &bytes[..needed];
    if crc {
        check_crc(frame)?;
    }
    let params = has_params.then(|| read_values(&frame[3..]));
    Ok(BinaryRequest { command, params })
}

/// Encode a response (what the firmware sends).
pub fn encode_response(
    command: BinaryCommand,
    status: u8,
    values: &[f32; BINARY_VALUES],
    crc: bool,
) -> Vec<u8> {
    let data_len = 2 + 4 * BINARY_VALUES + if crc { 2 } else { 0 };
    let mut out = Vec::with_capacity(2 + data_len);
    out.extend_from_slice(&[command.code(), data_len as u8, BINARY_VALUES as u8, status]);
    push_values(&mut out, values);
    if crc {
        push_crc(&mut out);
    }
    out
}

/// Expected response length for a link with or without CRC.
pub const fn response_len(crc: bool) -> usize {
    if crc {
        RESPONSE_LEN_CRC
    } else {
        RESPONSE_LEN_NO_CRC
    }
}

/// Decode one response of exactly [`response_len`] bytes.
pub fn decode_response(bytes: &[u8], crc: bool) -> Result<BinaryResponse, SdhBinaryError> {
    let needed = response_len(crc);
    if bytes.len() < needed {
        return Err(SdhBinaryError::Truncated {
            needed,
            have: bytes.len(),
        });
    }
    let frame = &bytes[..needed];
    let command = BinaryCommand::from_code(frame[0])
        .ok_or(SdhBinaryError::UnknownCommand { code: frame[0] })?;
    let expected = (needed - 2) as u8;
    if frame[1] != expected {
        return Err(SdhBinaryError::BadLength {
            expected,
            got: frame[1],
        });
    }
    if crc {
        check_crc(frame)?;
    }
    Ok(BinaryResponse {
        command,
        status: frame[3],
        values: read_values(&frame[4..]),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::test_hex::hex;

    #[test]
    fn pos_getter_golden_vectors() {
        assert_eq!(
            encode_request(BinaryCommand::Pos, None, true),
            hex("83 03 00 dc 1e")
        );
        assert_eq!(
            encode_request(BinaryCommand::Pos, None, false),
            hex("83 01 00")
        );
    }

    #[test]
    fn p_setter_golden_vector() {
        let v = [0.0, -10.0, 10.0, -10.0, 10.0, -10.0, 10.0];
        let want =
            hex("85 1f 07 00000000 000020c1 00002041 000020c1 00002041 000020c1 00002041 c5 00");
        assert_eq!(encode_request(BinaryCommand::P, Some(&v), true), want);
        let back = decode_request(&want, true);
        assert_eq!(
            back,
            Ok(BinaryRequest {
                command: BinaryCommand::P,
                params: Some(v)
            })
        );
    }

    #[test]
    fn power_setter_ends_with_fb8f() {
        let f = encode_request(BinaryCommand::Power, Some(&[1.0; 7]), true);
        assert_eq!(&f[f.len() - 2..], &[0xfb, 0x8f]);
    }

    #[test]
    fn pos_response_golden_vector() {
        let want =
            hex("83 20 07 00 00002041 0000a0c0 0000a040 00000000 00000000 00000000 00000000 92 c9");
        let v = [10.0, -5.0, 5.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(encode_response(BinaryCommand::Pos, 0, &v, true), want);
        assert_eq!(
            decode_response(&want, true),
            Ok(BinaryResponse {
                command: BinaryCommand::Pos,
                status: 0,
                values: v
            })
        );
        assert_eq!(encode_response(BinaryCommand::Pos, 0, &v, false).len(), 32);
    }

    #[test]
    fn crc_mismatch_is_detected() {
        let mut f = encode_response(BinaryCommand::Pos, 0, &[1.0; 7], true);
        f[6] ^= 0x10;
        assert!(matches!(
            decode_response(&f, true),
            Err(SdhBinaryError::Crc { .. })
        ));
    }
}
