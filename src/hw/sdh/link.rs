//! The typed SDH joint-controller link: ASCII and binary commands over any [`Transport`],
//! with timeouts, retries (3 attempts, re-syncing in between) and the connect sequence.

use super::ascii::{self, AsciiReply, LineAssembler, SdhAsciiError, SdhLine};
use super::binary::{self, BINARY_VALUES, BinaryCommand};
use super::types::{AxisState, ControllerKind, VelocityProfile};
use crate::hw::link_error::LinkError;
use crate::hw::transport::Transport;
use std::time::{Duration, Instant};

/// Attempts per command (the library retries up to 3 times).
pub const ATTEMPTS: usize = 3;
/// How long the input is drained to re-sync after an error.
const RESYNC: Duration = Duration::from_millis(100);
/// Longest a drain lasts, however much input keeps coming (the library drains 0.5 s).
const MAX_DRAIN: Duration = Duration::from_millis(500);
/// Bytes drained at most on connect (boot banners).
const CONNECT_DRAIN_BYTES: usize = 1024;

/// Counters of one link.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkStats {
    /// Commands completed.
    pub commands: u64,
    /// Attempts that failed and were retried.
    pub retries: u64,
    /// Debug (`@`) lines skipped.
    pub debug_lines: u64,
}

/// The joint-controller link.
pub struct SdhLink {
    transport: Box<dyn Transport>,
    crc: bool,
    timeout: Duration,
    rx: Vec<u8>,
    lines: LineAssembler,
    stats: LinkStats,
    attempts: usize,
    version: String,
}

fn command_name(cmd: &str) -> &str {
    let end = cmd.find(['=', '(']).unwrap_or(cmd.len());
    cmd[..end].trim()
}

fn to_f32(command: BinaryCommand, values: &[f64; 7]) -> Result<[f32; BINARY_VALUES], LinkError> {
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(LinkError::InvalidArgument {
            command: command.name().into(),
            detail: format!("value for axis {i} is not finite"),
        });
    }
    Ok(values.map(|v| v as f32))
}

impl SdhLink {
    /// Run the connect sequence on an open transport: `" \r\n"`, drain banners, `ver`.
    pub fn open(transport: Box<dyn Transport>, timeout: Duration) -> Result<SdhLink, LinkError> {
        let crc = transport.uses_crc();
        let mut link = SdhLink {
            transport,
            crc,
            timeout,
            rx: Vec::new(),
            lines: LineAssembler::new(),
            stats: LinkStats::default(),
            attempts: ATTEMPTS,
            version: String::new(),
        };
        link.transport.write_all(b" \r\n")?;
        link.drain(Duration::from_millis(150), CONNECT_DRAIN_BYTES)?;
        link.version = link.version()?;
        Ok(link)
    }

    /// The firmware version read on connect.
    pub fn firmware_version(&self) -> &str {
        &self.version
    }

    /// Counters so far.
    pub fn stats(&self) -> LinkStats {
        self.stats
    }

    /// Attempts per command from now on (at least 1). Shutdown uses 1 so that a dead link
    /// fails fast.
    pub fn set_attempts(&mut self, attempts: usize) {
        self.attempts = attempts.max(1);
    }

    /// Whether binary frames carry a CRC on this link.
    pub fn uses_crc(&self) -> bool {
        self.crc
    }

    /// The endpoint, for messages.
    pub fn endpoint(&self) -> &str {
        self.transport.endpoint()
    }

    /// Reopen the transport after a disconnect and re-sync.
    pub fn reopen(&mut self) -> Result<(), LinkError> {
        self.transport.reopen()?;
        self.rx.clear();
        self.lines.clear();
        self.transport.write_all(b" \r\n")?;
        self.drain(RESYNC, CONNECT_DRAIN_BYTES)
    }

    /// Discard input until it has been quiet for `quiet` or `max_bytes` went by.
    fn drain(&mut self, quiet: Duration, max_bytes: usize) -> Result<(), LinkError> {
        self.rx.clear();
        self.lines.clear();
        let mut buf = [0u8; 256];
        let mut total = 0;
        // A device that never goes quiet cannot hold us here: the drain is bounded in time.
        let deadline = Instant::now() + MAX_DRAIN;
        while total < max_bytes && Instant::now() < deadline {
            let n = self.transport.read_timeout(&mut buf, quiet)?;
            if n == 0 {
                break;
            }
            total += n;
        }
        Ok(())
    }

    fn fill(&mut self, deadline: Instant, command: &str) -> Result<(), LinkError> {
        let now = Instant::now();
        if now >= deadline {
            return Err(LinkError::Timeout {
                command: command.into(),
                timeout_ms: self.timeout.as_millis() as u64,
            });
        }
        let mut buf = [0u8; 512];
        let n = self.transport.read_timeout(&mut buf, deadline - now)?;
        self.rx.extend_from_slice(&buf[..n]);
        Ok(())
    }

