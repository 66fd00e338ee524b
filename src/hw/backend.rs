//! `Sdh2Hand`: the real SDH2 (or the virtual one) behind the [`HandBackend`] trait.

use super::dsa::link::{DsaInfo, DsaLink, DsaStats};
use super::dsa::packet::Acquisition;
use super::link_error::LinkError;
use super::options::{Connection, HardwareConfig, HardwareOptions, Sdh2Settings};
use super::sdh::link::{LinkStats, SdhLink};
use super::sdh::types::{AxisState, ControllerKind, VelocityProfile};
use super::transport::{SerialTransport, TcpTransport, Transport, TransportError};
use crate::backend::{BackendError, GroundTruth, HandBackend, SafetyError};
use crate::hand::{Axis, JointLimits, JointVector, NUM_AXES};
use crate::tactile::TactileFrame;
use std::time::{Duration, Instant};

/// Device names used in error messages.
pub const JOINT_DEVICE: &str = "joint controller";
/// Tactile-link reconnects allowed per run before a fault ends it.
pub const MAX_TACTILE_RECONNECTS: u32 = 3;
/// Device names used in error messages.
pub const TACTILE_DEVICE: &str = "tactile controller";
/// How far the control loop may run ahead of the tactile controller's clock, ms (one push
/// frame period and a little): beyond it `advance` waits for the device.
const DEVICE_LEAD_MS: f64 = 40.0;
/// Joints that moved less than this since the previous cycle count as still, deg; then the
/// cycle's tactile frame must have been captured after the joints were read.
const STILL_DEG: f64 = 0.01;

/// The real hand: a joint-controller link and a tactile-controller link.
pub struct Sdh2Hand {
    sdh: SdhLink,
    dsa: DsaLink,
    dsa_info: DsaInfo,
    version: String,
    limits: JointLimits,
    rle: bool,
    framerate_hz: u16,
    tactile_reconnects: u32,
    last_targets_deg: Option<[f64; NUM_AXES]>,
    fresh_actual: Option<JointVector>,
    start: Instant,
    next_cycle: Instant,
    stopped: bool,
    clock: DeviceClock,
    /// Joints of the previous cycle and the newest frame timestamp when they were read.
    prev_joints: Option<JointVector>,
    frame_ms_at_joints: Option<u32>,
    still: bool,
}

/// The tactile controller's clock (frame timestamps, ms), unwrapped, and the device time the
/// control loop has reached: time belongs to the device, so a lagging device (the virtual hand
/// on a loaded machine) slows the loop down instead of changing what it sees.
#[derive(Debug, Clone, Copy, Default)]
struct DeviceClock {
    last_raw_ms: Option<u32>,
    now_ms: f64,
    target_ms: Option<f64>,
}

impl DeviceClock {
    fn observe(&mut self, raw_ms: Option<u32>) {
        let Some(raw) = raw_ms else { return };
        if let Some(last) = self.last_raw_ms {
            // Wrapping difference; a jump backwards (a controller restart) is ignored.
            let d = raw.wrapping_sub(last);
            if d < u32::MAX / 2 {
                self.now_ms += f64::from(d);
            }
        }
        self.last_raw_ms = Some(raw);
    }
}

fn sdh_err(e: LinkError) -> BackendError {
    e.into_backend(JOINT_DEVICE)
}

fn dsa_err(e: LinkError) -> BackendError {
    e.into_backend(TACTILE_DEVICE)
}

fn open_err(device: &'static str) -> impl Fn(TransportError) -> BackendError {
    move |e| BackendError::Communication {
        device,
        detail: e.to_string(),
    }
}

/// The joint and tactile transports.
type TransportPair = (Box<dyn Transport>, Box<dyn Transport>);

fn open_transports(cfg: &HardwareConfig) -> Result<TransportPair, BackendError> {
    match &cfg.connection {
        Connection::Tcp {
            host,
            sdh_port,
            dsa_port,
        } => {
            let sdh = TcpTransport::connect(host, *sdh_port, cfg.read_timeout)
                .map_err(open_err(JOINT_DEVICE))?;
            let dsa = TcpTransport::connect(host, *dsa_port, cfg.read_timeout)
                .map_err(open_err(TACTILE_DEVICE))?;
            Ok((Box::new(sdh), Box::new(dsa)))
        }
        Connection::Serial { sdh, dsa } => {
            let s = SerialTransport::open(sdh).map_err(open_err(JOINT_DEVICE))?;
            let d = SerialTransport::open(dsa).map_err(open_err(TACTILE_DEVICE))?;
            Ok((Box::new(s), Box::new(d)))
        }
    }
}

