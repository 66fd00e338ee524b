//! Link-layer speed: set-target + get-actual cycles against the virtual SDH2 over loopback
//! TCP, the time to decode one full tactile frame (raw and RLE), and the spacing of push-mode
//! frames at the default 30 frames/s (the time `wait_frame` blocks for the next one: about
//! 33 ms). Every call's error panics with the error: a failing link fails the bench, it is
//! never timed.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sdh2_testbed::emulator::{EmulatorConfig, KinematicHand, spawn};
use sdh2_testbed::hand::JointVector;
use sdh2_testbed::hw::dsa::frame::{decode_frame, encode_frame_raw, encode_frame_rle};
use sdh2_testbed::hw::dsa::link::DsaLink;
use sdh2_testbed::hw::dsa::packet::Acquisition;
use sdh2_testbed::hw::sdh::link::SdhLink;
use sdh2_testbed::hw::transport::TcpTransport;
use sdh2_testbed::tactile::{CELLS_PER_FRAME, TactileFrame};
use std::hint::black_box;
use std::time::Duration;

fn contact_frame() -> TactileFrame {
    // Two contact blobs on thresholded (zero) pads, like a grasp.
    let mut f = TactileFrame {
        timestamp_ms: 1234,
        cells: [0; CELLS_PER_FRAME],
    };
    for (i, c) in f.cells.iter_mut().enumerate() {
        *c = if (120..150).contains(&i) || (440..470).contains(&i) {
            1500 + (i as u16 / 6 % 3) * 100
        } else {
            0
        };
    }
    f
}

fn link_cycles(c: &mut Criterion) {
    let q0 = JointVector::from_deg([90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0]);
    let emu = match spawn(EmulatorConfig::default(), Box::new(KinematicHand::new(q0))) {
        Ok(e) => e,
        Err(e) => panic!("emulator: {e}"),
    };
    let timeout = Duration::from_secs(1);
    let t = TcpTransport::connect("127.0.0.1", emu.sdh_addr.port(), timeout)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut link = SdhLink::open(Box::new(t), timeout).unwrap_or_else(|e| panic!("{e}"));
    link.set_power(&[true; 7]).unwrap_or_else(|e| panic!("{e}"));
    let mut g = c.benchmark_group("sdh_link_loopback");
    g.throughput(Throughput::Elements(1));
    let mut k = 0u32;
    g.bench_function("tpap_set_target_get_actual", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let target = [
                90.0,
                -20.0 + f64::from(k % 10),
                20.0,
                -90.0,
                0.0,
                -20.0,
                20.0,
            ];
            black_box(
                link.set_targets_get_actual(&target)
                    .unwrap_or_else(|e| panic!("tpap: {e}")),
            )
        })
    });
    g.bench_function("p_then_pos_two_round_trips", |b| {
        b.iter(|| {
            link.set_targets(&[90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0])
                .unwrap_or_else(|e| panic!("p: {e}"));
            black_box(link.actual_angles().unwrap_or_else(|e| panic!("pos: {e}")))
        })
    });
    g.finish();
    drop(link);
    drop(emu);
}

fn frame_decode(c: &mut Criterion) {
    let f = contact_frame();
    let raw = encode_frame_raw(&f);
    let rle = encode_frame_rle(&f);
    let mut g = c.benchmark_group("tactile_frame_decode");
    g.bench_function("raw_977_bytes", |b| {
        b.iter(|| black_box(decode_frame(black_box(&raw)).unwrap_or_else(|e| panic!("raw: {e}"))))
    });
    g.bench_function(format!("rle_{}_bytes", rle.len()), |b| {
        b.iter(|| black_box(decode_frame(black_box(&rle)).unwrap_or_else(|e| panic!("rle: {e}"))))
    });
    g.finish();
}

/// The same cycle while the virtual hand steps the rapier cylinder world in real time.
fn link_cycles_sim_backed(c: &mut Criterion) {
    use sdh2_testbed::scenario::Scenario;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cylinder.toml");
    let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let hand = sdh2_testbed::sim::SimHand::new(&scenario.world.sim_config(scenario.seed))
        .unwrap_or_else(|e| panic!("{e}"));
    let emu = spawn(EmulatorConfig::default(), Box::new(hand))
        .unwrap_or_else(|e| panic!("emulator: {e}"));
    let timeout = Duration::from_secs(1);
    let t = TcpTransport::connect("127.0.0.1", emu.sdh_addr.port(), timeout)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut link = SdhLink::open(Box::new(t), timeout).unwrap_or_else(|e| panic!("{e}"));
    link.set_power(&[true; 7]).unwrap_or_else(|e| panic!("{e}"));
    let mut g = c.benchmark_group("sdh_link_loopback_sim_backed");
    g.throughput(Throughput::Elements(1));
    g.bench_function("tpap_set_target_get_actual", |b| {
        b.iter(|| {
            black_box(
                link.set_targets_get_actual(&[90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0])
                    .unwrap_or_else(|e| panic!("tpap (sim-backed): {e}")),
            )
        })
    });
    g.finish();
}

/// Push-mode frame spacing: one `wait_frame` in a 30 frames/s stream, raw and RLE.
fn push_frame_spacing(c: &mut Criterion) {
    let q0 = JointVector::from_deg([90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0]);
    let emu = spawn(EmulatorConfig::default(), Box::new(KinematicHand::new(q0)))
        .unwrap_or_else(|e| panic!("emulator: {e}"));
    let timeout = Duration::from_secs(1);
    let t = TcpTransport::connect("127.0.0.1", emu.dsa_addr.port(), timeout)
        .unwrap_or_else(|e| panic!("{e}"));
    let (mut link, _) =
        DsaLink::open(Box::new(t), timeout, timeout).unwrap_or_else(|e| panic!("dsa open: {e}"));
    let mut g = c.benchmark_group("dsa_push_30fps");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(3));
    for rle in [false, true] {
        link.set_acquisition(Acquisition::Push { framerate: 30 }, rle)
            .unwrap_or_else(|e| panic!("push mode: {e}"));
        link.wait_frame()
            .unwrap_or_else(|e| panic!("first frame: {e}"));
        let name = if rle {
            "wait_frame_rle"
        } else {
            "wait_frame_raw"
        };
        g.bench_function(name, |b| {
            b.iter(|| black_box(link.wait_frame().unwrap_or_else(|e| panic!("{name}: {e}"))))
        });
        link.set_acquisition(Acquisition::Stop, rle)
            .unwrap_or_else(|e| panic!("stop: {e}"));
    }
    g.finish();
}

criterion_group!(
    benches,
    link_cycles,
    link_cycles_sim_backed,
    frame_decode,
    push_frame_spacing
);
criterion_main!(benches);
