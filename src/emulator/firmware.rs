//! The virtual joint controller: SDH firmware semantics (fact sheet 2 and 6) over any
//! [`HandBackend`], which it steps in (scaled) real time.

use super::report::{CommandRecord, EmulatorReport};
use crate::backend::HandBackend;
use crate::hand::{JointLimits, JointVector, NUM_AXES};
use crate::hw::sdh::ascii::codes;
use crate::hw::sdh::binary::{BINARY_VALUES, BinaryCommand, BinaryRequest};
use crate::hw::sdh::types::AxisState;

/// Firmware velocity limits reported by `vlim`, deg/s (SDHLibrary-python's virtual port).
pub const VLIM_DEG_S: [f64; NUM_AXES] = [83.0, 140.0, 200.0, 140.0, 200.0, 140.0, 200.0];
/// Firmware acceleration limits reported by `alim`, deg/s^2 (the library defaults).
pub const ALIM_DEG_S2: [f64; NUM_AXES] = [5000.0, 400.0, 1500.0, 400.0, 1500.0, 400.0, 1500.0];
/// Version string reported by `ver`.
pub const FIRMWARE_VERSION: &str = "0.0.3.3";
/// Pose-controller default velocity after `con`, deg/s.
const DEFAULT_VELOCITY: f64 = 40.0;
/// Default acceleration after `con`, deg/s^2.
const DEFAULT_ACCELERATION: f64 = 100.0;
/// An axis is at its target within this many degrees (the library's `eps`, its largest
/// reporting error; the firmware's own tolerance is not published).
pub const POSITION_TOLERANCE_DEG: f64 = 0.5;
/// Time the virtual hand's servo is given, after the set-point reached the target, to bring
/// the axis within [`POSITION_TOLERANCE_DEG`]; part of every move duration `m` reports, so
/// that a client sleeping that long (the library's sequential move) finds the axes there.
pub const SETTLE_S: f64 = 0.25;
/// Below this speed an axis short of its target after [`SETTLE_S`] counts as blocked, deg/s.
const BLOCKED_SPEED_DEG_S: f64 = 1.0;

/// The firmware's state plus the simulated hand it drives.
pub struct VirtualSdh {
    hand: Box<dyn HandBackend + Send>,
    limits: JointLimits,
    targets_deg: [f64; NUM_AXES],
    motion_target_deg: [f64; NUM_AXES],
    setpoint_deg: [f64; NUM_AXES],
    velocity_deg_s: [f64; NUM_AXES],
    accel_deg_s2: [f64; NUM_AXES],
    power: [bool; NUM_AXES],
    controller: u8,
    profile: u8,
    currents_a: [[f64; NUM_AXES]; 3],
    temps_c: [f64; 9],
    actual_deg: [f64; NUM_AXES],
    actual_vel_deg_s: [f64; NUM_AXES],
    /// Emulator time at which each axis' set-point reached its move target (`None` while it
    /// ramps).
    arrived_s: [Option<f64>; NUM_AXES],
    /// Reference velocity of the velocity controllers, deg/s.
    ref_vel_deg_s: [f64; NUM_AXES],
    /// Emit `@` debug lines before `m` replies (firmware before 0.0.3.1).
    pub debug_lines: bool,
    /// Absolute-encoder error added to reported angles, deg: `+e` on even axes, `-e` on odd
    /// ones, so angles at a limit read slightly outside it (gotcha 6).
    pub encoder_error_deg: f64,
    /// What was received.
    pub report: EmulatorReport,
    /// Emulator clock, s.
    pub time_s: f64,
}

fn deg(q: &JointVector) -> [f64; NUM_AXES] {
    q.to_deg()
}

