//! The command line's names for the library's fieldless enums (`--backend`, `--fault`,
//! `--fault-channel`): `clap::ValueEnum` for them lives here, so that `clap` stays in `cli`.

use crate::backend::BackendKind;
use crate::emulator::{FaultChannel, FaultKind};
use clap::ValueEnum;
use clap::builder::PossibleValue;

/// `impl ValueEnum` from one table of variant, name and help; the `match` over the table is
/// exhaustive, so a new variant without a name does not compile.
macro_rules! value_enum {
    ($t:ty { $($v:path => $name:expr, $help:literal;)* }) => {
        impl ValueEnum for $t {
            fn value_variants<'a>() -> &'a [Self] {
                &[$($v),*]
            }

            fn to_possible_value(&self) -> Option<PossibleValue> {
                Some(match self {
                    $($v => PossibleValue::new($name).help($help),)*
                })
            }
        }
    };
}

value_enum!(BackendKind {
    BackendKind::Sim => BackendKind::Sim.name(), "The rapier simulation of the SDH2 (default)";
    BackendKind::Sdh2 => BackendKind::Sdh2.name(),
        "A real SDH2 (or the virtual one from `sdh2 emulate`) over serial or TCP";
});

value_enum!(FaultKind {
    FaultKind::DropBytes => FaultKind::DropBytes.name(),
        "Drop part of each reply (the driver sees truncated replies and times out)";
    FaultKind::CorruptBytes => FaultKind::CorruptBytes.name(), "Flip bits in each reply";
    FaultKind::CrcError => FaultKind::CrcError.name(),
        "Bad CRC (RS232/pty) or the CRC_ERROR status (TCP, which has no CRC on SDH frames)";
    FaultKind::ErrorReply => FaultKind::ErrorReply.name(),
        "Answer with an error code (`E17` / status 17 / DSA ack error 1)";
    FaultKind::Stall => FaultKind::Stall.name(),
        "Stop answering (commands are still received and logged)";
    FaultKind::Disconnect => FaultKind::Disconnect.name(),
        "Close the connection once (later connections are served normally)";
});

value_enum!(FaultChannel {
    FaultChannel::Sdh => "sdh", "The joint controller";
    FaultChannel::Dsa => "dsa", "The tactile controller";
});

#[cfg(test)]
mod tests {
    use super::*;

    fn names<T: ValueEnum>() -> Vec<String> {
        T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value())
            .map(|p| p.get_name().to_owned())
            .collect()
    }

    #[test]
    fn command_line_names_are_the_library_names() {
        assert_eq!(names::<BackendKind>(), ["sim", "sdh2"]);
        let faults: Vec<&str> = FaultKind::value_variants()
            .iter()
            .map(|k| k.name())
            .collect();
        assert_eq!(names::<FaultKind>(), faults);
        assert_eq!(names::<FaultChannel>(), ["sdh", "dsa"]);
        for n in names::<FaultKind>() {
            assert_eq!(
                FaultKind::from_str(&n, false).map(|k| k.name()),
                Ok(n.as_str())
            );
        }
    }
}
