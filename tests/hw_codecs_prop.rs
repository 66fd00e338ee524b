//! Property tests of every protocol decoder: arbitrary bytes never panic and never make a
//! decoder hold more than a bounded amount of memory; encoders round-trip through decoders.

use proptest::prelude::*;
use sdh2_testbed::hw::crc::{crc16, crc16_update};
use sdh2_testbed::hw::dsa::frame::{decode_frame, encode_frame_raw, encode_frame_rle};
use sdh2_testbed::hw::dsa::info::{ControllerInfo, MatrixInfo, SensorInfo};
use sdh2_testbed::hw::dsa::packet::{self, PacketParser};
use sdh2_testbed::hw::sdh::ascii::{LineAssembler, MAX_LINE_LEN, parse_line};
use sdh2_testbed::hw::sdh::binary::{self, BinaryCommand};
use sdh2_testbed::tactile::{CELLS_PER_FRAME, TactileFrame};

fn frame_strategy() -> impl Strategy<Value = TactileFrame> {
    // Runs of equal values, as real frames have, plus arbitrary 12-bit noise.
    (
        any::<u32>(),
        prop::collection::vec((0u16..=4095, 1usize..40), 1..60),
    )
        .prop_map(|(ts, runs)| {
            let mut cells = [0u16; CELLS_PER_FRAME];
            let mut i = 0;
            for (v, n) in runs.iter().cycle() {
                for _ in 0..*n {
                    if i == CELLS_PER_FRAME {
                        return TactileFrame {
                            timestamp_ms: ts,
                            cells,
                        };
                    }
                    cells[i] = *v;
                    i += 1;
                }
            }
            TactileFrame {
                timestamp_ms: ts,
                cells,
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn dsa_parser_survives_arbitrary_bytes_with_bounded_memory(chunks in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..3000), 0..8)) {
        let mut p = PacketParser::new();
        for c in &chunks {
            p.push(c);
            let mut n = 0;
            while p.next_packet().is_some() {
                n += 1;
                prop_assert!(n < 100_000);
            }
            prop_assert!(p.buffered() <= packet::MAX_PAYLOAD + 8, "buffered {}", p.buffered());
        }
    }

    #[test]
    fn dsa_packets_survive_noise_around_them(pre in prop::collection::vec(any::<u8>(), 0..50), payload in prop::collection::vec(any::<u8>(), 0..300), id in any::<u8>()) {
        // Noise without preamble bytes, then a packet: the packet is found intact.
        let noise: Vec<u8> = pre.into_iter().map(|b| if b == 0xAA { 0x55 } else { b }).collect();
        let mut p = PacketParser::new();
        p.push(&noise);
        p.push(&packet::encode_packet(id, &payload));
        let mut got = None;
        while let Some(r) = p.next_packet() {
            if let Ok(pk) = r { got = Some(pk); }
        }
        prop_assert_eq!(got, Some(packet::DsaPacket { id, payload }));
    }

    #[test]
    fn frame_decoder_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..1200)) {
        if let Ok(f) = decode_frame(&bytes) {
            prop_assert!(f.cells.iter().all(|&v| v <= 4095));
        }
    }

    #[test]
    fn frames_round_trip_raw_and_rle(f in frame_strategy()) {
        prop_assert_eq!(decode_frame(&encode_frame_raw(&f)), Ok(f.clone()));
        let rle = encode_frame_rle(&f);
        prop_assert!(rle.len() <= encode_frame_raw(&f).len());
        prop_assert_eq!(decode_frame(&rle), Ok(f));
    }

    #[test]
    fn info_decoders_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..80)) {
        let _ = ControllerInfo::decode(&bytes);
        let _ = SensorInfo::decode(&bytes);
        let _ = MatrixInfo::decode(&bytes);
        let _ = packet::decode_ack(&bytes);
        let _ = packet::decode_acquisition(&bytes);
    }

    #[test]
    fn binary_decoders_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..64), crc in any::<bool>()) {
        let _ = binary::decode_request(&bytes, crc);
        let _ = binary::decode_response(&bytes, crc);
    }

    #[test]
    fn binary_frames_round_trip(code in 0usize..11, values in prop::array::uniform7(-1000.0f32..1000.0), status in any::<u8>(), crc in any::<bool>(), getter in any::<bool>()) {
        let cmd = BinaryCommand::ALL[code];
        let params = (!getter).then_some(values);
        let req = binary::encode_request(cmd, params.as_ref(), crc);
        prop_assert_eq!(binary::request_len(req[1]), req.len());
        prop_assert_eq!(binary::decode_request(&req, crc), Ok(binary::BinaryRequest { command: cmd, params }));
        let resp = binary::encode_response(cmd, status, &values, crc);
        prop_assert_eq!(resp.len(), binary::response_len(crc));
        prop_assert_eq!(binary::decode_response(&resp, crc), Ok(binary::BinaryResponse { command: cmd, status, values }));
    }

    #[test]
    fn any_single_bit_flip_breaks_a_crc_frame(values in prop::array::uniform7(-90.0f32..90.0), bit in 0usize..(34 * 8)) {
        let mut resp = binary::encode_response(BinaryCommand::Pos, 0, &values, true);
        resp[bit / 8] ^= 1 << (bit % 8);
        prop_assert!(binary::decode_response(&resp, true).is_err());
    }

    #[test]
    fn ascii_lines_never_panic_and_stay_bounded(bytes in prop::collection::vec(any::<u8>(), 0..3000)) {
        let mut a = LineAssembler::new();
        for b in bytes {
            if let Some(line) = a.push(b) {
                prop_assert!(line.len() <= 4 * MAX_LINE_LEN);
                let _ = parse_line(&line);
            }
            prop_assert!(a.pending() <= MAX_LINE_LEN);
        }
    }

    #[test]
    fn crc_is_incremental(a in prop::collection::vec(any::<u8>(), 0..100), b in prop::collection::vec(any::<u8>(), 0..100)) {
        let mut whole = a.clone();
        whole.extend_from_slice(&b);
        prop_assert_eq!(crc16(&whole), crc16_update(crc16(&a), &b));
    }
}
