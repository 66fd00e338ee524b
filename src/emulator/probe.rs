//! The start-up probe of `sdh2 emulate`: both controllers must answer over TCP before the
//! addresses are printed.

use super::EmulatorError;
use crate::hw::dsa::packet::PacketParser;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

/// `ver` on the joint controller until a `VER=` line comes back.
pub(super) fn probe_sdh(addr: SocketAddr, deadline: Instant) -> Result<(), EmulatorError> {
    probe(addr, deadline, "joint controller", b"ver\r\n", |got| {
        got.split(|&b| b == b'\n').any(|l| l.starts_with(b"VER="))
    })
}

/// A controller-info query on the tactile controller until its reply packet comes back.
pub(super) fn probe_dsa(addr: SocketAddr, deadline: Instant) -> Result<(), EmulatorError> {
    let query =
        crate::hw::dsa::packet::encode_packet(crate::hw::dsa::packet::ids::CONTROLLER_INFO, &[]);
    probe(addr, deadline, "tactile controller", &query, |got| {
        let mut p = PacketParser::new();
        p.push(got);
        std::iter::from_fn(|| p.next_packet())
            .any(|r| r.is_ok_and(|pk| pk.id == crate::hw::dsa::packet::ids::CONTROLLER_INFO))
    })
}

fn probe(
    addr: SocketAddr,
    deadline: Instant,
    device: &str,
    request: &[u8],
    answered: impl Fn(&[u8]) -> bool,
) -> Result<(), EmulatorError> {
    use std::io::{Read, Write};
    let fail = |detail: String| EmulatorError::NotAnswering {
        device: device.to_string(),
        addr: addr.to_string(),
        detail,
    };
    let mut stream = std::net::TcpStream::connect_timeout(&addr, Duration::from_secs(2))
        .map_err(|e| fail(e.to_string()))?;
    let mut got = Vec::new();
    let mut next_send = Instant::now();
    let mut buf = [0u8; 1024];
    loop {
        let now = Instant::now();
        if now >= deadline {
            return Err(fail("no reply in time".into()));
        }
        if now >= next_send {
            stream.write_all(request).map_err(|e| fail(e.to_string()))?;
            next_send = now + Duration::from_millis(500);
        }
        let wait = (deadline - now).min(Duration::from_millis(100));
        stream
            .set_read_timeout(Some(wait.max(Duration::from_millis(1))))
            .map_err(|e| fail(e.to_string()))?;
        match stream.read(&mut buf) {
            Ok(0) => return Err(fail("connection closed".into())),
            Ok(n) => got.extend_from_slice(&buf[..n]),
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(e) => return Err(fail(e.to_string())),
        }
        if answered(&got) {
            return Ok(());
        }
    }
}
