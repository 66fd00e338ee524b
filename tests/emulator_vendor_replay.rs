//! The vendor library's own conversation, replayed byte for byte against the virtual SDH2.
//!
//! Written from SDHLibrary-CPP's sources (0.0.2.6 as shipped prebuilt with ROS `schunk_sdh`,
//! checked against 0.0.2.10's `sdhserial.cpp`, `sdh.cpp`, `tcpserial.cpp`, `serialbase.cpp`;
//! see docs/vendor-protocol.md): every ASCII command goes out as two writes, the text and then
//! `"\r\n"` (`cSDHSerial::Send`), the reply is read one byte at a time up to `\n` with a 1 s
//! timeout (`cSerialBase::readline`), and a binary command is one write of its request and a
//! read of exactly 32 bytes over TCP (`BinaryAxisCommand`). `cSDH::OpenTCP` opens with `" "`
//! (a blank line) and `ver`, then `UpdateSettingsFromSDH` sends `ver`, `vlim`, `alim`, `con`.
//! A client falling out of step (a missing reply line, a stray one) fails the test.

mod support;

use sdh2_testbed::backend::HandBackend;
use sdh2_testbed::emulator::{EmulatorConfig, EmulatorHandle, KinematicHand, spawn_with_factory};
use sdh2_testbed::hand::JointVector;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;

/// The library's timeout for the connect sequence (`cSetTimeoutTemporarily(com, 1.0)`).
const TIMEOUT: Duration = Duration::from_secs(1);

fn q0() -> JointVector {
    JointVector::from_deg([90.0, -25.0, 25.0, -90.0, 0.0, -25.0, 25.0])
}

fn emulator() -> EmulatorHandle {
    let factory =
        Box::new(|| Ok(Box::new(KinematicHand::new(q0())) as Box<dyn HandBackend + Send>));
    spawn_with_factory(EmulatorConfig::default(), factory)
        .unwrap_or_else(|e| panic!("emulator did not start: {e}"))
}

/// How the client's bytes reach the socket.
#[derive(Clone, Copy, PartialEq)]
enum Split {
    /// As the library writes them: ASCII text and `\r\n` in two writes (TCP_NODELAY, so two
    /// segments), a binary request in one.
    Library,
    /// Every byte in its own segment.
    Bytewise,
}

struct Client {
    s: TcpStream,
    split: Split,
    log: Vec<String>,
}

impl Client {
    fn connect(h: &EmulatorHandle, split: Split) -> Client {
        let s = TcpStream::connect(h.sdh_addr).unwrap_or_else(|e| panic!("connect: {e}"));
        s.set_nodelay(true).unwrap_or_else(|e| panic!("{e}"));
        s.set_read_timeout(Some(TIMEOUT))
            .unwrap_or_else(|e| panic!("{e}"));
        Client {
            s,
            split,
            log: Vec::new(),
        }
    }

    fn write(&mut self, bytes: &[u8]) {
        match self.split {
            Split::Library => self.s.write_all(bytes).unwrap_or_else(|e| panic!("{e}")),
            Split::Bytewise => {
                for b in bytes {
                    self.s
                        .write_all(std::slice::from_ref(b))
                        .unwrap_or_else(|e| panic!("{e}"));
                    self.s.flush().unwrap_or_else(|e| panic!("{e}"));
                }
            }
        }
    }

    /// `cSerialBase::readline`: bytes up to `\n`, each within the timeout.
    fn readline(&mut self, cmd: &str) -> String {
        let mut line = Vec::new();
        let mut b = [0u8; 1];
        loop {
            match self.s.read(&mut b) {
                Ok(1) if b[0] == b'\n' => break,
                Ok(1) => line.push(b[0]),
                other => panic!(
                    "`{cmd}`: timeout while reading line from device ({other:?}, got {:?}); log {:?}",
                    String::from_utf8_lossy(&line),
                    self.log
                ),
            }
        }
        String::from_utf8_lossy(&line)
            .trim_matches(['\r', '\n'])
            .to_string()
    }

    /// `cSDHSerial::Send(s)`: text, then EOL in a second write, then lines until one that is
    /// not `@` debug output.
    fn send(&mut self, cmd: &str) -> String {
        self.write(cmd.as_bytes());
        self.write(b"\r\n");
        loop {
            let line = self.readline(cmd);
            if !line.starts_with('@') {
                self.log.push(format!("{cmd:?} -> {line}"));
                return line;
            }
        }
    }