    fn read_line(&mut self, deadline: Instant, command: &str) -> Result<String, LinkError> {
        loop {
            let mut consumed = 0;
            let mut found = None;
            for &b in &self.rx {
                consumed += 1;
                if let Some(line) = self.lines.push(b) {
                    found = Some(line);
                    break;
                }
            }
            self.rx.drain(..consumed);
            if let Some(line) = found {
                return Ok(line);
            }
            self.fill(deadline, command)?;
        }
    }

    fn read_exact(
        &mut self,
        n: usize,
        deadline: Instant,
        command: &str,
    ) -> Result<Vec<u8>, LinkError> {
        while self.rx.len() < n {
            self.fill(deadline, command)?;
        }
        Ok(self.rx.drain(..n).collect())
    }

    fn with_retries<T>(
        &mut self,
        mut attempt: impl FnMut(&mut Self) -> Result<T, LinkError>,
    ) -> Result<T, LinkError> {
        let mut last = None;
        for k in 0..self.attempts {
            if k > 0 {
                self.stats.retries += 1;
                self.drain(RESYNC, usize::MAX)?;
            }
            match attempt(self) {
                Ok(v) => {
                    self.stats.commands += 1;
                    return Ok(v);
                }
                Err(e) if e.is_retryable() => last = Some(e),
                Err(e) => return Err(e),
            }
        }
        Err(last.unwrap_or(LinkError::Protocol {
            command: String::new(),
            detail: "no attempt made".into(),
        }))
    }

    fn ascii_once(&mut self, cmd: &str) -> Result<AsciiReply, LinkError> {
        self.rx.clear();
        self.lines.clear();
        self.transport.write_all(&ascii::encode_command(cmd))?;
        let deadline = Instant::now() + self.timeout;
        let name = command_name(cmd);
        loop {
            let line = self.read_line(deadline, cmd)?;
            let parsed = match ascii::parse_line(&line) {
                Ok(p) => p,
                // The form of the reply to `stop` is not documented: any plain line will do.
                Err(SdhAsciiError::NotAReply { line }) if name == "stop" => {
                    return Ok(AsciiReply {
                        name: "STOP".into(),
                        axis: None,
                        text: line,
                    });
                }
                Err(e) => {
                    return Err(LinkError::Protocol {
                        command: cmd.into(),
                        detail: e.to_string(),
                    });
                }
            };
            match parsed {
                SdhLine::Empty => {}
                SdhLine::Debug(_) => self.stats.debug_lines += 1,
                SdhLine::Error(code) => {
                    return Err(LinkError::Device {
                        command: cmd.into(),
                        code,
                    });
                }
                SdhLine::Reply(r) if name == "stop" => return Ok(r),
                SdhLine::Reply(r) => {
                    r.expect(name).map_err(|e| LinkError::Protocol {
                        command: cmd.into(),
                        detail: e.to_string(),
                    })?;
                    return Ok(r);
                }
            }
        }
    }

    /// Send an ASCII command and return its reply line (retried on errors).
    pub fn ascii(&mut self, cmd: &str) -> Result<AsciiReply, LinkError> {
        self.with_retries(|l| l.ascii_once(cmd))
    }

    fn ascii_vector<const N: usize>(&mut self, cmd: &str) -> Result<[f64; N], LinkError> {
        self.with_retries(|l| {
            let r = l.ascii_once(cmd)?;
            r.vector::<N>().map_err(|e| LinkError::Protocol {
                command: cmd.into(),
                detail: e.to_string(),
            })
        })
    }

    fn binary_once(
        &mut self,
        command: BinaryCommand,
        params: Option<&[f32; 7]>,
    ) -> Result<[f32; 7], LinkError> {
        self.rx.clear();
        self.lines.clear();
        self.transport
            .write_all(&binary::encode_request(command, params, self.crc))?;
        let deadline = Instant::now() + self.timeout;
        let bytes = self.read_exact(binary::response_len(self.crc), deadline, command.name())?;
        let r = binary::decode_response(&bytes, self.crc).map_err(|e| LinkError::Protocol {
            command: command.name().into(),
            detail: e.to_string(),
        })?;
        if r.command != command {
            return Err(LinkError::Protocol {
                command: command.name().into(),
                detail: format!("reply is for `{}`", r.command.name()),
            });
        }
        if r.status != 0 {
            return Err(LinkError::Device {
                command: command.name().into(),
                code: u16::from(r.status),
            });
        }
        if r.values.iter().any(|v| !v.is_finite()) {
            return Err(LinkError::Protocol {
                command: command.name().into(),
                detail: "non-finite value".into(),
            });
        }
        Ok(r.values)
    }

