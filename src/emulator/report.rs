//! What the virtual hand saw: every command, out-of-limit targets, target steps.

use crate::hand::{Axis, JointLimits, NUM_AXES};

/// Most commands kept in the log (later ones are counted, the last ones always kept).
pub const MAX_LOGGED: usize = 100_000;
/// Tolerance of the limit check, deg (f32 transport of an exact limit).
const LIMIT_TOL_DEG: f64 = 1e-3;

/// One command received by the joint controller.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandRecord {
    /// Emulator time since start, s.
    pub t_s: f64,
    /// Lower-case command name (`p`, `tpap`, `power`, `stop`, `m`, ...).
    pub name: String,
    /// The 7 parameters of a vector setter.
    pub values: Option<[f64; NUM_AXES]>,
    /// Received as a binary frame.
    pub binary: bool,
}

impl CommandRecord {
    /// True for `power` with every axis off.
    pub fn is_power_off(&self) -> bool {
        self.name == "power" && self.values.is_some_and(|v| v.iter().all(|&x| x == 0.0))
    }
}

/// A target outside the joint limits that reached the virtual hand.
#[derive(Debug, Clone, PartialEq)]
pub struct OutOfLimit {
    /// When, s.
    pub t_s: f64,
    /// The command.
    pub command: String,
    /// The axis.
    pub axis: Axis,
    /// The value, deg.
    pub value_deg: f64,
}

/// The emulator's report.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EmulatorReport {
    /// Joint-controller commands, in order (the first [`MAX_LOGGED`], then the latest).
    pub commands: Vec<CommandRecord>,
    /// Commands received in total.
    pub command_count: u64,
    /// Tactile-controller packets received.
    pub dsa_packets: u64,
    /// Frames pushed.
    pub frames_sent: u64,
    /// Out-of-limit targets received.
    pub out_of_limit: Vec<OutOfLimit>,
    /// Largest change of any axis target between two consecutive target commands, deg.
    pub max_target_step_deg: f64,
    /// Connections accepted on (joint, tactile) channels.
    pub connections: [u64; 2],
    /// Times a new joint-controller connection started from a fresh world.
    pub resets: u64,
    /// Faults injected.
    pub faults_injected: u64,
    /// Largest lag of the simulation behind (scaled) real time, s.
    pub max_sim_lag_s: f64,
    last_targets: Option<[f64; NUM_AXES]>,
}

impl EmulatorReport {
    /// A new client starts on a fresh world: its first target is not a step from the
    /// previous client's last one.
    pub fn start_client(&mut self) {
        self.last_targets = None;
    }

    /// Log one command; target commands (`p`, `tpap`) are checked against `limits`.
    pub fn record(&mut self, rec: CommandRecord, limits: &JointLimits) {
        self.command_count += 1;
        if (rec.name == "p" || rec.name == "tpap")
            && let Some(v) = rec.values
        {
            for a in Axis::ALL {
                let x = v[a.index()];
                let lo = limits.lower.get(a).to_degrees() - LIMIT_TOL_DEG;
                let hi = limits.upper.get(a).to_degrees() + LIMIT_TOL_DEG;
                if !(lo..=hi).contains(&x) {
                    self.out_of_limit.push(OutOfLimit {
                        t_s: rec.t_s,
                        command: rec.name.clone(),
                        axis: a,
                        value_deg: x,
                    });
                }
            }
            if let Some(prev) = self.last_targets {
                let step = prev
                    .iter()
                    .zip(&v)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                self.max_target_step_deg = self.max_target_step_deg.max(step);
            }
            self.last_targets = Some(v);
        }
        if self.commands.len() >= MAX_LOGGED {
            // Keep the head for context and a sliding tail for the last commands.
            self.commands.drain(MAX_LOGGED / 2..MAX_LOGGED / 2 + 1);
        }
        self.commands.push(rec);
    }

    /// The last `n` commands, oldest first.
    pub fn last_commands(&self, n: usize) -> &[CommandRecord] {
        &self.commands[self.commands.len().saturating_sub(n)..]
    }

    /// True when the last two commands were `stop` and then `power` all off.
    pub fn ended_with_stop_and_power_off(&self) -> bool {
        matches!(self.last_commands(2), [a, b] if a.name == "stop" && b.is_power_off())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(name: &str, values: Option<[f64; 7]>) -> CommandRecord {
        CommandRecord {
            t_s: 0.0,
            name: name.into(),
            values,
            binary: true,
        }
    }

    #[test]
    fn flags_out_of_limit_targets_and_tracks_steps() {
        let mut r = EmulatorReport::default();
        let l = JointLimits::sdh2();
        r.record(rec("p", Some([90.0, -90.0, 0.0, 0.0, 0.0, 0.0, 0.0])), &l);
        assert!(r.out_of_limit.is_empty());
        r.record(
            rec("tpap", Some([91.0, -90.0, 0.0, 0.0, 0.0, 0.0, 3.0])),
            &l,
        );
        assert_eq!(r.out_of_limit.len(), 1);
        assert_eq!(r.out_of_limit[0].axis, Axis::Base);
        assert!((r.max_target_step_deg - 3.0).abs() < 1e-12);
        r.record(rec("stop", None), &l);
        r.record(rec("power", Some([0.0; 7])), &l);
        assert!(r.ended_with_stop_and_power_off());
        r.record(rec("power", Some([1.0; 7])), &l);
        assert!(!r.ended_with_stop_and_power_off());
    }
}
