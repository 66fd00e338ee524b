//! Fault injection: which fault, on which channel, from when, for how long.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A kind of fault the virtual hand can inject into its replies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// Drop part of each reply (the driver sees truncated replies and times out).
    DropBytes,
    /// Flip bits in each reply.
    CorruptBytes,
    /// Bad CRC (RS232/pty) or the CRC_ERROR status (TCP, which has no CRC on SDH frames).
    CrcError,
    /// Answer with an error code (`E17` / status 17 / DSA ack error 1).
    ErrorReply,
    /// Stop answering (commands are still received and logged).
    Stall,
    /// Close the connection once (later connections are served normally).
    Disconnect,
}

impl FaultKind {
    /// Name as written on the command line.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::DropBytes => "drop-bytes",
            FaultKind::CorruptBytes => "corrupt-bytes",
            FaultKind::CrcError => "crc-error",
            FaultKind::ErrorReply => "error-reply",
            FaultKind::Stall => "stall",
            FaultKind::Disconnect => "disconnect",
        }
    }
}

/// Which controller a fault hits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultChannel {
    /// The joint controller.
    Sdh,
    /// The tactile controller.
    Dsa,
}

/// A fault schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FaultPlan {
    /// The fault.
    pub kind: FaultKind,
    /// The channel it hits.
    pub channel: FaultChannel,
    /// Replies (SDH) or packets (DSA) sent normally before the fault starts.
    pub after: u64,
    /// How many replies/packets it affects; `None` = all from then on.
    pub count: Option<u64>,
    /// Seed of the byte positions chosen.
    pub seed: u64,
}

/// What to do with one outgoing reply.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FaultAction {
    /// Send it as is.
    Pass,
    /// Send these (damaged) bytes instead.
    Replace(Vec<u8>),
    /// Answer with an error instead (the server builds the error reply).
    ErrorReply,
    /// Answer with a CRC error instead (the server builds it for its protocol).
    CrcError,
    /// Send nothing.
    Silence,
    /// Close the connection.
    Disconnect,
}

/// Applies a [`FaultPlan`] to one channel's replies, counting them.
#[derive(Debug)]
pub struct FaultInjector {
    plan: Option<FaultPlan>,
    sent: u64,
    disconnected: bool,
    rng: ChaCha8Rng,
}

impl FaultInjector {
    /// An injector for `channel`; plans for the other channel are ignored.
    pub fn new(plan: Option<FaultPlan>, channel: FaultChannel) -> Self {
        let plan = plan.filter(|p| p.channel == channel);
        let seed = plan.map(|p| p.seed).unwrap_or(0);
        FaultInjector {
            plan,
            sent: 0,
            disconnected: false,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// Whether the fault has started (and not ended) at the current reply.
    pub fn active(&self) -> bool {
        match self.plan {
            None => false,
            Some(p) => self.sent >= p.after && p.count.is_none_or(|c| self.sent < p.after + c),
        }
    }

    /// The fault kind in force for the next reply, if any.
    pub fn kind(&self) -> Option<FaultKind> {
        if self.active() {
            self.plan.map(|p| p.kind)
        } else {
            None
        }
    }

    /// Decide the fate of the next reply `bytes` and count it.
    pub fn apply(&mut self, bytes: &[u8]) -> FaultAction {
        let kind = self.kind();
        self.sent += 1;
        match kind {
            None => FaultAction::Pass,
            Some(FaultKind::DropBytes) => {
                let keep = if bytes.len() > 1 {
                    self.rng.random_range(0..bytes.len())
                } else {
                    0
                };
                FaultAction::Replace(bytes[..keep].to_vec())
            }
            Some(FaultKind::CorruptBytes) => {
                let mut out = bytes.to_vec();
                if !out.is_empty() {
                    // Always damage the first byte (the header the driver checks), plus one more.
                    out[0] ^= 0x5A;
                    let i = self.rng.random_range(0..out.len());
                    out[i] ^= 1 << self.rng.random_range(0..8u32);
                }
                FaultAction::Replace(out)
            }
            Some(FaultKind::CrcError) => FaultAction::CrcError,
            Some(FaultKind::ErrorReply) => FaultAction::ErrorReply,
            Some(FaultKind::Stall) => FaultAction::Silence,
            Some(FaultKind::Disconnect) if !self.disconnected => {
                self.disconnected = true;
                FaultAction::Disconnect
            }
            Some(FaultKind::Disconnect) => FaultAction::Pass,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(kind: FaultKind, count: Option<u64>) -> Option<FaultPlan> {
        Some(FaultPlan {
            kind,
            channel: FaultChannel::Sdh,
            after: 2,
            count,
            seed: 7,
        })
    }

    #[test]
    fn starts_after_n_and_lasts_count() {
        let mut f = FaultInjector::new(plan(FaultKind::Stall, Some(2)), FaultChannel::Sdh);
        let got: Vec<FaultAction> = (0..6).map(|_| f.apply(b"abc")).collect();
        use FaultAction::*;
        assert_eq!(got, vec![Pass, Pass, Silence, Silence, Pass, Pass]);
    }

    #[test]
    fn other_channel_is_untouched_and_disconnect_is_one_shot() {
        let mut f = FaultInjector::new(plan(FaultKind::Stall, None), FaultChannel::Dsa);
        assert!((0..10).all(|_| f.apply(b"x") == FaultAction::Pass));
        let mut d = FaultInjector::new(plan(FaultKind::Disconnect, None), FaultChannel::Sdh);
        let got: Vec<FaultAction> = (0..5).map(|_| d.apply(b"x")).collect();
        assert_eq!(
            got.iter()
                .filter(|a| **a == FaultAction::Disconnect)
                .count(),
            1
        );
        assert_eq!(got[2], FaultAction::Disconnect);
    }

    #[test]
    fn corruption_always_changes_the_header() {
        let mut f = FaultInjector::new(plan(FaultKind::CorruptBytes, None), FaultChannel::Sdh);
        for _ in 0..2 {
            f.apply(b"ok");
        }
        for _ in 0..50 {
            match f.apply(b"POS=1,2,3") {
                FaultAction::Replace(b) => assert_ne!(b[0], b'P'),
                other => panic!("unexpected {other:?}"),
            }
        }
    }
}
