//! Options and settings of the hardware backend, validated into typed values. The errors
//! name the options by their field ([`HardwareOption`]); `cli` fills the options from its
//! flags and names the flags in its messages.

use std::fmt;
use std::time::Duration;
use thiserror::Error;

/// How to reach the real SDH2.
#[derive(Debug, Clone, PartialEq)]
pub struct HardwareOptions {
    /// Serial device of the joint controller (RS232, 115200 8N1), e.g. /dev/ttyUSB0.
    pub port: Option<String>,
    /// Serial device of the tactile controller (RS232 channel 2), e.g. /dev/ttyUSB1.
    pub tactile_port: Option<String>,
    /// Host of an SDH2 on Ethernet: joint and tactile controller over TCP.
    pub tcp: Option<String>,
    /// TCP port of the joint controller.
    pub sdh_port: u16,
    /// TCP port of the tactile controller.
    pub dsa_port: u16,
    /// Timeout of every read from either controller, ms.
    pub read_timeout_ms: u64,
    /// How long to wait for the tactile controller to boot (about 8 s after power-up), s.
    pub tactile_boot_wait_s: f64,
}

impl Default for HardwareOptions {
    fn default() -> Self {
        HardwareOptions {
            port: None,
            tactile_port: None,
            tcp: None,
            sdh_port: 23,
            dsa_port: 13000,
            read_timeout_ms: 1000,
            tactile_boot_wait_s: 10.0,
        }
    }
}

/// One of the [`HardwareOptions`] an error names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HardwareOption {
    /// [`HardwareOptions::port`].
    Port,
    /// [`HardwareOptions::tactile_port`].
    TactilePort,
    /// [`HardwareOptions::tcp`].
    Tcp,
    /// [`HardwareOptions::read_timeout_ms`].
    ReadTimeoutMs,
    /// [`HardwareOptions::tactile_boot_wait_s`].
    TactileBootWaitS,
}

impl HardwareOption {
    /// The field's name in [`HardwareOptions`].
    pub const fn field(self) -> &'static str {
        match self {
            HardwareOption::Port => "port",
            HardwareOption::TactilePort => "tactile_port",
            HardwareOption::Tcp => "tcp",
            HardwareOption::ReadTimeoutMs => "read_timeout_ms",
            HardwareOption::TactileBootWaitS => "tactile_boot_wait_s",
        }
    }
}

impl fmt::Display for HardwareOption {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.field())
    }
}

/// Hardware options that do not make sense together.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum HardwareOptionsError {
    /// Neither serial ports nor TCP given.
    #[error("the sdh2 backend needs a serial port and a tactile port, or a TCP host")]
    NoConnection,
    /// Serial and TCP both given.
    #[error("a TCP host cannot be combined with serial ports")]
    SerialAndTcp,
    /// Only one of the two serial ports given.
    #[error(
        "a serial connection needs both the joint controller's and the tactile controller's port; missing {missing}"
    )]
    MissingSerialPort {
        /// The option that is missing.
        missing: HardwareOption,
    },
    /// Both serial ports name the same device.
    #[error("both serial ports name {device}; the SDH2 has two separate serial links")]
    SamePort {
        /// The device.
        device: String,
    },
    /// A zero or absurd timeout.
    #[error("{option} must be between {min} and {max}, got {got}")]
    OutOfRange {
        /// The option.
        option: HardwareOption,
        /// Lowest allowed.
        min: String,
        /// Highest allowed.
        max: String,
        /// What was given.
        got: String,
    },
}

/// Where the two controllers are.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Connection {
    /// Two serial devices.
    Serial {
        /// Joint controller device.
        sdh: String,
        /// Tactile controller device.
        dsa: String,
    },
    /// One host, two TCP ports.
    Tcp {
        /// Host name or address.
        host: String,
        /// Joint controller port.
        sdh_port: u16,
        /// Tactile controller port.
        dsa_port: u16,
    },
}

/// Validated hardware options.
#[derive(Debug, Clone, PartialEq)]
pub struct HardwareConfig {
    /// Where to connect.
    pub connection: Connection,
    /// Timeout of every read.
    pub read_timeout: Duration,
    /// Tactile boot wait.
    pub tactile_boot_wait: Duration,
}