impl VirtualSdh {
    /// Wrap a hand (its current angles become the targets).
    pub fn new(mut hand: Box<dyn HandBackend + Send>) -> VirtualSdh {
        let limits = hand.joint_limits();
        let actual = hand
            .read_joints()
            .map(|q| deg(&q))
            .unwrap_or([0.0; NUM_AXES]);
        let mut fw = VirtualSdh {
            hand,
            limits,
            targets_deg: actual,
            motion_target_deg: actual,
            setpoint_deg: actual,
            velocity_deg_s: [DEFAULT_VELOCITY; NUM_AXES],
            accel_deg_s2: [DEFAULT_ACCELERATION; NUM_AXES],
            power: [false; NUM_AXES],
            controller: 0,
            profile: 0,
            currents_a: [[0.5; NUM_AXES]; 3],
            temps_c: [30.0; 9],
            actual_deg: actual,
            actual_vel_deg_s: [0.0; NUM_AXES],
            arrived_s: [Some(0.0); NUM_AXES],
            ref_vel_deg_s: [0.0; NUM_AXES],
            debug_lines: false,
            encoder_error_deg: 0.0,
            report: EmulatorReport::default(),
            time_s: 0.0,
        };
        // Targets are what `p` reports back: inside the limits, like every reported angle.
        fw.targets_deg = fw.clamped_actual();
        fw
    }

    /// Start over on a fresh hand (a new client connection): firmware state as after power-up
    /// (axes off, pose controller, default velocities), the hand's angles as targets. The
    /// report, the clock and the fault-emulation settings carry over.
    pub fn replace_hand(&mut self, hand: Box<dyn HandBackend + Send>) {
        let mut fresh = VirtualSdh::new(hand);
        fresh.debug_lines = self.debug_lines;
        fresh.encoder_error_deg = self.encoder_error_deg;
        fresh.time_s = self.time_s;
        fresh.arrived_s = [Some(self.time_s); NUM_AXES];
        fresh.report = std::mem::take(&mut self.report);
        *self = fresh;
    }

    /// The joint targets the clients have set, deg.
    pub fn targets_deg(&self) -> [f64; NUM_AXES] {
        self.targets_deg
    }

    /// The simulated hand.
    pub fn hand(&self) -> &dyn HandBackend {
        self.hand.as_ref()
    }

    /// The simulated hand, mutably (the tactile server reads frames from it).
    pub fn hand_mut(&mut self) -> &mut (dyn HandBackend + Send) {
        self.hand.as_mut()
    }

    /// Advance the firmware and the hand by `dt_s`: move the set-point of every powered axis
    /// (pose controller: toward its move target at its target velocity; velocity
    /// controllers: at the reference velocity, within the limits), then step the hand.
    pub fn step(&mut self, dt_s: f64) -> Result<(), crate::backend::BackendError> {
        let (lower, upper) = (self.limits_deg(false), self.limits_deg(true));
        for i in 0..NUM_AXES {
            if self.power[i] && self.controller == 0 {
                let max = self.velocity_deg_s[i].abs() * dt_s;
                let d = (self.motion_target_deg[i] - self.setpoint_deg[i]).clamp(-max, max);
                self.setpoint_deg[i] += d;
                if self.arrived_s[i].is_none()
                    && (self.setpoint_deg[i] - self.motion_target_deg[i]).abs() <= 1e-9
                {
                    self.arrived_s[i] = Some(self.time_s + dt_s);
                }
            } else if self.power[i] {
                let target = self.velocity_deg_s[i];
                self.ref_vel_deg_s[i] = if self.controller == 1 {
                    target
                } else {
                    let dv = self.accel_deg_s2[i] * dt_s;
                    self.ref_vel_deg_s[i] + (target - self.ref_vel_deg_s[i]).clamp(-dv, dv)
                };
                self.setpoint_deg[i] =
                    (self.setpoint_deg[i] + self.ref_vel_deg_s[i] * dt_s).clamp(lower[i], upper[i]);
                self.motion_target_deg[i] = self.setpoint_deg[i];
            }
            let heat = if self.power[i] { 0.02 } else { -0.01 };
            self.temps_c[i] = (self.temps_c[i] + heat * dt_s).max(30.0);
        }
        // The set-point goes to the hand's own servo: the simulated SDH2 has the position
        // loop (PI with the library's velocity/acceleration limits), as the real one has.
        self.hand
            .command_targets(&JointVector::from_deg(self.setpoint_deg))?;
        self.hand.advance(dt_s)?;
        let now = deg(&self.hand.read_joints()?);
        for ((vel, new), old) in self
            .actual_vel_deg_s
            .iter_mut()
            .zip(&now)
            .zip(&self.actual_deg)
        {
            *vel = if dt_s > 0.0 { (new - old) / dt_s } else { 0.0 };
        }
        self.actual_deg = now;
        self.time_s += dt_s;
        Ok(())
    }

