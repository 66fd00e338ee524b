//! The virtual tactile controller (DSACON32m): boot delay with `ESC[5n` noise, info
//! queries, acknowledgements, stop / single-frame / push mode, raw and RLE frames.

use crate::hw::dsa::frame::{encode_frame_raw, encode_frame_rle};
use crate::hw::dsa::info::{ControllerInfo, MatrixInfo, SensorInfo};
use crate::hw::dsa::packet::{self, Acquisition, DsaPacket, ids};
use crate::tactile::{MATRIX_COUNT, Matrix, MatrixLayout, TEXEL_MM, TactileFrame};

/// The VT100 "test presence" query the controller sends while booting.
pub const PRESENCE_QUERY: [u8; 4] = [0x1b, 0x5b, 0x35, 0x6e];
/// Push-mode frame period (the device goes "as fast as possible": about 30 fps).
pub const PUSH_PERIOD_S: f64 = 1.0 / 30.0;
/// Firmware "R" number reported.
pub const DSA_FIRMWARE_R: u16 = 288;

/// Acquisition state of one tactile connection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DsaMode {
    /// Current mode.
    pub mode: Acquisition,
    /// Frames run-length encoded.
    pub rle: bool,
}

impl Default for DsaMode {
    fn default() -> Self {
        DsaMode {
            mode: Acquisition::Stop,
            rle: false,
        }
    }
}

/// The controller info the virtual DSACON32m reports (18 bytes on the wire).
pub fn controller_info() -> ControllerInfo {
    ControllerInfo {
        error_code: 0,
        serial_no: 4242,
        hw_version: 1,
        sw_version: DSA_FIRMWARE_R,
        status_flags: 0,
        feature_flags: 0,
        senscon_type: 1,
        active_interface: 1,
        can_baudrate: 1_000_000,
        can_id: 0x42,
    }
}

/// The matrix info of matrix `m`.
pub fn matrix_info(m: &MatrixLayout) -> MatrixInfo {
    MatrixInfo {
        error_code: 0,
        texel_width_mm: TEXEL_MM as f32,
        texel_height_mm: TEXEL_MM as f32,
        cells_x: 6,
        cells_y: m.cells_y as u16,
        uid: [0, 0, 0, 0, 0, m.matrix.index() as u8],
        reserved: [0; 2],
        hw_revision: 1,
        matrix_center_xyz: [0.0; 3],
        matrix_theta_xyz: [0.0; 3],
        fullscale: 4095.0,
        feature_flags: 0,
    }
}

/// Static mask bytes of matrix `m` (bit k of byte k/8 = cell k, LSB first).
pub fn static_mask(m: &MatrixLayout) -> Vec<u8> {
    let mut out = vec![0u8; m.cells().div_ceil(8)];
    for k in 0..m.cells() {
        if m.is_active(k / 6, k % 6) {
            out[k / 8] |= 1 << (k % 8);
        }
    }
    out
}

/// Zero the cells outside the factory mask, as the device reports them.
pub fn apply_static_mask(frame: &mut TactileFrame) {
    for m in MatrixLayout::all() {
        for (k, c) in frame.matrix_mut(&m).iter_mut().enumerate() {
            if !m.is_active(k / 6, k % 6) {
                *c = 0;
            }
        }
    }
}

/// Encode a frame packet in the connection's format.
pub fn frame_packet(frame: &TactileFrame, rle: bool) -> Vec<u8> {
    let payload = if rle {
        encode_frame_rle(frame)
    } else {
        encode_frame_raw(frame)
    };
    packet::encode_packet(ids::FRAME, &payload)
}