impl HardwareOptions {
    /// Check the combination of options.
    pub fn validate(&self) -> Result<HardwareConfig, HardwareOptionsError> {
        let connection = match (&self.tcp, &self.port, &self.tactile_port) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
                return Err(HardwareOptionsError::SerialAndTcp);
            }
            (Some(host), None, None) => Connection::Tcp {
                host: host.clone(),
                sdh_port: self.sdh_port,
                dsa_port: self.dsa_port,
            },
            (None, None, None) => return Err(HardwareOptionsError::NoConnection),
            (None, Some(_), None) => {
                return Err(HardwareOptionsError::MissingSerialPort {
                    missing: HardwareOption::TactilePort,
                });
            }
            (None, None, Some(_)) => {
                return Err(HardwareOptionsError::MissingSerialPort {
                    missing: HardwareOption::Port,
                });
            }
            (None, Some(s), Some(d)) if s == d => {
                return Err(HardwareOptionsError::SamePort { device: s.clone() });
            }
            (None, Some(s), Some(d)) => Connection::Serial {
                sdh: s.clone(),
                dsa: d.clone(),
            },
        };
        if !(10..=60_000).contains(&self.read_timeout_ms) {
            return Err(HardwareOptionsError::OutOfRange {
                option: HardwareOption::ReadTimeoutMs,
                min: "10".into(),
                max: "60000".into(),
                got: self.read_timeout_ms.to_string(),
            });
        }
        if !(self.tactile_boot_wait_s.is_finite()
            && (0.0..=120.0).contains(&self.tactile_boot_wait_s))
        {
            return Err(HardwareOptionsError::OutOfRange {
                option: HardwareOption::TactileBootWaitS,
                min: "0".into(),
                max: "120".into(),
                got: self.tactile_boot_wait_s.to_string(),
            });
        }
        Ok(HardwareConfig {
            connection,
            read_timeout: Duration::from_millis(self.read_timeout_ms),
            tactile_boot_wait: Duration::from_secs_f64(self.tactile_boot_wait_s),
        })
    }
}

/// How the backend sets the hand up on connect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sdh2Settings {
    /// Pose-controller target velocity of every axis, deg/s (capped at the firmware's `vlim`).
    pub velocity_deg_s: f64,
    /// Target acceleration of every axis, deg/s^2 (capped at `alim`).
    pub acceleration_deg_s2: f64,
    /// Motor current limit for moves (`ilim`), A, 0..=1.
    pub move_current_a: f64,
    /// Tactile push-mode frame rate requested, frames/s (the controller delivers about 30).
    pub tactile_framerate_hz: u16,
    /// Ask for run-length encoded frames (needed to reach 30 fps at 115200 baud).
    pub tactile_rle: bool,
}

impl Default for Sdh2Settings {
    fn default() -> Self {
        Sdh2Settings {
            velocity_deg_s: 80.0,
            acceleration_deg_s2: 100.0,
            move_current_a: 0.5,
            tactile_framerate_hz: 30,
            tactile_rle: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn option_combinations_are_checked() {
        let base = HardwareOptions::default();
        assert_eq!(base.validate(), Err(HardwareOptionsError::NoConnection));
        let tcp = HardwareOptions {
            tcp: Some("127.0.0.1".into()),
            ..base.clone()
        };
        assert!(matches!(
            tcp.validate().map(|c| c.connection),
            Ok(Connection::Tcp {
                sdh_port: 23,
                dsa_port: 13000,
                ..
            })
        ));
        let both = HardwareOptions {
            port: Some("/dev/ttyS0".into()),
            ..tcp.clone()
        };
        assert_eq!(both.validate(), Err(HardwareOptionsError::SerialAndTcp));
        let half = HardwareOptions {
            port: Some("/dev/ttyS0".into()),
            ..base.clone()
        };
        assert_eq!(
            half.validate(),
            Err(HardwareOptionsError::MissingSerialPort {
                missing: HardwareOption::TactilePort
            })
        );
        let same = HardwareOptions {
            tactile_port: Some("/dev/ttyS0".into()),
            ..half
        };
        assert!(matches!(
            same.validate(),
            Err(HardwareOptionsError::SamePort { .. })
        ));
        let zero = HardwareOptions {
            read_timeout_ms: 0,
            ..tcp
        };
        assert!(matches!(
            zero.validate(),
            Err(HardwareOptionsError::OutOfRange {
                option: HardwareOption::ReadTimeoutMs,
                ..
            })
        ));
    }
}