    /// Position limits in degrees (`upper` or lower), rounded to 1e-6 deg so that an exact
    /// limit survives the radian round trip.
    fn limits_deg(&self, upper: bool) -> [f64; NUM_AXES] {
        let l = if upper {
            &self.limits.upper
        } else {
            &self.limits.lower
        };
        deg(l).map(|x| (x * 1e6).round() / 1e6)
    }

    /// Actual angles clamped into the position limits, deg.
    fn clamped_actual(&self) -> [f64; NUM_AXES] {
        let (lower, upper) = (self.limits_deg(false), self.limits_deg(true));
        std::array::from_fn(|i| self.actual_deg[i].clamp(lower[i], upper[i]))
    }

    /// Actual angles as the encoders report them: within the position limits (the vendor
    /// library range-checks angles a client sends back as targets), plus the configured
    /// encoder error (`+e` on even, `-e` on odd axes; 0 unless asked for, gotcha 6).
    fn reported_actual(&self) -> [f64; NUM_AXES] {
        let e = self.encoder_error_deg;
        let a = self.clamped_actual();
        std::array::from_fn(|i| a[i] + if i.is_multiple_of(2) { e } else { -e })
    }

    fn axis_state(&self, i: usize) -> AxisState {
        if !self.power[i] {
            return AxisState::Disabled;
        }
        if self.controller != 0 {
            return if self.ref_vel_deg_s[i] != 0.0 || self.velocity_deg_s[i] != 0.0 {
                AxisState::SpeedMode
            } else {
                AxisState::Idle
            };
        }
        let Some(arrived) = self.arrived_s[i] else {
            return AxisState::Positioning;
        };
        let short = self.motion_target_deg[i] - self.actual_deg[i];
        if short.abs() <= POSITION_TOLERANCE_DEG {
            AxisState::Idle
        } else if self.time_s - arrived >= SETTLE_S
            && self.actual_vel_deg_s[i].abs() < BLOCKED_SPEED_DEG_S
        {
            // Held off its target (by an object, say): blocked in the direction it moved.
            if short > 0.0 {
                AxisState::CwBlocked
            } else {
                AxisState::CcwBlocked
            }
        } else {
            AxisState::Positioning
        }
    }

    fn axis_states(&self) -> [f32; BINARY_VALUES] {
        std::array::from_fn(|i| f32::from(self.axis_state(i).code()))
    }

    fn record(&mut self, name: &str, values: Option<[f64; NUM_AXES]>, binary: bool) {
        let rec = CommandRecord {
            t_s: self.time_s,
            name: name.to_string(),
            values,
            binary,
        };
        self.report.record(rec, &self.limits);
    }

    fn in_limits(&self, v: &[f64; NUM_AXES]) -> bool {
        self.limits.contains(&JointVector::from_deg(*v), 1e-5)
    }

    /// Expected duration of a move from the set-points to the targets, s: the ramp of the
    /// slowest axis plus [`SETTLE_S`] (0 when every powered axis is at its target already).
    fn move_duration(&self) -> f64 {
        let mut ramp = 0.0f64;
        let mut off = false;
        for i in (0..NUM_AXES).filter(|&i| self.power[i]) {
            let d = (self.targets_deg[i] - self.setpoint_deg[i]).abs();
            ramp = ramp.max(d / self.velocity_deg_s[i].abs().max(1e-6));
            off |= d > 1e-9
                || (self.targets_deg[i] - self.actual_deg[i]).abs() > POSITION_TOLERANCE_DEG;
        }
        if off { ramp + SETTLE_S } else { 0.0 }
    }