    /// `AxisCommand(cmd)` for all axes: `CMD=v0,...,v6`, parsed after `strlen(cmd) + 1`.
    fn axis_values(&mut self, cmd: &str) -> Vec<f64> {
        let line = self.send(cmd);
        let prefix = format!("{}=", cmd.to_ascii_uppercase());
        assert!(line.starts_with(&prefix), "`{cmd}` answered {line:?}");
        let v: Vec<f64> = line[prefix.len()..]
            .split(',')
            .map(|x| x.trim().parse().unwrap_or(f64::NAN))
            .collect();
        assert!(
            v.len() == 7 && v.iter().all(|x| x.is_finite()),
            "`{cmd}`: {line:?}"
        );
        v
    }

    /// `BinaryAxisCommand`: one write, exactly 32 bytes back (no CRC over TCP), status OK.
    fn binary(&mut self, code: u8, values: Option<[f32; 7]>) -> [f32; 7] {
        let mut req = vec![code, 1, 0];
        if let Some(v) = values {
            req[1] = 1 + 28;
            req[2] = 7;
            for x in v {
                req.extend_from_slice(&x.to_le_bytes());
            }
        }
        self.write(&req);
        let mut resp = [0u8; 32];
        self.s.read_exact(&mut resp).unwrap_or_else(|e| {
            panic!(
                "binary 0x{code:02x}: received too few bytes: {e}; log {:?}",
                self.log
            )
        });
        assert_eq!(
            resp[0], code,
            "reply to 0x{code:02x} is for 0x{:02x}",
            resp[0]
        );
        assert_eq!(resp[3], 0, "binary 0x{code:02x}: status {}", resp[3]);
        self.log.push(format!("binary 0x{code:02x}"));
        std::array::from_fn(|i| {
            let b = &resp[4 + 4 * i..8 + 4 * i];
            f32::from_le_bytes([b[0], b[1], b[2], b[3]])
        })
    }

    /// Nothing else may be waiting: every reply was consumed by the request it belongs to.
    fn assert_in_step(&mut self) {
        self.s
            .set_read_timeout(Some(Duration::from_millis(30)))
            .unwrap_or_else(|e| panic!("{e}"));
        let mut b = [0u8; 64];
        match self.s.read(&mut b) {
            Ok(0) => {}
            Ok(n) => panic!(
                "{n} stray bytes {:?} after {:?}",
                String::from_utf8_lossy(&b[..n]),
                self.log
            ),
            Err(_) => {}
        }
        self.s
            .set_read_timeout(Some(TIMEOUT))
            .unwrap_or_else(|e| panic!("{e}"));
    }
}

// Binary command codes (sdh_command_codes.h).
const V: u8 = 128;
const VEL: u8 = 129;
const POS: u8 = 131;
const STATE: u8 = 132;
const P: u8 = 133;
const TPAP: u8 = 139;
const POWER: u8 = 164;

/// `cSDH::OpenTCP`: `cSDHSerial::Open` then `UpdateSettingsFromSDH`.
fn open(c: &mut Client) {
    // Open: a blank command to end any half-received one; one reply line, whatever it is (the
    // library ignores an error reply here).
    let blank = c.send(" ");
    assert!(!blank.is_empty(), "the blank line got an empty reply");
    assert!(c.send("ver").starts_with("VER="));
    // UpdateSettingsFromSDH: GetInfo("release-firmware"), vlim, alim, GetController.
    assert!(c.send("ver").starts_with("VER="));
    let vlim = c.axis_values("vlim");
    assert!(vlim.iter().all(|&v| v > 0.0), "{vlim:?}");
    let alim = c.axis_values("alim");
    assert!(alim.iter().all(|&a| a > 0.0), "{alim:?}");
    assert_eq!(c.send("con"), "CON=0");
}

/// The library's range check (`CheckRange` against `f_min_angle_v` / `f_max_angle_v`):
/// axis 0 in [0, 90], the others in [-90, 90].
fn assert_library_range(what: &str, v: &[f32; 7]) {
    for (i, &x) in v.iter().enumerate() {
        let lo = if i == 0 { 0.0 } else { -90.0 };
        assert!(
            (lo..=90.0).contains(&x),
            "{what}: axis {i} = {x} outside the library's [{lo}, 90]"
        );
    }
}

