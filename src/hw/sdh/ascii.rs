//! SDH ASCII lines (fact sheet 2.1): command text, reply parsing, `@` debug lines, `E<n>`.

use thiserror::Error;

/// Longest reply line accepted; longer input is dropped as garbage (bounded memory).
pub const MAX_LINE_LEN: usize = 512;

/// Names of the return codes of section 2.4, indexed by code.
const ERROR_NAMES: [&str; 37] = [
    "SUCCESS",
    "NOT_AVAILABLE",
    "NOT_INITIALIZED",
    "ALREADY_RUNNING",
    "FEATURE_NOT_SUPPORTED",
    "INCONSISTENT_DATA",
    "TIMEOUT",
    "READ_ERROR",
    "WRITE_ERROR",
    "INSUFFICIENT_RESOURCES",
    "CHECKSUM_ERROR",
    "NOT_ENOUGH_PARAMS",
    "NO_PARAMS_EXPECTED",
    "CMD_UNKNOWN",
    "CMD_FORMAT_ERROR",
    "ACCESS_DENIED",
    "ALREADY_OPEN",
    "CMD_FAILED",
    "CMD_ABORTED",
    "INVALID_HANDLE",
    "DEVICE_NOT_FOUND",
    "DEVICE_NOT_OPENED",
    "IO_ERROR",
    "INVALID_PARAMETER",
    "RANGE_ERROR",
    "NO_DATAPIPE",
    "INDEX_OUT_OF_BOUNDS",
    "HOMING_ERROR",
    "AXIS_DISABLED",
    "OVER_TEMPERATURE",
    "MAX_COMMANDS_EXCEEDED",
    "INVALID_PASSWORD",
    "MAX_COMMANDLINE_EXCEEDED",
    "CRC_ERROR",
    "NO_COMMAND",
    "INTERNAL",
    "UNKNOWN_ERROR",
];

/// Selected return codes by name.
pub mod codes {
    /// Success.
    pub const SUCCESS: u8 = 0;
    /// Checksum error.
    pub const CHECKSUM_ERROR: u8 = 10;
    /// Too few parameters.
    pub const NOT_ENOUGH_PARAMS: u8 = 11;
    /// Feature not supported.
    pub const FEATURE_NOT_SUPPORTED: u8 = 4;
    /// Command failed.
    pub const CMD_FAILED: u8 = 17;
    /// Unknown command.
    pub const CMD_UNKNOWN: u8 = 13;
    /// Malformed command.
    pub const CMD_FORMAT_ERROR: u8 = 14;
    /// Parameter out of range.
    pub const RANGE_ERROR: u8 = 24;
    /// Axis not powered.
    pub const AXIS_DISABLED: u8 = 28;
    /// Command line too long.
    pub const MAX_COMMANDLINE_EXCEEDED: u8 = 32;
    /// CRC error.
    pub const CRC_ERROR: u8 = 33;
    /// No command in the line (the virtual firmware's reply to a blank line).
    pub const NO_COMMAND: u8 = 34;
    /// Internal error.
    pub const INTERNAL: u8 = 35;
}

/// Name of a return code ("UNKNOWN_ERROR" for codes outside the table).
pub fn error_name(code: u16) -> &'static str {
    ERROR_NAMES
        .get(usize::from(code))
        .copied()
        .unwrap_or("UNKNOWN_ERROR")
}

/// One line received from the SDH, classified.
#[derive(Debug, Clone, PartialEq)]
pub enum SdhLine {
    /// Firmware debug output (`@...`), to be skipped.
    Debug(String),
    /// An error reply `E<n>`.
    Error(u16),
    /// `NAME=v0,v1,...` or `NAME(i)=v`.
    Reply(AsciiReply),
    /// Nothing (a blank line).
    Empty,
}

/// A parsed `NAME=values` reply.
#[derive(Debug, Clone, PartialEq)]
pub struct AsciiReply {
    /// Upper-case command name.
    pub name: String,
    /// Axis index for single-axis replies `NAME(i)=v`.
    pub axis: Option<usize>,
    /// The raw value text after `=`.
    pub text: String,
}