    /// `m`: start moving the powered axes to their targets; returns the expected duration, s.
    fn start_move(&mut self) -> Result<f64, u8> {
        if !self.power.iter().any(|&p| p) {
            return Err(codes::AXIS_DISABLED);
        }
        let t = self.move_duration();
        for i in (0..NUM_AXES).filter(|&i| self.power[i]) {
            self.motion_target_deg[i] = self.targets_deg[i];
            if (self.motion_target_deg[i] - self.setpoint_deg[i]).abs() > 1e-9 {
                self.arrived_s[i] = None;
            } else {
                self.arrived_s[i] = Some(self.time_s);
            }
        }
        Ok(t)
    }

    fn stop_motion(&mut self) {
        let _ = self.hand.stop();
        if let Ok(q) = self.hand.read_joints() {
            self.actual_deg = deg(&q);
        }
        self.setpoint_deg = self.actual_deg;
        self.motion_target_deg = self.actual_deg;
        self.ref_vel_deg_s = [0.0; NUM_AXES];
        self.arrived_s = [Some(self.time_s); NUM_AXES];
    }

    fn set_power(&mut self, v: &[f64; NUM_AXES]) {
        for (i, &x) in v.iter().enumerate() {
            let on = x != 0.0;
            if on && !self.power[i] {
                // Enabling holds the current angle.
                self.setpoint_deg[i] = self.actual_deg[i];
                self.motion_target_deg[i] = self.actual_deg[i];
                self.arrived_s[i] = Some(self.time_s);
                self.ref_vel_deg_s[i] = 0.0;
            }
            self.power[i] = on;
        }
        if self.power.iter().all(|&p| !p) {
            self.stop_motion();
        }
    }

    fn set_velocities(&mut self, v: &[f64; NUM_AXES]) -> Result<(), u8> {
        let pose = self.controller == 0;
        let ok = v
            .iter()
            .zip(&VLIM_DEG_S)
            .all(|(x, lim)| x.is_finite() && x.abs() <= lim + 1e-6 && (!pose || *x >= 0.0));
        if !ok {
            return Err(codes::RANGE_ERROR);
        }
        self.velocity_deg_s = *v;
        Ok(())
    }