/// Clamp reported actual angles into the limits (they can read slightly outside, gotcha 6).
fn clamp_actual(limits: &JointLimits, deg: [f64; NUM_AXES]) -> JointVector {
    limits.clamp(&JointVector::from_deg(deg))
}

impl Sdh2Hand {
    /// Validate `args` and connect. Validation errors surface as a communication error here;
    /// call [`HardwareOptions::validate`] first to report them as usage errors.
    pub fn connect(
        args: &HardwareOptions,
        settings: &Sdh2Settings,
    ) -> Result<Sdh2Hand, BackendError> {
        let cfg = args.validate().map_err(|e| BackendError::Communication {
            device: "hardware options",
            detail: e.to_string(),
        })?;
        Self::connect_config(&cfg, settings)
    }

    /// Connect with validated options: open both links, set the controller up, power on.
    pub fn connect_config(
        cfg: &HardwareConfig,
        settings: &Sdh2Settings,
    ) -> Result<Sdh2Hand, BackendError> {
        let (sdh_t, dsa_t) = open_transports(cfg)?;
        // The first connect after power-up can fail on fw 0.0.3.x (bug 1517): retry once.
        let mut sdh_t = Some(sdh_t);
        let mut sdh = None;
        for _ in 0..2 {
            let t = match sdh_t.take() {
                Some(t) => t,
                None => open_transports(cfg)?.0,
            };
            match SdhLink::open(t, cfg.read_timeout) {
                Ok(l) => {
                    sdh = Some(l);
                    break;
                }
                Err(e) if e.is_retryable() => continue,
                Err(e) => return Err(sdh_err(e)),
            }
        }
        let mut sdh = sdh.ok_or_else(|| BackendError::Communication {
            device: JOINT_DEVICE,
            detail: "no reply to `ver`: is the SDH really connected and powered?".into(),
        })?;
        let setup = Self::setup_joints(&mut sdh, settings);
        let version = match setup {
            Ok(v) => v,
            Err(e) => {
                let _ = shutdown_joints(&mut sdh);
                return Err(sdh_err(e));
            }
        };
        let dsa = DsaLink::open(dsa_t, cfg.read_timeout, cfg.tactile_boot_wait).and_then(
            |(mut l, info)| {
                let mode = Acquisition::Push {
                    framerate: settings.tactile_framerate_hz.max(1),
                };
                l.set_acquisition(mode, settings.tactile_rle)?;
                Ok((l, info))
            },
        );
        let (dsa, dsa_info) = match dsa {
            Ok(d) => d,
            Err(e) => {
                let _ = shutdown_joints(&mut sdh);
                return Err(dsa_err(e));
            }
        };
        let limits = JointLimits::sdh2();
        let mut hand = Sdh2Hand {
            sdh,
            dsa,
            dsa_info,
            version,
            limits,
            rle: settings.tactile_rle,
            framerate_hz: settings.tactile_framerate_hz.max(1),
            tactile_reconnects: 0,
            last_targets_deg: None,
            fresh_actual: None,
            start: Instant::now(),
            next_cycle: Instant::now(),
            stopped: false,
            clock: DeviceClock::default(),
            prev_joints: None,
            frame_ms_at_joints: None,
            still: false,
        };
        if let Err(e) = hand.power_on() {
            let _ = hand.stop();
            return Err(e);
        }
        Ok(hand)
    }

    /// `ver`, limits, controller type, velocity profile, velocities, accelerations and
    /// current limits. Returns the firmware version.
    fn setup_joints(sdh: &mut SdhLink, s: &Sdh2Settings) -> Result<String, LinkError> {
        let version = sdh.firmware_version().to_string();
        let vlim = sdh.velocity_limits()?;
        let alim = sdh.acceleration_limits()?;
        sdh.set_controller(ControllerKind::Pose)?;
        sdh.set_velocity_profile(VelocityProfile::Ramp)?;
        let positive = |v: f64| if v.is_finite() { v.max(0.0) } else { 0.0 };
        let acc = std::array::from_fn(|i| positive(s.acceleration_deg_s2).min(alim[i]));
        let vel = std::array::from_fn(|i| positive(s.velocity_deg_s).min(vlim[i]));
        // Accelerations before velocities (gotcha 3), always all 7 values (gotcha 2).
        sdh.set_accelerations(&acc)?;
        sdh.set_velocities(&vel)?;
        let amps = positive(s.move_current_a).min(1.0);
        sdh.set_current_limits(&[amps; NUM_AXES])?;
        Ok(version)
    }