/// Reply to one request packet; updates the acquisition mode. `ack_error` replaces the ack's
/// error code (fault injection). Returns `None` for packets the device does not answer.
pub fn handle_packet(p: &DsaPacket, mode: &mut DsaMode, ack_error: u16) -> Option<Vec<u8>> {
    let ack = |id: u8| Some(packet::encode_packet(id, &packet::encode_ack(ack_error)));
    match p.id {
        ids::CONTROLLER_INFO => Some(packet::encode_packet(p.id, &controller_info().encode())),
        ids::SENSOR_INFO => {
            let s = SensorInfo {
                nb_matrices: MATRIX_COUNT as u16,
                serial_no: 4242,
                hw_revision: 1,
                ..Default::default()
            };
            Some(packet::encode_packet(p.id, &s.encode()))
        }
        ids::MATRIX_INFO => {
            let m = p
                .payload
                .first()
                .and_then(|&i| Matrix::from_index(usize::from(i)))
                .map(Matrix::layout);
            match m {
                Some(m) => Some(packet::encode_packet(p.id, &matrix_info(&m).encode())),
                None => Some(packet::encode_packet(
                    p.id,
                    &MatrixInfo {
                        error_code: 26,
                        ..Default::default()
                    }
                    .encode(),
                )),
            }
        }
        ids::MATRIX_MASK => {
            let m = p
                .payload
                .get(1)
                .and_then(|&i| Matrix::from_index(usize::from(i)))
                .map(Matrix::layout);
            let mut out = packet::encode_ack(if m.is_some() { ack_error } else { 26 });
            if let Some(m) = m {
                out.extend(static_mask(&m));
            }
            Some(packet::encode_packet(p.id, &out))
        }
        ids::ACQUISITION => match packet::decode_acquisition(&p.payload) {
            Ok((m, rle)) => {
                if ack_error == 0 {
                    *mode = DsaMode { mode: m, rle };
                }
                ack(p.id)
            }
            Err(_) => Some(packet::encode_packet(p.id, &packet::encode_ack(5))),
        },
        ids::SET_SENSITIVITY | ids::SET_THRESHOLD => {
            // Persistent writes never get a reply (firmware bug, gotcha 11).
            if p.payload.first().is_some_and(|f| f & 0x80 != 0) {
                None
            } else {
                ack(p.id)
            }
        }
        ids::GET_SENSITIVITY => {
            let mut out = packet::encode_ack(ack_error);
            out.push(0b10);
            out.extend_from_slice(&0.5f32.to_le_bytes());
            out.extend_from_slice(&0.5f32.to_le_bytes());
            Some(packet::encode_packet(p.id, &out))
        }
        ids::GET_THRESHOLD => {
            let distal = p.payload.first().is_some_and(|m| m % 2 == 1);
            let mut out = packet::encode_ack(ack_error);
            out.extend_from_slice(&(if distal { 300u16 } else { 150 }).to_le_bytes());
            Some(packet::encode_packet(p.id, &out))
        }
        other => Some(packet::encode_packet(other, &packet::encode_ack(4))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::dsa::packet::PacketParser;

    #[test]
    fn distal_mask_has_68_active_cells() {
        let d = Matrix::F1Distal.layout();
        let bits: u32 = static_mask(&d).iter().map(|b| b.count_ones()).sum();
        assert_eq!(bits, 68);
        // row 0 = 011110
        assert_eq!(static_mask(&d)[0] & 0x3F, 0b011110);
    }

    #[test]
    fn acquisition_command_sets_mode_and_acks() {
        let mut mode = DsaMode::default();
        let req = DsaPacket {
            id: ids::ACQUISITION,
            payload: packet::encode_acquisition(Acquisition::Push { framerate: 30 }, true),
        };
        let reply = handle_packet(&req, &mut mode, 0).unwrap_or_default();
        assert_eq!(
            mode,
            DsaMode {
                mode: Acquisition::Push { framerate: 30 },
                rle: true
            }
        );
        let mut p = PacketParser::new();
        p.push(&reply);
        assert_eq!(
            p.next_packet(),
            Some(Ok(DsaPacket {
                id: ids::ACQUISITION,
                payload: vec![0, 0]
            }))
        );
    }

    #[test]
    fn persistent_threshold_write_gets_no_reply() {
        let mut mode = DsaMode::default();
        let req = DsaPacket {
            id: ids::SET_THRESHOLD,
            payload: vec![0x80, 1, 44, 1],
        };
        assert_eq!(handle_packet(&req, &mut mode, 0), None);
    }
}
