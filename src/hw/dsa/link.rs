//! The typed DSACON32m link: boot wait, stop/flush/info queries, acquisition modes, and
//! push-mode reading that always keeps only the newest frame.

use super::frame::decode_frame;
use super::info::{ControllerInfo, MatrixInfo, SensorInfo};
use super::packet::{self, Acquisition, DsaError, DsaPacket, PacketParser, ids};
use crate::hw::link_error::LinkError;
use crate::hw::transport::Transport;
use crate::tactile::TactileFrame;
use std::time::{Duration, Instant};

/// Consecutive bad packets tolerated before the link is declared broken (ROS/dsaboost use 8).
pub const MAX_CONSECUTIVE_ERRORS: u32 = 8;
/// Timeout of the initial "stop" (the library uses 3 s and 3 retries).
const STOP_TIMEOUT: Duration = Duration::from_secs(3);

/// What the tactile controller reported about itself on connect.
#[derive(Debug, Clone, PartialEq)]
pub struct DsaInfo {
    /// Controller configuration.
    pub controller: ControllerInfo,
    /// Sensor configuration.
    pub sensor: SensorInfo,
    /// One entry per matrix.
    pub matrices: Vec<MatrixInfo>,
}

/// Counters of the tactile link.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DsaStats {
    /// Frames decoded.
    pub frames: u64,
    /// Older frames dropped because a newer one was already there.
    pub stale_frames_dropped: u64,
    /// Packets dropped for CRC, framing or decoding errors.
    pub bad_packets: u64,
    /// Successful reconnects after a fault.
    pub reconnects: u64,
}

/// The tactile-controller link.
pub struct DsaLink {
    transport: Box<dyn Transport>,
    timeout: Duration,
    parser: PacketParser,
    latest: Option<(TactileFrame, Instant)>,
    fresh: bool,
    consecutive_errors: u32,
    stats: DsaStats,
}

impl DsaLink {
    /// Connect: wait for the controller to boot (up to `boot_wait`), stop acquisition, flush,
    /// and query the controller, sensor and matrix configuration.
    pub fn open(
        transport: Box<dyn Transport>,
        timeout: Duration,
        boot_wait: Duration,
    ) -> Result<(DsaLink, DsaInfo), LinkError> {
        let mut link = DsaLink {
            transport,
            timeout,
            parser: PacketParser::new(),
            latest: None,
            fresh: false,
            consecutive_errors: 0,
            stats: DsaStats::default(),
        };
        let boot_deadline = Instant::now() + boot_wait;
        let stop = packet::encode_acquisition(Acquisition::Stop, false);
        loop {
            let attempt_timeout = STOP_TIMEOUT.min(timeout.max(Duration::from_millis(200)));
            match link
                .request(ids::ACQUISITION, &stop, attempt_timeout)
                .and_then(|p| check_ack("stop", &p))
            {
                Ok(()) => break,
                Err(e) if e.is_retryable() && Instant::now() < boot_deadline => continue,
                Err(e) => return Err(e),
            }
        }
        link.flush(Duration::from_millis(50))?;
        let controller =
            ControllerInfo::decode(&link.request(ids::CONTROLLER_INFO, &[], timeout)?)
                .map_err(|e| protocol("controller info", e))?;
        let sensor = SensorInfo::decode(&link.request(ids::SENSOR_INFO, &[], timeout)?)
            .map_err(|e| protocol("sensor info", e))?;
        let mut matrices = Vec::new();
        for m in 0..sensor.nb_matrices.min(16) {
            let p = link.request(ids::MATRIX_INFO, &[m as u8], timeout)?;
            matrices.push(MatrixInfo::decode(&p).map_err(|e| protocol("matrix info", e))?);
        }
        Ok((
            link,
            DsaInfo {
                controller,
                sensor,
                matrices,
            },
        ))
    }

    /// Reconnect after a fault (ROS and dsaboost do this after 8 errors): reopen the
    /// transport, stop, flush, and restart acquisition in `mode`.
    pub fn reconnect(&mut self, mode: Acquisition, rle: bool) -> Result<(), LinkError> {
        self.transport.reopen()?;
        self.parser.clear();
        self.latest = None;
        self.fresh = false;
        self.consecutive_errors = 0;
        let stop = packet::encode_acquisition(Acquisition::Stop, rle);
        let p = self.request(ids::ACQUISITION, &stop, self.timeout)?;
        check_ack("stop", &p)?;
        self.flush(Duration::from_millis(50))?;
        self.set_acquisition(mode, rle)?;
        self.stats.reconnects += 1;
        Ok(())
    }

    /// Counters so far.
    pub fn stats(&self) -> DsaStats {
        self.stats
    }

    /// Discard input until quiet for `quiet`.
    fn flush(&mut self, quiet: Duration) -> Result<(), LinkError> {
        let mut buf = [0u8; 1024];
        let deadline = Instant::now() + Duration::from_secs(1);
        while self.transport.read_timeout(&mut buf, quiet)? > 0 && Instant::now() < deadline {}
        self.parser.clear();
        Ok(())
    }

    fn note_error(&mut self, what: &str, detail: String) -> Result<(), LinkError> {
        self.stats.bad_packets += 1;
        self.consecutive_errors += 1;
        if self.consecutive_errors >= MAX_CONSECUTIVE_ERRORS {
            return Err(LinkError::Protocol {
                command: what.into(),
                detail: format!(
                    "{} consecutive bad packets, last: {detail}",
                    self.consecutive_errors
                ),
            });
        }
        Ok(())
    }