    /// Handle one binary request; returns (status, values).
    pub fn handle_binary(&mut self, req: &BinaryRequest) -> (u8, [f32; BINARY_VALUES]) {
        let p = req.params.map(|p| p.map(f64::from));
        self.record(req.command.name(), p, true);
        let f = |v: &[f64; NUM_AXES]| v.map(|x| x as f32);
        let ok = codes::SUCCESS;
        match (req.command, p) {
            (BinaryCommand::P, Some(v)) | (BinaryCommand::Tpap, Some(v)) => {
                if !self.in_limits(&v) {
                    return (codes::RANGE_ERROR, f(&self.targets_deg));
                }
                self.targets_deg = v;
                let out = if req.command == BinaryCommand::P {
                    self.targets_deg
                } else {
                    self.reported_actual()
                };
                (ok, f(&out))
            }
            (BinaryCommand::P, None) => (ok, f(&self.targets_deg)),
            (BinaryCommand::Pos, _) | (BinaryCommand::Tpap, None) => {
                (ok, f(&self.reported_actual()))
            }
            (BinaryCommand::V, Some(v)) => match self.set_velocities(&v) {
                Ok(()) => (ok, f(&self.velocity_deg_s)),
                Err(code) => (code, f(&self.velocity_deg_s)),
            },
            (BinaryCommand::V, None) => (ok, f(&self.velocity_deg_s)),
            (BinaryCommand::Tvav, Some(v)) => match self.set_velocities(&v) {
                Ok(()) => (ok, f(&self.actual_vel_deg_s)),
                Err(code) => (code, f(&self.actual_vel_deg_s)),
            },
            (BinaryCommand::Vel, _) | (BinaryCommand::Tvav, None) => {
                (ok, f(&self.actual_vel_deg_s))
            }
            (BinaryCommand::Rvel, _) => (ok, f(&self.ref_vel_deg_s)),
            (BinaryCommand::A, Some(v)) => {
                if v.iter()
                    .zip(&ALIM_DEG_S2)
                    .any(|(x, l)| !(x.is_finite() && *x >= 0.0 && *x <= l + 1e-6))
                {
                    return (codes::RANGE_ERROR, f(&self.accel_deg_s2));
                }
                self.accel_deg_s2 = v;
                (ok, f(&v))
            }
            (BinaryCommand::A, None) => (ok, f(&self.accel_deg_s2)),
            (BinaryCommand::State, _) => (ok, self.axis_states()),
            (BinaryCommand::Ilim, Some(v)) => {
                if v.iter().any(|x| !(0.0..=1.0).contains(x)) {
                    return (codes::RANGE_ERROR, f(&self.currents_a[0]));
                }
                self.currents_a[0] = v;
                (ok, f(&v))
            }
            (BinaryCommand::Ilim, None) => (ok, f(&self.currents_a[0])),
            (BinaryCommand::Power, Some(v)) => {
                self.set_power(&v);
                (ok, f(&self.power.map(|b| f64::from(u8::from(b)))))
            }
            (BinaryCommand::Power, None) => (ok, f(&self.power.map(|b| f64::from(u8::from(b))))),
        }
    }