/// A user program's command set: enable, targets, moves (sequential and not), the combined
/// set-target/get-actual, states, stop, velocity controller, temperatures, emergency stop,
/// close. `sequential` adds one `MoveAxis(All, sequ=true)`: the library pauses for the
/// reported time; the replay instead waits for the state that pause stands for (every axis
/// idle), polling `state` as the library's `WaitAxis` does.
fn command_set(c: &mut Client, sequential: bool) {
    // SetAxisEnable(All, 1.0): all 8 axes given, so no read-back first.
    c.binary(POWER, Some([1.0; 7]));
    // MoveAxis(All, sequ): GetAxisTargetAngle, GetAxisActualAngle (both must pass the range
    // check when sent back), SetAxisTargetAngle, `m`, [wait for idle, SetAxisTargetAngle].
    let targets = c.binary(P, None);
    assert_library_range("p", &targets);
    let actual = c.binary(POS, None);
    assert_library_range("pos", &actual);
    let goal = [90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0];
    c.binary(P, Some(goal));
    let m = c.send("m");
    let t: f64 = m
        .strip_prefix("M=")
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("`m` answered {m:?}"));
    assert!(t.is_finite() && t >= 0.0, "{m}");
    if sequential {
        support::poll::wait_until("every axis idle after `m`", support::poll::DEADLINE, || {
            c.binary(STATE, None).iter().all(|&s| s == 0.0)
        });
        c.binary(P, Some(goal));
    }
    // SetAxisTargetGetAxisActualAngle(All, ...): tpap, actual angles back.
    let actual = c.binary(TPAP, Some(goal));
    assert_library_range("tpap", &actual);
    c.send("m");
    // GetAxisActualState / WaitAxis polling.
    let states = c.binary(STATE, None);
    assert!(states.iter().all(|s| (0.0..=7.0).contains(s)), "{states:?}");
    // Stop (ROS sends it before every new goal).
    let stop = c.send("stop");
    assert!(!stop.starts_with('E'), "stop: {stop}");
    // Velocity controller (ROS "velocity" mode): con=1, enable, signed velocities.
    assert_eq!(c.send("con=1"), "CON=1");
    c.binary(POWER, Some([1.0; 7]));
    c.binary(V, Some([0.0, 5.0, -5.0, 0.0, 0.0, -5.0, 5.0]));
    c.binary(VEL, None);
    c.binary(V, Some([0.0; 7]));
    assert_eq!(c.send("con=0"), "CON=0");
    // GetTemperature: `temp` twice (axes, then electronics).
    for _ in 0..2 {
        let t = c.send("temp");
        assert!(t.starts_with("TEMP="), "{t}");
    }
    // EmergencyStop: power off, pos, p (clamped actual angles).
    c.binary(POWER, Some([0.0; 7]));
    let actual = c.binary(POS, None);
    assert_library_range("pos after power off", &actual);
    c.binary(P, Some(actual));
    // Close(leave_enabled = false): power off, close.
    c.binary(POWER, Some([0.0; 7]));
    c.assert_in_step();
}

#[test]
fn vendor_connect_sequence_and_command_set_pass_100_of_100_connections() {
    let h = emulator();
    for k in 0..100 {
        let split = if k % 2 == 0 {
            Split::Library
        } else {
            Split::Bytewise
        };
        let mut c = Client::connect(&h, split);
        open(&mut c);
        c.assert_in_step();
        command_set(&mut c, k % 25 == 0);
    }
    // Each connection's steps are asserted inside the loop; the emulator's own count says
    // all 100 reached it as separate clients on fresh worlds.
    let report = h.shutdown();
    assert_eq!(report.connections[0], 100);
    assert_eq!(
        report.resets, 100,
        "every connection starts from a fresh world"
    );
}

#[test]
fn a_blank_line_gets_exactly_one_reply_line() {
    let h = emulator();
    let mut c = Client::connect(&h, Split::Library);
    // Three blank lines, then `ver`: four lines back, in order.
    for _ in 0..3 {
        let r = c.send(" ");
        assert_eq!(r, "E34", "blank line");
    }
    assert!(c.send("ver").starts_with("VER="));
    // A line longer than the firmware's buffer is answered too.
    let long = "x".repeat(600);
    assert_eq!(c.send(&long), "E32");
    assert!(c.send("ver").starts_with("VER="));
    c.assert_in_step();
}