/// A reply that could not be understood.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum SdhAsciiError {
    /// The line has no `=`.
    #[error("reply line is not of the form NAME=values: {line}")]
    NotAReply {
        /// The line (truncated).
        line: String,
    },
    /// The reply names another command.
    #[error("expected a reply to {expected}, got {got}")]
    WrongReply {
        /// Upper-case name expected.
        expected: String,
        /// Name received.
        got: String,
    },
    /// A value is not a number, or the count is wrong.
    #[error("reply {name} has bad values: {text}")]
    BadValues {
        /// Reply name.
        name: String,
        /// The value text (truncated).
        text: String,
    },
}

fn shorten(s: &str) -> String {
    s.chars().take(80).collect()
}

/// Bytes of a command line: the text followed by `\r\n`.
pub fn encode_command(text: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(text.len() + 2);
    out.extend_from_slice(text.as_bytes());
    out.extend_from_slice(b"\r\n");
    out
}

/// `cmd=a,b,c,d,e,f,g` with `%f` formatting (six decimals), as the library sends it.
pub fn format_vector(cmd: &str, values: &[f64; 7]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v:.6}")).collect();
    format!("{cmd}={}", parts.join(","))
}

/// Classify one line (leading and trailing CR/LF and spaces stripped).
pub fn parse_line(raw: &str) -> Result<SdhLine, SdhAsciiError> {
    let line = raw.trim_matches(|c| c == '\r' || c == '\n' || c == ' ');
    if line.is_empty() {
        return Ok(SdhLine::Empty);
    }
    if let Some(rest) = line.strip_prefix('@') {
        return Ok(SdhLine::Debug(rest.to_string()));
    }
    if let Some(num) = line.strip_prefix('E')
        && !num.is_empty()
        && num.bytes().all(|b| b.is_ascii_digit())
    {
        return Ok(SdhLine::Error(num.parse().unwrap_or(u16::MAX)));
    }
    let Some((head, text)) = line.split_once('=') else {
        return Err(SdhAsciiError::NotAReply {
            line: shorten(line),
        });
    };
    let (name, axis) = match head.split_once('(') {
        Some((n, idx)) => {
            let idx = idx
                .strip_suffix(')')
                .and_then(|i| i.trim().parse::<usize>().ok());
            match idx {
                Some(i) => (n, Some(i)),
                None => {
                    return Err(SdhAsciiError::NotAReply {
                        line: shorten(line),
                    });
                }
            }
        }
        None => (head, None),
    };
    Ok(SdhLine::Reply(AsciiReply {
        name: name.trim().to_string(),
        axis,
        text: text.trim().to_string(),
    }))
}

impl AsciiReply {
    /// Check that this replies to `cmd` (case-insensitive, as the firmware upper-cases it).
    pub fn expect(&self, cmd: &str) -> Result<&Self, SdhAsciiError> {
        if self.name.eq_ignore_ascii_case(cmd) {
            Ok(self)
        } else {
            Err(SdhAsciiError::WrongReply {
                expected: cmd.to_ascii_uppercase(),
                got: shorten(&self.name),
            })
        }
    }

    /// All comma-separated values as numbers.
    pub fn numbers(&self) -> Result<Vec<f64>, SdhAsciiError> {
        self.text
            .split(',')
            .map(|s| s.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| SdhAsciiError::BadValues {
                name: self.name.clone(),
                text: shorten(&self.text),
            })
    }

    /// Exactly `N` numbers.
    pub fn vector<const N: usize>(&self) -> Result<[f64; N], SdhAsciiError> {
        let v = self.numbers()?;
        <[f64; N]>::try_from(v.as_slice()).map_err(|_| SdhAsciiError::BadValues {
            name: self.name.clone(),
            text: shorten(&self.text),
        })
    }
}