    /// Send a binary command (getter when `params` is `None`) and return the 7 reply values.
    pub fn binary(
        &mut self,
        command: BinaryCommand,
        params: Option<&[f64; 7]>,
    ) -> Result<[f64; 7], LinkError> {
        let p = params.map(|p| to_f32(command, p)).transpose()?;
        let v = self.with_retries(|l| l.binary_once(command, p.as_ref()))?;
        Ok(v.map(f64::from))
    }

    /// Firmware version (`ver`).
    pub fn version(&mut self) -> Result<String, LinkError> {
        Ok(self.ascii("ver")?.text)
    }

    /// Firmware velocity limits, deg/s.
    pub fn velocity_limits(&mut self) -> Result<[f64; 7], LinkError> {
        self.ascii_vector("vlim")
    }

    /// Firmware acceleration limits, deg/s^2.
    pub fn acceleration_limits(&mut self) -> Result<[f64; 7], LinkError> {
        self.ascii_vector("alim")
    }

    /// Select the controller type (resets targets to defaults on the firmware).
    pub fn set_controller(&mut self, kind: ControllerKind) -> Result<(), LinkError> {
        self.ascii(&format!("con={}", kind as u8)).map(|_| ())
    }

    /// Select the velocity profile.
    pub fn set_velocity_profile(&mut self, vp: VelocityProfile) -> Result<(), LinkError> {
        self.ascii(&format!("vp={}", vp as u8)).map(|_| ())
    }

    /// Target velocities of all axes, deg/s.
    pub fn set_velocities(&mut self, deg_s: &[f64; 7]) -> Result<[f64; 7], LinkError> {
        self.binary(BinaryCommand::V, Some(deg_s))
    }

    /// Target accelerations of all axes, deg/s^2.
    pub fn set_accelerations(&mut self, deg_s2: &[f64; 7]) -> Result<[f64; 7], LinkError> {
        self.binary(BinaryCommand::A, Some(deg_s2))
    }

    /// Motor current limits for moves (`ilim`), A.
    pub fn set_current_limits(&mut self, amps: &[f64; 7]) -> Result<[f64; 7], LinkError> {
        if amps.iter().any(|a| !(0.0..=1.0).contains(a)) {
            return Err(LinkError::InvalidArgument {
                command: "ilim".into(),
                detail: "current limits must be in 0..=1 A".into(),
            });
        }
        self.binary(BinaryCommand::Ilim, Some(amps))
    }

    /// Enable (`true`) or disable every axis controller.
    pub fn set_power(&mut self, on: &[bool; 7]) -> Result<(), LinkError> {
        self.binary(
            BinaryCommand::Power,
            Some(&on.map(|b| f64::from(u8::from(b)))),
        )
        .map(|_| ())
    }

    /// Set target angles (deg) and read the actual angles (deg) in one round trip.
    pub fn set_targets_get_actual(&mut self, deg: &[f64; 7]) -> Result<[f64; 7], LinkError> {
        self.binary(BinaryCommand::Tpap, Some(deg))
    }

    /// Set target angles, deg.
    pub fn set_targets(&mut self, deg: &[f64; 7]) -> Result<[f64; 7], LinkError> {
        self.binary(BinaryCommand::P, Some(deg))
    }

    /// Actual angles, deg.
    pub fn actual_angles(&mut self) -> Result<[f64; 7], LinkError> {
        self.binary(BinaryCommand::Pos, None)
    }

    /// Axis states.
    pub fn axis_states(&mut self) -> Result<[AxisState; 7], LinkError> {
        let v = self.binary(BinaryCommand::State, None)?;
        let mut out = [AxisState::Idle; 7];
        for (o, code) in out.iter_mut().zip(v) {
            *o = AxisState::from_code(code as f32).ok_or_else(|| LinkError::Protocol {
                command: "state".into(),
                detail: format!("unknown axis state {code}"),
            })?;
        }
        Ok(out)
    }

    /// Start moving all enabled axes to their targets (non-blocking); returns the expected
    /// duration, s.
    pub fn move_to_targets(&mut self) -> Result<f64, LinkError> {
        let r = self.ascii_vector::<1>("m")?;
        Ok(r[0])
    }

    /// Stop a move (any non-error reply line is accepted: its form is not documented).
    pub fn stop(&mut self) -> Result<(), LinkError> {
        self.ascii("stop").map(|_| ())
    }

    /// The 9 temperatures, deg C (7 motors, FPGA, PCB).
    pub fn temperatures(&mut self) -> Result<[f64; 9], LinkError> {
        self.ascii_vector("temp")
    }
}
