//! The CRC16 shared by SDH binary frames (RS232 only) and DSACON32m packets.
//!
//! The vendor library uses the MSB-first CRC-CCITT table (poly 0x1021) with the *reflected*
//! update step `crc = (crc >> 8) ^ T[(crc ^ byte) & 0xFF]`, initial value 0xFFFF, no final
//! XOR (fact sheet 3.1). This mix is not a named standard CRC: its check value on
//! `"123456789"` is 0x6EB4.

/// Initial CRC register value.
pub const CRC_INIT: u16 = 0xFFFF;

/// The MSB-first CRC-CCITT table, built at compile time.
const TABLE: [u16; 256] = build_table();

const fn build_table() -> [u16; 256] {
    let mut table = [0u16; 256];
    let mut i = 0;
    while i < 256 {
        let mut crc = (i as u16) << 8;
        let mut bit = 0;
        while bit < 8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
            bit += 1;
        }
        table[i] = crc;
        i += 1;
    }
    table
}

/// Feed `bytes` into a running CRC register.
pub fn crc16_update(mut crc: u16, bytes: &[u8]) -> u16 {
    for &b in bytes {
        crc = (crc >> 8) ^ TABLE[usize::from((crc ^ u16::from(b)) & 0xFF)];
    }
    crc
}

/// CRC of a whole byte slice, starting from [`CRC_INIT`].
pub fn crc16(bytes: &[u8]) -> u16 {
    crc16_update(CRC_INIT, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_the_msb_first_ccitt_table() {
        assert_eq!(TABLE[0], 0x0000);
        assert_eq!(TABLE[1], 0x1021);
        assert_eq!(TABLE[255], 0x1EF0);
    }

    #[test]
    fn check_value_on_123456789_is_6eb4_not_mcrf4xx() {
        assert_eq!(crc16(b"123456789"), 0x6EB4);
        assert_ne!(crc16(b"123456789"), 0x6F91);
    }

    #[test]
    fn update_in_pieces_equals_whole() {
        let whole = crc16(b"hello world");
        let part = crc16_update(crc16(b"hello "), b"world");
        assert_eq!(whole, part);
    }
}