    fn accept_frame(&mut self, payload: &[u8]) -> Result<(), LinkError> {
        match decode_frame(payload) {
            Ok(f) => {
                if self.fresh {
                    self.stats.stale_frames_dropped += 1;
                }
                self.latest = Some((f, Instant::now()));
                self.fresh = true;
                self.stats.frames += 1;
                self.consecutive_errors = 0;
                Ok(())
            }
            Err(e) => self.note_error("frame", e.to_string()),
        }
    }

    /// Read until a packet other than a frame arrives or `deadline` passes. Frames met on the
    /// way are kept (push mode interleaves them with replies).
    fn next_reply(&mut self, deadline: Instant, what: &str) -> Result<DsaPacket, LinkError> {
        let mut buf = [0u8; 2048];
        loop {
            while let Some(r) = self.parser.next_packet() {
                match r {
                    Ok(p) if p.id == ids::FRAME => self.accept_frame(&p.payload)?,
                    Ok(p) => {
                        self.consecutive_errors = 0;
                        return Ok(p);
                    }
                    Err(DsaError::NoPreamble { .. }) => {}
                    Err(e) => self.note_error(what, e.to_string())?,
                }
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(LinkError::Timeout {
                    command: what.into(),
                    timeout_ms: self.timeout.as_millis() as u64,
                });
            }
            let n = self.transport.read_timeout(&mut buf, deadline - now)?;
            self.parser.push(&buf[..n]);
        }
    }

    /// Send packet `id` and return the payload of the reply with the same id.
    pub fn request(
        &mut self,
        id: u8,
        payload: &[u8],
        timeout: Duration,
    ) -> Result<Vec<u8>, LinkError> {
        let what = format!("DSA packet 0x{id:02x}");
        self.transport
            .write_all(&packet::encode_packet(id, payload))?;
        let deadline = Instant::now() + timeout;
        let p = self.next_reply(deadline, &what)?;
        if p.id != id {
            return Err(LinkError::Protocol {
                command: what,
                detail: format!("unexpected packet 0x{:02x}", p.id),
            });
        }
        Ok(p.payload)
    }

    /// Configure acquisition (stop, single frame, push mode).
    pub fn set_acquisition(&mut self, mode: Acquisition, rle: bool) -> Result<(), LinkError> {
        let p = self.request(
            ids::ACQUISITION,
            &packet::encode_acquisition(mode, rle),
            self.timeout,
        )?;
        check_ack("set acquisition", &p)
    }

    /// Read everything already received (without waiting) and keep the newest frame.
    pub fn poll(&mut self) -> Result<(), LinkError> {
        let mut buf = [0u8; 4096];
        // Bounded: a flood of input cannot keep the control loop here.
        for _ in 0..64 {
            let n = self
                .transport
                .read_timeout(&mut buf, Duration::from_micros(200))?;
            self.parser.push(&buf[..n]);
            while let Some(r) = self.parser.next_packet() {
                match r {
                    Ok(p) if p.id == ids::FRAME => self.accept_frame(&p.payload)?,
                    Ok(p) => {
                        self.note_error("push mode", format!("unexpected packet 0x{:02x}", p.id))?
                    }
                    Err(e) => self.note_error("push mode", e.to_string())?,
                }
            }
            if n < buf.len() {
                return Ok(());
            }
        }
        Ok(())
    }

    /// The newest frame, draining older ones. Fails when no frame arrived within the timeout
    /// (a stalled controller), so a silent sensor cannot go unnoticed.
    pub fn latest_frame(&mut self) -> Result<TactileFrame, LinkError> {
        self.poll()?;
        let stale = |t: &Instant| t.elapsed() > self.timeout;
        match &self.latest {
            Some((f, t)) if !stale(t) => {
                self.fresh = false;
                Ok(f.clone())
            }
            _ => {
                self.fresh = false;
                self.wait_frame()
            }
        }
    }

    /// The read timeout of this link.
    pub fn timeout(&self) -> Duration {
        self.timeout
    }

    /// Controller timestamp of the newest frame received so far, ms (its own clock).
    pub fn newest_timestamp_ms(&self) -> Option<u32> {
        self.latest.as_ref().map(|(f, _)| f.timestamp_ms)
    }

    /// Wait (up to the timeout) for a frame newer than the last one returned.
    pub fn wait_frame(&mut self) -> Result<TactileFrame, LinkError> {
        let deadline = Instant::now() + self.timeout;
        let mut buf = [0u8; 2048];
        while !self.fresh {
            while let Some(r) = self.parser.next_packet() {
                match r {
                    Ok(p) if p.id == ids::FRAME => self.accept_frame(&p.payload)?,
                    Ok(p) => {
                        self.note_error("frame", format!("unexpected packet 0x{:02x}", p.id))?
                    }
                    Err(e) => self.note_error("frame", e.to_string())?,
                }
            }
            if self.fresh {
                break;
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(LinkError::Timeout {
                    command: "tactile frame".into(),
                    timeout_ms: self.timeout.as_millis() as u64,
                });
            }
            let n = self.transport.read_timeout(&mut buf, deadline - now)?;
            self.parser.push(&buf[..n]);
        }
        self.fresh = false;
        match &self.latest {
            Some((f, _)) => Ok(f.clone()),
            None => Err(LinkError::Timeout {
                command: "tactile frame".into(),
                timeout_ms: self.timeout.as_millis() as u64,
            }),
        }
    }
}

fn protocol(what: &str, e: DsaError) -> LinkError {
    LinkError::Protocol {
        command: what.into(),
        detail: e.to_string(),
    }
}

fn check_ack(what: &str, payload: &[u8]) -> Result<(), LinkError> {
    match packet::decode_ack(payload).map_err(|e| protocol(what, e))? {
        0 => Ok(()),
        code => Err(LinkError::Device {
            command: what.into(),
            code,
        }),
    }
}
