//! DSACON32m info structures (fact sheet 3.3), packed little-endian.

use super::packet::DsaError;

/// Bytes the device sends for the controller info (the struct has 19; the last is dropped).
pub const CONTROLLER_INFO_LEN: usize = 18;
/// Bytes of the sensor info.
pub const SENSOR_INFO_LEN: usize = 12;
/// Bytes of one matrix info.
pub const MATRIX_INFO_LEN: usize = 52;

/// A little-endian cursor that never panics: reads past the end are reported.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        if let Some(s) = self.bytes.get(self.pos..self.pos + N) {
            out.copy_from_slice(s);
        }
        self.pos += N;
        out
    }
    fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }
}

fn need(what: &'static str, payload: &[u8], n: usize) -> Result<(), DsaError> {
    if payload.len() < n {
        Err(DsaError::ShortPayload {
            what,
            need: n,
            got: payload.len(),
        })
    } else {
        Ok(())
    }
}

/// Controller configuration (packet 0x01 reply).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ControllerInfo {
    /// 0 = success.
    pub error_code: u16,
    /// Serial number.
    pub serial_no: u32,
    /// Hardware version.
    pub hw_version: u8,
    /// Firmware "R" number (e.g. 268, 288).
    pub sw_version: u16,
    /// Status flags.
    pub status_flags: u8,
    /// Feature flags.
    pub feature_flags: u8,
    /// Sensor controller type.
    pub senscon_type: u8,
    /// Active interface.
    pub active_interface: u8,
    /// CAN baud rate.
    pub can_baudrate: u32,
    /// CAN id (only its low byte arrives: the device sends 18 of 19 bytes).
    pub can_id: u16,
}

impl ControllerInfo {
    /// Decode 18 (or 19) bytes.
    pub fn decode(p: &[u8]) -> Result<Self, DsaError> {
        need("controller info", p, CONTROLLER_INFO_LEN)?;
        let mut r = Reader { bytes: p, pos: 0 };
        Ok(ControllerInfo {
            error_code: r.u16(),
            serial_no: r.u32(),
            hw_version: r.u8(),
            sw_version: r.u16(),
            status_flags: r.u8(),
            feature_flags: r.u8(),
            senscon_type: r.u8(),
            active_interface: r.u8(),
            can_baudrate: r.u32(),
            can_id: u16::from(r.u8())
                | (u16::from(p.get(CONTROLLER_INFO_LEN).copied().unwrap_or(0)) << 8),
        })
    }

    /// Encode as the device does: 18 bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut o = Vec::with_capacity(CONTROLLER_INFO_LEN);
        o.extend_from_slice(&self.error_code.to_le_bytes());
        o.extend_from_slice(&self.serial_no.to_le_bytes());
        o.push(self.hw_version);
        o.extend_from_slice(&self.sw_version.to_le_bytes());
        o.extend_from_slice(&[
            self.status_flags,
            self.feature_flags,
            self.senscon_type,
            self.active_interface,
        ]);
        o.extend_from_slice(&self.can_baudrate.to_le_bytes());
        o.push(self.can_id.to_le_bytes()[0]);
        o
    }
}

/// Sensor configuration (packet 0x02 reply).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SensorInfo {
    /// 0 = success.
    pub error_code: u16,
    /// Number of matrices (6 on the SDH2).
    pub nb_matrices: u16,
    /// Generator id.
    pub generated_by: u16,
    /// Hardware revision.
    pub hw_revision: u8,
    /// Serial number.
    pub serial_no: u32,
    /// Feature flags.
    pub feature_flags: u8,
}

impl SensorInfo {
    /// Decode 12 bytes.
    pub fn decode(p: &[u8]) -> Result<Self, DsaError> {
        need("sensor info", p, SENSOR_INFO_LEN)?;
        let mut r = Reader { bytes: p, pos: 0 };
        Ok(SensorInfo {
            error_code: r.u16(),
            nb_matrices: r.u16(),
            generated_by: r.u16(),
            hw_revision: r.u8(),
            serial_no: r.u32(),
            feature_flags: r.u8(),
        })
    }