    /// Handle one ASCII command line; returns the reply lines (without line ends).
    pub fn handle_ascii(&mut self, line: &str) -> Vec<String> {
        let line = line.trim_matches(|c: char| c == '\r' || c == '\n' || c == ' ');
        if line.is_empty() {
            // One reply line for every line, a blank one included: the vendor library opens
            // with `" "` + `"\r\n"` and reads one line (docs/vendor-protocol.md).
            return vec![format!("E{}", codes::NO_COMMAND)];
        }
        let (name, arg) = match line.split_once('=') {
            Some((n, a)) => (n.trim().to_ascii_lowercase(), Some(a.trim())),
            None => (line.to_ascii_lowercase(), None),
        };
        let nums: Option<Vec<f64>> = arg.map(|a| {
            a.split(',')
                .map(|s| s.trim().parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        });
        let vec7: Option<[f64; NUM_AXES]> = nums
            .as_ref()
            .and_then(|n| <[f64; NUM_AXES]>::try_from(n.as_slice()).ok());
        self.record(&name, vec7, false);
        if nums
            .as_ref()
            .is_some_and(|n| n.iter().any(|x| !x.is_finite()))
        {
            return vec![format!("E{}", codes::CMD_FORMAT_ERROR)];
        }
        let upper = name.to_ascii_uppercase();
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(",")
        };
        let reply = |v: &[f64]| vec![format!("{upper}={}", list(v))];
        let err = |c: u8| vec![format!("E{c}")];
        let need7 = |v: Option<[f64; NUM_AXES]>| v.ok_or(codes::NOT_ENOUGH_PARAMS);
        match (name.as_str(), arg) {
            ("ver", None) => vec![format!("VER={FIRMWARE_VERSION}")],
            ("ver_date", None) => vec!["VER_DATE=2026-01-01".into()],
            ("id", None) => vec!["ID=0".into()],
            ("sn", None) => vec!["SN=4242".into()],
            ("soc", None) => vec!["SOC=virtual".into()],
            ("numaxis", None) => vec!["NUMAXIS=7".into()],
            ("vlim", None) => reply(&VLIM_DEG_S),
            ("alim", None) => reply(&ALIM_DEG_S2),
            ("p_min", None) => reply(&deg(&self.limits.lower)),
            ("p_max", None) => reply(&deg(&self.limits.upper)),
            ("p_offset", None) => reply(&[0.0; NUM_AXES]),
            ("temp", None) => reply(&self.temps_c),
            ("pos", None) => reply(&self.reported_actual()),
            ("vel", None) => reply(&self.actual_vel_deg_s.clone()),
            ("state", None) => reply(&self.axis_states().map(f64::from)),
            ("p", None) => reply(&self.targets_deg.clone()),
            ("p", Some(_)) => match need7(vec7) {
                Ok(v) if self.in_limits(&v) => {
                    self.targets_deg = v;
                    reply(&v)
                }
                Ok(_) => err(codes::RANGE_ERROR),
                Err(c) => err(c),
            },
            ("v", None) => reply(&self.velocity_deg_s.clone()),
            ("v", Some(_)) => match need7(vec7).and_then(|v| self.set_velocities(&v).map(|()| v)) {
                Ok(v) => reply(&v),
                Err(c) => err(c),
            },
            ("power", None) => reply(&self.power.map(|b| f64::from(u8::from(b)))),
            ("power", Some(_)) => match need7(vec7) {
                Ok(v) => {
                    self.set_power(&v);
                    reply(&v)
                }
                Err(c) => err(c),
            },
            ("ilim" | "igrip" | "ihold", None) => {
                let k = ["ilim", "igrip", "ihold"]
                    .iter()
                    .position(|n| *n == name)
                    .unwrap_or(0);
                reply(&self.currents_a[k].clone())
            }
            ("ilim" | "igrip" | "ihold", Some(_)) => match need7(vec7) {
                Ok(v) if v.iter().all(|x| (0.0..=1.0).contains(x)) => {
                    let k = ["ilim", "igrip", "ihold"]
                        .iter()
                        .position(|n| *n == name)
                        .unwrap_or(0);
                    self.currents_a[k] = v;
                    reply(&v)
                }
                Ok(_) => err(codes::RANGE_ERROR),
                Err(c) => err(c),
            },
            ("m", None) => match self.start_move() {
                Ok(t) => {
                    let mut out = Vec::new();
                    if self.debug_lines {
                        out.push(format!("@max distance={:.2}, T={t:.2}s", t * 40.0));
                    }
                    out.push(format!("M={t:.3}"));
                    out
                }
                Err(c) => err(c),
            },
            ("get_duration", None) => {
                vec![format!("GET_DURATION={:.3}", self.move_duration())]
            }
            ("stop", None) => {
                self.stop_motion();
                vec!["STOP".into()]
            }
            ("vp", None) => vec![format!("VP={}", self.profile)],
            ("vp", Some(a)) => match a.parse::<u8>() {
                Ok(n @ 0..=1) => {
                    self.profile = n;
                    vec![format!("VP={n}")]
                }
                _ => err(codes::RANGE_ERROR),
            },
            ("con", None) => vec![format!("CON={}", self.controller)],
            ("con", Some(a)) => match a.parse::<u8>() {
                Ok(n @ 0..=2) => {
                    // Changing the controller resets the targets (fw >= 0.0.2.7).
                    self.controller = n;
                    self.velocity_deg_s = [if n == 0 { DEFAULT_VELOCITY } else { 0.0 }; NUM_AXES];
                    self.accel_deg_s2 = [DEFAULT_ACCELERATION; NUM_AXES];
                    self.targets_deg = self.clamped_actual();
                    self.motion_target_deg = self.setpoint_deg;
                    self.ref_vel_deg_s = [0.0; NUM_AXES];
                    self.arrived_s = [Some(self.time_s); NUM_AXES];
                    vec![format!("CON={n}")]
                }
                _ => err(codes::RANGE_ERROR),
            },
            ("selgrip" | "grip" | "ref" | "pos_save" | "demo", _) => {
                err(codes::FEATURE_NOT_SUPPORTED)
            }
            _ => err(codes::CMD_UNKNOWN),
        }
    }
}
