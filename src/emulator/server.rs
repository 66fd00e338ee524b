//! The virtual SDH2's servers: TCP listeners (and pseudo-terminals), one thread per
//! connection, a physics thread that steps the hand in scaled real time, fault injection.

use super::EmulatorError;
use super::faults::{FaultAction, FaultChannel, FaultInjector, FaultPlan};
use super::firmware::VirtualSdh;
use super::probe::{probe_dsa, probe_sdh};
use super::report::EmulatorReport;
use super::tactile::{self, DsaMode, PRESENCE_QUERY, PUSH_PERIOD_S};
use crate::backend::HandBackend;
use crate::hw::dsa::packet::{Acquisition, PacketParser};
use crate::hw::sdh::ascii::{LineAssembler, codes};
use crate::hw::sdh::binary::{self, BinaryCommand, MAX_REQUEST_LEN};
use crate::hw::transport::{TcpTransport, Transport};
use std::net::{IpAddr, SocketAddr, TcpListener};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How the virtual hand is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct EmulatorConfig {
    /// Address to listen on.
    pub listen: IpAddr,
    /// Joint-controller port (0 = any free port).
    pub sdh_port: u16,
    /// Tactile-controller port (0 = any free port).
    pub dsa_port: u16,
    /// Also serve both protocols on pseudo-terminals (unix only).
    pub pty: bool,
    /// The fault to inject, if any.
    pub fault: Option<FaultPlan>,
    /// Seconds after start before the tactile controller answers (the real one needs ~8).
    pub boot_delay_s: f64,
    /// Emit `@` debug lines (firmware before 0.0.3.1).
    pub debug_lines: bool,
    /// Simulated seconds per wall-clock second.
    pub time_scale: f64,
    /// Firmware tick, s: the firmware model steps this often and advances the hand by it (a
    /// simulated hand runs its own physics step, the scenario's `dt_s`, as often as fits).
    pub step_s: f64,
    /// Encoder error added to reported angles, deg (see [`VirtualSdh::encoder_error_deg`]).
    pub encoder_error_deg: f64,
    /// Serve every joint-controller client the world the previous one left (default: each new
    /// connection starts from a fresh hand built by the [`HandFactory`]).
    pub keep_state: bool,
}

/// Builds the hand a new joint-controller connection starts from (the scenario's initial
/// world: object placed again, hand as configured).
pub type HandFactory =
    Box<dyn FnMut() -> Result<Box<dyn HandBackend + Send>, EmulatorError> + Send>;

impl Default for EmulatorConfig {
    fn default() -> Self {
        EmulatorConfig {
            listen: IpAddr::from([127, 0, 0, 1]),
            sdh_port: 0,
            dsa_port: 0,
            pty: false,
            fault: None,
            boot_delay_s: 0.0,
            debug_lines: false,
            time_scale: 1.0,
            step_s: 0.002,
            encoder_error_deg: 0.0,
            keep_state: false,
        }
    }
}