    /// Encode 12 bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut o = Vec::with_capacity(SENSOR_INFO_LEN);
        o.extend_from_slice(&self.error_code.to_le_bytes());
        o.extend_from_slice(&self.nb_matrices.to_le_bytes());
        o.extend_from_slice(&self.generated_by.to_le_bytes());
        o.push(self.hw_revision);
        o.extend_from_slice(&self.serial_no.to_le_bytes());
        o.push(self.feature_flags);
        o
    }
}

/// One matrix's configuration (packet 0x0B reply).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MatrixInfo {
    /// 0 = success.
    pub error_code: u16,
    /// Texel width, mm.
    pub texel_width_mm: f32,
    /// Texel height, mm.
    pub texel_height_mm: f32,
    /// Columns.
    pub cells_x: u16,
    /// Rows.
    pub cells_y: u16,
    /// Unique id.
    pub uid: [u8; 6],
    /// Reserved.
    pub reserved: [u8; 2],
    /// Hardware revision.
    pub hw_revision: u8,
    /// Display-layout centre (not a physical position).
    pub matrix_center_xyz: [f32; 3],
    /// Display-layout angles.
    pub matrix_theta_xyz: [f32; 3],
    /// Full-scale value (4095).
    pub fullscale: f32,
    /// Feature flags.
    pub feature_flags: u8,
}

impl MatrixInfo {
    /// Decode 52 bytes.
    pub fn decode(p: &[u8]) -> Result<Self, DsaError> {
        need("matrix info", p, MATRIX_INFO_LEN)?;
        let mut r = Reader { bytes: p, pos: 0 };
        Ok(MatrixInfo {
            error_code: r.u16(),
            texel_width_mm: r.f32(),
            texel_height_mm: r.f32(),
            cells_x: r.u16(),
            cells_y: r.u16(),
            uid: r.take(),
            reserved: r.take(),
            hw_revision: r.u8(),
            matrix_center_xyz: [r.f32(), r.f32(), r.f32()],
            matrix_theta_xyz: [r.f32(), r.f32(), r.f32()],
            fullscale: r.f32(),
            feature_flags: r.u8(),
        })
    }

    /// Encode 52 bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut o = Vec::with_capacity(MATRIX_INFO_LEN);
        o.extend_from_slice(&self.error_code.to_le_bytes());
        o.extend_from_slice(&self.texel_width_mm.to_le_bytes());
        o.extend_from_slice(&self.texel_height_mm.to_le_bytes());
        o.extend_from_slice(&self.cells_x.to_le_bytes());
        o.extend_from_slice(&self.cells_y.to_le_bytes());
        o.extend_from_slice(&self.uid);
        o.extend_from_slice(&self.reserved);
        o.push(self.hw_revision);
        for v in self
            .matrix_center_xyz
            .iter()
            .chain(&self.matrix_theta_xyz)
            .chain([&self.fullscale])
        {
            o.extend_from_slice(&v.to_le_bytes());
        }
        o.push(self.feature_flags);
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controller_info_is_18_bytes_and_round_trips() {
        let c = ControllerInfo {
            serial_no: 1234,
            sw_version: 288,
            can_baudrate: 1_000_000,
            can_id: 0x42,
            ..Default::default()
        };
        let b = c.encode();
        assert_eq!(b.len(), 18);
        assert_eq!(&b[7..9], &288u16.to_le_bytes());
        assert_eq!(ControllerInfo::decode(&b), Ok(c));
        assert!(ControllerInfo::decode(&b[..17]).is_err());
    }

    #[test]
    fn sensor_and_matrix_info_round_trip() {
        let s = SensorInfo {
            nb_matrices: 6,
            serial_no: 77,
            ..Default::default()
        };
        assert_eq!(s.encode().len(), SENSOR_INFO_LEN);
        assert_eq!(SensorInfo::decode(&s.encode()), Ok(s));
        let m = MatrixInfo {
            texel_width_mm: 3.4,
            texel_height_mm: 3.4,
            cells_x: 6,
            cells_y: 13,
            fullscale: 4095.0,
            ..Default::default()
        };
        let b = m.encode();
        assert_eq!(b.len(), MATRIX_INFO_LEN);
        assert_eq!(&b[10..14], &[6, 0, 13, 0]);
        assert_eq!(MatrixInfo::decode(&b), Ok(m));
    }
}