    /// Hold the current pose as target, then enable the axes.
    fn power_on(&mut self) -> Result<(), BackendError> {
        let actual = self.sdh.actual_angles().map_err(sdh_err)?;
        let hold = clamp_actual(&self.limits, actual).to_deg();
        self.sdh.set_targets(&hold).map_err(sdh_err)?;
        self.last_targets_deg = Some(hold);
        self.sdh.set_power(&[true; NUM_AXES]).map_err(sdh_err)?;
        self.start = Instant::now();
        self.next_cycle = self.start;
        Ok(())
    }

    /// Firmware version string reported by `ver`.
    pub fn firmware_version(&self) -> &str {
        &self.version
    }

    /// What the tactile controller reported on connect.
    pub fn tactile_info(&self) -> &DsaInfo {
        &self.dsa_info
    }

    /// Joint-link counters.
    pub fn joint_link_stats(&self) -> LinkStats {
        self.sdh.stats()
    }

    /// Tactile-link counters.
    pub fn tactile_link_stats(&self) -> DsaStats {
        self.dsa.stats()
    }

    /// Whether frames are requested run-length encoded.
    pub fn uses_rle(&self) -> bool {
        self.rle
    }

    /// Run a tactile operation; on a link fault reconnect once (at most
    /// [`MAX_TACTILE_RECONNECTS`] times per run) and try again, else report the fault.
    fn with_tactile<T>(
        &mut self,
        op: impl Fn(&mut DsaLink) -> Result<T, LinkError>,
    ) -> Result<T, BackendError> {
        match op(&mut self.dsa) {
            Ok(v) => Ok(v),
            Err(first) if self.tactile_reconnects < MAX_TACTILE_RECONNECTS => {
                self.tactile_reconnects += 1;
                let mode = Acquisition::Push {
                    framerate: self.framerate_hz,
                };
                self.dsa.reconnect(mode, self.rle).map_err(|e| {
                    dsa_err(LinkError::Protocol {
                        command: "reconnect".into(),
                        detail: format!("{first}; then {e}"),
                    })
                })?;
                op(&mut self.dsa).map_err(dsa_err)
            }
            Err(e) => Err(dsa_err(e)),
        }
    }

    /// Axis states (`state`).
    pub fn axis_states(&mut self) -> Result<[AxisState; NUM_AXES], BackendError> {
        self.sdh.axis_states().map_err(sdh_err)
    }

    /// The 9 temperatures, deg C.
    pub fn temperatures(&mut self) -> Result<[f64; 9], BackendError> {
        self.sdh.temperatures().map_err(sdh_err)
    }
}

/// `stop`, then all axes off. Both are attempted even if the first fails; on a broken link the
/// transport is reopened once and both are sent again.
fn shutdown_joints(sdh: &mut SdhLink) -> Result<(), LinkError> {
    let once = |sdh: &mut SdhLink| -> Result<(), LinkError> {
        let stop = sdh.stop();
        let off = sdh.set_power(&[false; NUM_AXES]);
        stop.and(off)
    };
    sdh.set_attempts(1);
    let result = match once(sdh) {
        Ok(()) => Ok(()),
        Err(_) => sdh.reopen().and_then(|()| once(sdh)),
    };
    sdh.set_attempts(super::sdh::link::ATTEMPTS);
    result
}

/// No ground truth: a real hand's answers.
impl GroundTruth for Sdh2Hand {}