/// Splits an incoming byte stream into lines, with bounded memory.
#[derive(Debug, Default, Clone)]
pub struct LineAssembler {
    buf: Vec<u8>,
    overflowed: bool,
}

impl LineAssembler {
    /// An empty assembler.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feed one byte; returns a complete line (without the `\n`) when one ends here.
    /// Lines longer than [`MAX_LINE_LEN`] are dropped whole. Non-UTF-8 bytes become U+FFFD.
    pub fn push(&mut self, byte: u8) -> Option<String> {
        if byte == b'\n' {
            let line = (!self.overflowed).then(|| String::from_utf8_lossy(&self.buf).into_owned());
            self.buf.clear();
            self.overflowed = false;
            return line;
        }
        if self.buf.len() >= MAX_LINE_LEN {
            self.overflowed = true;
        } else {
            self.buf.push(byte);
        }
        None
    }

    /// Like [`LineAssembler::push`], but a line longer than [`MAX_LINE_LEN`] ends as
    /// `Some(Err(MAX_LINE_LEN))` instead of vanishing, so that a device can answer every line.
    pub fn push_checked(&mut self, byte: u8) -> Option<Result<String, usize>> {
        if byte == b'\n' && self.overflowed {
            self.buf.clear();
            self.overflowed = false;
            return Some(Err(MAX_LINE_LEN));
        }
        self.push(byte).map(Ok)
    }

    /// Bytes buffered of an unfinished line.
    pub fn pending(&self) -> usize {
        self.buf.len()
    }

    /// Forget any partial line.
    pub fn clear(&mut self) {
        self.buf.clear();
        self.overflowed = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies_reply_debug_and_error_lines() {
        assert_eq!(
            parse_line("@max distance=45.06, T=4.51s\r\n"),
            Ok(SdhLine::Debug("max distance=45.06, T=4.51s".into()))
        );
        assert_eq!(parse_line("E24\r\n"), Ok(SdhLine::Error(24)));
        assert_eq!(error_name(24), "RANGE_ERROR");
        assert_eq!(error_name(28), "AXIS_DISABLED");
        assert_eq!(error_name(999), "UNKNOWN_ERROR");
        let Ok(SdhLine::Reply(r)) = parse_line("VLIM=83,140,200,140,200,140,200\r\n") else {
            panic!("not a reply");
        };
        assert_eq!(
            r.vector::<7>(),
            Ok([83.0, 140.0, 200.0, 140.0, 200.0, 140.0, 200.0])
        );
        assert!(r.expect("vlim").is_ok());
        assert!(r.expect("alim").is_err());
        assert!(r.vector::<9>().is_err());
    }

    #[test]
    fn single_axis_reply_carries_the_index() {
        let Ok(SdhLine::Reply(r)) = parse_line("P(3)=  12.500") else {
            panic!("not a reply")
        };
        assert_eq!((r.name.as_str(), r.axis), ("P", Some(3)));
        assert_eq!(r.vector::<1>(), Ok([12.5]));
        assert!(parse_line("P(x)=1").is_err());
    }

    #[test]
    fn vectors_use_percent_f() {
        assert_eq!(
            format_vector("v", &[1.0, -2.5, 0.0, 0.0, 0.0, 0.0, 40.0]),
            "v=1.000000,-2.500000,0.000000,0.000000,0.000000,0.000000,40.000000"
        );
        assert_eq!(encode_command("ver"), b"ver\r\n");
    }

    #[test]
    fn assembler_bounds_long_lines() {
        let mut a = LineAssembler::new();
        for _ in 0..10 * MAX_LINE_LEN {
            assert_eq!(a.push(b'x'), None);
        }
        assert!(a.pending() <= MAX_LINE_LEN);
        assert_eq!(a.push(b'\n'), None);
        for b in b"VER=0.0.3.3\r" {
            assert_eq!(a.push(*b), None);
        }
        assert_eq!(a.push(b'\n'), Some("VER=0.0.3.3\r".to_string()));
    }
}