struct Shared {
    sdh: Mutex<VirtualSdh>,
    sdh_faults: Mutex<FaultInjector>,
    dsa_faults: Mutex<FaultInjector>,
    shutdown: AtomicBool,
    noise_sent: AtomicBool,
    start: Instant,
    config: EmulatorConfig,
    sim_error: Mutex<Option<String>>,
    /// Builds the fresh hand of each new joint-controller connection (`None`: keep state).
    factory: Mutex<Option<HandFactory>>,
    /// Set while [`EmulatorHandle::wait_until_answering`] probes: its connections neither
    /// reset the world nor count as clients.
    probing: AtomicBool,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

impl Shared {
    fn stopping(&self) -> bool {
        self.shutdown.load(Ordering::Relaxed)
    }
    fn wall_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

/// Paths of the pseudo-terminal slaves the driver opens.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PtyPaths {
    /// Joint controller (`--port`).
    pub sdh: String,
    /// Tactile controller (`--tactile-port`).
    pub dsa: String,
}

/// One snapshot of what the virtual hand serves ([`EmulatorHandle::served`]).
#[derive(Debug, Clone)]
pub struct ServedState {
    /// The emulator's (simulated) clock, s.
    pub time_s: f64,
    /// The joints, rad.
    pub joints: crate::hand::JointVector,
    /// The targets the clients have set, rad.
    pub targets: crate::hand::JointVector,
    /// The tactile frame as the tactile controller sends it.
    pub frame: crate::tactile::TactileFrame,
    /// The object's ground truth (simulated hands).
    pub object: Option<crate::backend::ObjectState>,
    /// The physics contacts (simulated hands).
    pub contacts: Vec<crate::backend::GroundTruthContact>,
}

/// A running virtual SDH2. Dropping it shuts it down.
pub struct EmulatorHandle {
    /// Bound joint-controller address.
    pub sdh_addr: SocketAddr,
    /// Bound tactile-controller address.
    pub dsa_addr: SocketAddr,
    /// Pseudo-terminal slaves, when asked for.
    pub pty: Option<PtyPaths>,
    shared: Arc<Shared>,
    threads: Vec<JoinHandle<()>>,
}

impl EmulatorHandle {
    /// A snapshot of the report so far.
    pub fn report(&self) -> EmulatorReport {
        lock(&self.shared.sdh).report.clone()
    }

    /// Ground truth of the object in the world served now (simulated hands only).
    pub fn object_state(&self) -> Option<crate::backend::ObjectState> {
        lock(&self.shared.sdh).hand().object_state()
    }

    /// The emulator's clock, s.
    pub fn time_s(&self) -> f64 {
        lock(&self.shared.sdh).time_s
    }

    /// What the virtual hand serves now: its clock, the joints and the tactile frame as the
    /// controllers report them (the frame masked and stamped as sent), the clients' targets,
    /// and the simulator's ground truth.
    pub fn served(&self) -> Result<ServedState, crate::backend::BackendError> {
        let mut fw = lock(&self.shared.sdh);
        let time_s = fw.time_s;
        let targets = crate::hand::JointVector::from_deg(fw.targets_deg());
        let hand = fw.hand_mut();
        let joints = hand.read_joints()?;
        let mut frame = hand.read_tactile()?;
        tactile::apply_static_mask(&mut frame);
        frame.timestamp_ms = (time_s * 1000.0) as u32;
        Ok(ServedState {
            time_s,
            joints,
            targets,
            frame,
            object: hand.object_state(),
            contacts: hand.ground_truth_contacts(),
        })
    }

    /// The simulation error that stopped the physics, if any.
    pub fn sim_error(&self) -> Option<String> {
        lock(&self.shared.sim_error).clone()
    }

    /// Block until both controllers answer over TCP (the joint controller a `ver`, the tactile
    /// controller a controller-info query, after its boot delay), or fail after `timeout`.
    pub fn wait_until_answering(&self, timeout: Duration) -> Result<(), EmulatorError> {
        self.shared.probing.store(true, Ordering::Relaxed);
        let deadline = Instant::now() + timeout;
        let result =
            probe_sdh(self.sdh_addr, deadline).and_then(|()| probe_dsa(self.dsa_addr, deadline));
        self.shared.probing.store(false, Ordering::Relaxed);
        result
    }

    /// Stop all threads and return the final report.
    pub fn shutdown(mut self) -> EmulatorReport {
        self.stop_threads();
        self.report()
    }