impl HandBackend for Sdh2Hand {
    fn name(&self) -> &'static str {
        "sdh2"
    }

    fn joint_limits(&self) -> JointLimits {
        self.limits
    }

    /// Actual angles; also notes the newest tactile timestamp at this moment, so that
    /// `read_tactile` can insist on a frame captured after it when the joints are still.
    fn read_joints(&mut self) -> Result<JointVector, BackendError> {
        let q = match self.fresh_actual.take() {
            Some(q) => q,
            None => {
                let deg = self.sdh.actual_angles().map_err(sdh_err)?;
                clamp_actual(&self.limits, deg)
            }
        };
        self.with_tactile(DsaLink::poll)?;
        self.frame_ms_at_joints = self.dsa.newest_timestamp_ms();
        self.still = self.prev_joints.is_some_and(|p| {
            Axis::ALL
                .iter()
                .all(|&a| (p.get(a) - q.get(a)).abs().to_degrees() <= STILL_DEG)
        });
        self.prev_joints = Some(q);
        Ok(q)
    }

    /// Sends all 7 targets with `tpap` (clamped into the limits; non-finite targets are
    /// refused) and starts the move with `m` when they changed.
    fn command_targets(&mut self, targets: &JointVector) -> Result<(), BackendError> {
        if let Some(axis) = Axis::ALL.into_iter().find(|&a| !targets.get(a).is_finite()) {
            return Err(SafetyError::NonFinite { axis }.into());
        }
        let deg = self.limits.clamp(targets).to_deg();
        let actual = self.sdh.set_targets_get_actual(&deg).map_err(sdh_err)?;
        if self.last_targets_deg != Some(deg) {
            self.sdh.move_to_targets().map_err(sdh_err)?;
            self.last_targets_deg = Some(deg);
        }
        self.fresh_actual = Some(clamp_actual(&self.limits, actual));
        Ok(())
    }

    /// The newest frame. When the joints read still this cycle, a frame captured after they
    /// were read (a newer controller timestamp): the controller judges "settled" on still
    /// joints and then senses, so it never senses on a frame from before the move settled.
    fn read_tactile(&mut self) -> Result<TactileFrame, BackendError> {
        let mut frame = self.with_tactile(DsaLink::latest_frame)?;
        if self.still
            && let Some(seen) = self.frame_ms_at_joints
        {
            let newer =
                |f: &TactileFrame| f.timestamp_ms.wrapping_sub(seen).wrapping_sub(1) < u32::MAX / 2;
            // Bounded: a controller whose clock stands still cannot hold the loop here.
            for _ in 0..4 {
                if newer(&frame) {
                    break;
                }
                frame = self.with_tactile(DsaLink::wait_frame)?;
            }
        }
        self.clock.observe(Some(frame.timestamp_ms));
        Ok(frame)
    }

    /// Waits until the next control cycle, draining tactile input meanwhile: `dt_s` in real
    /// time, and until the tactile controller's clock is within `DEVICE_LEAD_MS` of the
    /// loop's device time (`dt_s` further than the previous cycle's).
    fn advance(&mut self, dt_s: f64) -> Result<(), BackendError> {
        let dt = if dt_s.is_finite() && dt_s > 0.0 {
            Duration::from_secs_f64(dt_s.min(10.0))
        } else {
            Duration::ZERO
        };
        self.fresh_actual = None;
        self.next_cycle += dt;
        let now = Instant::now();
        if self.next_cycle < now {
            // Late: do not try to catch up with a burst of cycles.
            self.next_cycle = now;
        }
        let target = self.clock.target_ms.map_or(self.clock.now_ms, |t| {
            let t = t + dt.as_secs_f64() * 1000.0;
            // Late too: the device went on meanwhile.
            t.max(self.clock.now_ms - DEVICE_LEAD_MS)
        });
        self.clock.target_ms = Some(target);
        let give_up = Instant::now() + dt + self.dsa.timeout();
        loop {
            self.with_tactile(DsaLink::poll)?;
            self.clock.observe(self.dsa.newest_timestamp_ms());
            let now = Instant::now();
            let device_ready = self.clock.now_ms >= target - DEVICE_LEAD_MS;
            if now >= self.next_cycle && device_ready {
                return Ok(());
            }
            if now >= give_up {
                return Err(dsa_err(LinkError::Timeout {
                    command: "tactile clock (frame timestamps stopped advancing)".into(),
                    timeout_ms: (give_up - self.next_cycle).as_millis() as u64,
                }));
            }
            let wait = if now < self.next_cycle {
                self.next_cycle - now
            } else {
                Duration::from_millis(1)
            };
            std::thread::sleep(wait.min(Duration::from_millis(5)));
        }
    }

    fn stop(&mut self) -> Result<(), BackendError> {
        if self.stopped {
            return Ok(());
        }
        let _ = self.dsa.set_acquisition(Acquisition::Stop, self.rle);
        shutdown_joints(&mut self.sdh).map_err(sdh_err)?;
        self.stopped = true;
        Ok(())
    }

    fn elapsed_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

impl Drop for Sdh2Hand {
    fn drop(&mut self) {
        let _ = self.stop();
    }
}