    fn stop_threads(&mut self) {
        self.shared.shutdown.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

impl Drop for EmulatorHandle {
    fn drop(&mut self) {
        self.stop_threads();
    }
}

fn bind(ip: IpAddr, port: u16) -> Result<TcpListener, EmulatorError> {
    let addr = SocketAddr::new(ip, port);
    let l = TcpListener::bind(addr).map_err(|e| EmulatorError::Bind {
        addr: addr.to_string(),
        detail: e.to_string(),
    })?;
    l.set_nonblocking(true).map_err(|e| EmulatorError::Bind {
        addr: addr.to_string(),
        detail: e.to_string(),
    })?;
    Ok(l)
}

fn local(l: &TcpListener) -> Result<SocketAddr, EmulatorError> {
    l.local_addr().map_err(|e| EmulatorError::Bind {
        addr: "listener".into(),
        detail: e.to_string(),
    })
}

/// `TTYPort::pair` is not thread-safe: serialise calls.
#[cfg(unix)]
static PTY_LOCK: Mutex<()> = Mutex::new(());

/// Start the virtual hand on `hand`, listening on `config.listen` (loopback in tests). All
/// connections share this one world (there is nothing to rebuild it from): use
/// [`spawn_with_factory`] for reset on connect.
pub fn spawn(
    config: EmulatorConfig,
    hand: Box<dyn HandBackend + Send>,
) -> Result<EmulatorHandle, EmulatorError> {
    spawn_inner(config, hand, None)
}

/// Start the virtual hand on a hand from `factory`; unless `config.keep_state`, every new
/// joint-controller connection starts again from a fresh hand from `factory`.
pub fn spawn_with_factory(
    config: EmulatorConfig,
    mut factory: HandFactory,
) -> Result<EmulatorHandle, EmulatorError> {
    let hand = factory()?;
    let keep = config.keep_state;
    spawn_inner(config, hand, (!keep).then_some(factory))
}

fn spawn_inner(
    config: EmulatorConfig,
    hand: Box<dyn HandBackend + Send>,
    factory: Option<HandFactory>,
) -> Result<EmulatorHandle, EmulatorError> {
    if !(config.time_scale.is_finite() && config.time_scale > 0.0 && config.time_scale <= 100.0) {
        return Err(EmulatorError::Config {
            field: "time-scale",
            detail: "must be in (0, 100]".into(),
        });
    }
    if !(config.step_s.is_finite() && config.step_s > 0.0 && config.step_s <= 0.1) {
        return Err(EmulatorError::Config {
            field: "step",
            detail: "must be in (0, 0.1] s".into(),
        });
    }
    if !(config.boot_delay_s.is_finite() && (0.0..=120.0).contains(&config.boot_delay_s)) {
        return Err(EmulatorError::Config {
            field: "boot-delay-s",
            detail: "must be in [0, 120] s".into(),
        });
    }
    let sdh_l = bind(config.listen, config.sdh_port)?;
    let dsa_l = bind(config.listen, config.dsa_port)?;
    let (sdh_addr, dsa_addr) = (local(&sdh_l)?, local(&dsa_l)?);
    let mut fw = VirtualSdh::new(hand);
    fw.debug_lines = config.debug_lines;
    fw.encoder_error_deg = config.encoder_error_deg;
    let shared = Arc::new(Shared {
        sdh: Mutex::new(fw),
        sdh_faults: Mutex::new(FaultInjector::new(config.fault, FaultChannel::Sdh)),
        dsa_faults: Mutex::new(FaultInjector::new(config.fault, FaultChannel::Dsa)),
        shutdown: AtomicBool::new(false),
        noise_sent: AtomicBool::new(false),
        start: Instant::now(),
        config: config.clone(),
        sim_error: Mutex::new(None),
        factory: Mutex::new(factory),
        probing: AtomicBool::new(false),
    });
    let mut threads = Vec::new();
    let s = shared.clone();
    threads.push(std::thread::spawn(move || physics_loop(&s)));
    let s = shared.clone();
    threads.push(std::thread::spawn(move || {
        accept_loop(&s, sdh_l, Channel::Sdh)
    }));
    let s = shared.clone();
    threads.push(std::thread::spawn(move || {
        accept_loop(&s, dsa_l, Channel::Dsa)
    }));
    let pty = if config.pty {
        Some(spawn_ptys(&shared, &mut threads)?)
    } else {
        None
    };
    Ok(EmulatorHandle {
        sdh_addr,
        dsa_addr,
        pty,
        shared,
        threads,
    })
}

#[cfg(unix)]
fn spawn_ptys(
    shared: &Arc<Shared>,
    threads: &mut Vec<JoinHandle<()>>,
) -> Result<PtyPaths, EmulatorError> {
    let _guard = lock(&PTY_LOCK);
    let pty = |_| {
        crate::hw::transport::pty_pair().map_err(|e| EmulatorError::Pty {
            detail: e.to_string(),
        })
    };
    let sdh = pty(0)?;
    let dsa = pty(1)?;
    let paths = PtyPaths {
        sdh: sdh.slave_path.clone(),
        dsa: dsa.slave_path.clone(),
    };
    for (pair, channel) in [(sdh, Channel::Sdh), (dsa, Channel::Dsa)] {
        let s = shared.clone();
        threads.push(std::thread::spawn(move || {
            let crate::hw::transport::PtyPair {
                mut master,
                slave_keepalive,
                ..
            } = pair;
            serve(&s, &mut master, channel, false);
            drop(slave_keepalive);
        }));
    }
    Ok(paths)
}

#[cfg(not(unix))]
fn spawn_ptys(_: &Arc<Shared>, _: &mut Vec<JoinHandle<()>>) -> Result<PtyPaths, EmulatorError> {
    Err(EmulatorError::Pty {
        detail: "pseudo-terminals need a unix platform".into(),
    })
}

#[derive(Debug, Clone, Copy)]
enum Channel {
    Sdh,
    Dsa,
}

fn physics_loop(s: &Shared) {
    let dt = s.config.step_s;
    while !s.stopping() {
        let target = s.wall_s() * s.config.time_scale;
        let behind = {
            let mut fw = lock(&s.sdh);
            let mut n = 0;
            while fw.time_s + dt <= target && n < 10 {
                if let Err(e) = fw.step(dt) {
                    *lock(&s.sim_error) = Some(e.to_string());
                    return;
                }
                n += 1;
            }
            let lag = target - fw.time_s;
            fw.report.max_sim_lag_s = fw.report.max_sim_lag_s.max(lag);
            lag > dt
        };
        if !behind {
            std::thread::sleep(Duration::from_micros(500));
        }
    }
}

fn accept_loop(s: &Arc<Shared>, l: TcpListener, channel: Channel) {
    while !s.stopping() {
        match l.accept() {
            Ok((stream, _)) => {
                let _ = stream.set_nonblocking(false);
                let Ok(mut t) = TcpTransport::from_stream(stream) else {
                    continue;
                };
                let probe = s.probing.load(Ordering::Relaxed);
                if !probe {
                    if matches!(channel, Channel::Sdh) && !reset_world(s) {
                        continue;
                    }
                    lock(&s.sdh).report.connections[matches!(channel, Channel::Dsa) as usize] += 1;
                }
                let s = s.clone();
                std::thread::spawn(move || serve(&s, &mut t, channel, probe));
            }
            Err(_) => std::thread::sleep(Duration::from_millis(5)),
        }
    }
}

/// Give a new joint-controller client a fresh world (if there is a factory). The hand is
/// built outside the firmware lock, so physics and other clients go on meanwhile. Returns
/// false (and records the error, which ends `sdh2 emulate`) when the hand cannot be built.
fn reset_world(s: &Shared) -> bool {
    let built = match lock(&s.factory).as_mut() {
        None => return true,
        Some(f) => f(),
    };
    match built {
        Ok(hand) => {
            let mut fw = lock(&s.sdh);
            fw.replace_hand(hand);
            fw.report.resets += 1;
            fw.report.start_client();
            true
        }
        Err(e) => {
            *lock(&s.sim_error) = Some(format!("cannot rebuild the world for a new client: {e}"));
            false
        }
    }
}

/// Serve one connection; a start-up `probe` connection does not get the boot noise (the
/// first real client does).
fn serve(s: &Shared, t: &mut dyn Transport, channel: Channel, probe: bool) {
    match channel {
        Channel::Sdh => serve_sdh(s, t),
        Channel::Dsa => {
            let _ = serve_dsa_inner(s, t, probe);
        }
    }
}

/// Why a connection loop ends.
struct Closed;

enum ReplyKind {
    Ascii,
    Binary(BinaryCommand),
}

fn send_sdh(
    s: &Shared,
    t: &mut dyn Transport,
    bytes: Vec<u8>,
    kind: ReplyKind,
) -> Result<(), Closed> {
    let crc = t.uses_crc();
    let action = lock(&s.sdh_faults).apply(&bytes);
    if action != FaultAction::Pass {
        lock(&s.sdh).report.faults_injected += 1;
    }
    let status_reply = |status: u8| match kind {
        ReplyKind::Ascii => format!("E{status}\r\n").into_bytes(),
        ReplyKind::Binary(c) => binary::encode_response(c, status, &[0.0; 7], crc),
    };
    let out = match action {
        FaultAction::Pass => bytes,
        FaultAction::Replace(b) => b,
        FaultAction::Silence => return Ok(()),
        FaultAction::Disconnect => return Err(Closed),
        FaultAction::ErrorReply => status_reply(codes::CMD_FAILED),
        FaultAction::CrcError => match kind {
            ReplyKind::Binary(_) if crc => {
                let mut b = bytes;
                if let Some(last) = b.last_mut() {
                    *last ^= 0xFF;
                }
                b
            }
            _ => status_reply(codes::CRC_ERROR),
        },
    };
    t.write_all(&out).map_err(|_| Closed)
}

fn serve_sdh(s: &Shared, t: &mut dyn Transport) {
    let crc = t.uses_crc();
    let mut lines = LineAssembler::new();
    let mut bin: Vec<u8> = Vec::new();
    let mut buf = [0u8; 512];
    while !s.stopping() {
        let n = match t.read_timeout(&mut buf, Duration::from_millis(20)) {
            Ok(n) => n,
            Err(_) => return,
        };
        for &b in &buf[..n] {
            if !bin.is_empty() || (lines.pending() == 0 && b >= 0x80) {
                bin.push(b);
                if bin.len() < 2 {
                    continue;
                }
                let total = binary::request_len(bin[1]);
                if total > MAX_REQUEST_LEN {
                    bin.clear();
                    continue;
                }
                if bin.len() < total {
                    continue;
                }
                let frame = std::mem::take(&mut bin);
                let reply = match binary::decode_request(&frame, crc) {
                    Ok(req) => {
                        let (status, values) = lock(&s.sdh).handle_binary(&req);
                        Some((
                            req.command,
                            binary::encode_response(req.command, status, &values, crc),
                        ))
                    }
                    Err(_) => BinaryCommand::from_code(frame[0]).map(|c| {
                        (
                            c,
                            binary::encode_response(c, codes::CRC_ERROR, &[0.0; 7], crc),
                        )
                    }),
                };
                if let Some((cmd, bytes)) = reply
                    && send_sdh(s, t, bytes, ReplyKind::Binary(cmd)).is_err()
                {
                    return;
                }
            } else if let Some(line) = lines.push_checked(b) {
                let replies = match line {
                    Ok(line) => lock(&s.sdh).handle_ascii(&line),
                    Err(_) => vec![format!("E{}", codes::MAX_COMMANDLINE_EXCEEDED)],
                };
                let mut bytes = Vec::new();
                for r in replies {
                    bytes.extend_from_slice(r.as_bytes());
                    bytes.extend_from_slice(b"\r\n");
                }
                if send_sdh(s, t, bytes, ReplyKind::Ascii).is_err() {
                    return;
                }
            }
        }
    }
}

fn send_dsa(s: &Shared, t: &mut dyn Transport, bytes: Vec<u8>) -> Result<(), Closed> {
    let action = lock(&s.dsa_faults).apply(&bytes);
    if action != FaultAction::Pass {
        lock(&s.sdh).report.faults_injected += 1;
    }
    let out = match action {
        // The error code is already in the acknowledgement (see `serve_dsa`).
        FaultAction::Pass | FaultAction::ErrorReply => bytes,
        FaultAction::Replace(b) => b,
        FaultAction::Silence => return Ok(()),
        FaultAction::Disconnect => return Err(Closed),
        FaultAction::CrcError => {
            let mut b = bytes;
            if let Some(last) = b.last_mut() {
                *last ^= 0xFF;
            }
            b
        }
    };
    t.write_all(&out).map_err(|_| Closed)
}

fn send_frame(s: &Shared, t: &mut dyn Transport, rle: bool) -> Result<(), Closed> {
    // Stamped with the emulator clock (the simulated time the frame shows), not the wall
    // clock: a client pacing itself on frame timestamps follows the physics even when the
    // physics lags behind real time on a loaded machine.
    let (frame, t_s) = {
        let mut fw = lock(&s.sdh);
        let f = fw.hand_mut().read_tactile();
        fw.report.frames_sent += 1;
        (f, fw.time_s)
    };
    let mut frame = frame.unwrap_or_default();
    tactile::apply_static_mask(&mut frame);
    frame.timestamp_ms = (t_s * 1000.0) as u32;
    send_dsa(s, t, tactile::frame_packet(&frame, rle))
}

fn serve_dsa_inner(s: &Shared, t: &mut dyn Transport, probe: bool) -> Result<(), Closed> {
    let boot = s.config.boot_delay_s;
    let mut parser = PacketParser::new();
    let mut mode = DsaMode::default();
    let mut next_frame = s.wall_s();
    let mut buf = [0u8; 1024];
    while !s.stopping() {
        let now = s.wall_s();
        if !probe
            && boot > 0.0
            && now >= boot * 7.0 / 8.0
            && !s.noise_sent.swap(true, Ordering::Relaxed)
        {
            let noise: Vec<u8> = PRESENCE_QUERY.repeat(3);
            t.write_all(&noise).map_err(|_| Closed)?;
        }
        let booted = now >= boot;
        let n = t
            .read_timeout(&mut buf, Duration::from_millis(2))
            .map_err(|_| Closed)?;
        parser.push(&buf[..n]);
        while let Some(r) = parser.next_packet() {
            let Ok(p) = r else { continue };
            lock(&s.sdh).report.dsa_packets += 1;
            if !booted {
                continue;
            }
            let error_reply =
                lock(&s.dsa_faults).kind() == Some(super::faults::FaultKind::ErrorReply);
            let streaming = matches!(mode.mode, Acquisition::Push { .. });
            if streaming {
                // A push-mode frame arrives between the command and its acknowledgement.
                send_frame(s, t, mode.rle)?;
            }
            if let Some(reply) = tactile::handle_packet(&p, &mut mode, u16::from(error_reply)) {
                send_dsa(s, t, reply)?;
            }
            if mode.mode == Acquisition::Single {
                send_frame(s, t, mode.rle)?;
                mode.mode = Acquisition::Stop;
            }
            if matches!(mode.mode, Acquisition::Push { .. }) && !streaming {
                next_frame = s.wall_s();
            }
        }
        if booted && matches!(mode.mode, Acquisition::Push { .. }) && s.wall_s() >= next_frame {
            send_frame(s, t, mode.rle)?;
            next_frame += PUSH_PERIOD_S;
            if s.wall_s() > next_frame + PUSH_PERIOD_S {
                next_frame = s.wall_s() + PUSH_PERIOD_S;
            }
        }
    }
    Ok(())
}
