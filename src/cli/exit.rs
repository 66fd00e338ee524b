//! The one mapping from a subcommand's result to the process exit status.
//!
//! Every subcommand returns `Result<u8, CliError>`: `Ok` carries the status of a verdict the
//! command reached (a run met or not, a campaign's rate, files valid or not), `Err` a failure
//! that stopped it; [`exit_status`] prints the failure once and maps it.

use std::process::ExitCode;

/// Exit status: the run met its expected outcome / the command succeeded.
pub const EXIT_OK: u8 = 0;
/// Exit status: the run did not meet its expected outcome (or IK found no answer).
pub const EXIT_FAILED: u8 = 1;
/// Exit status: bad input (usage, unreadable or invalid scenario).
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit status: backend failure (communication, simulation).
pub const EXIT_BACKEND: u8 = 3;
/// Exit status of an interrupted campaign (128 + SIGINT); `--resume` continues it.
pub const EXIT_INTERRUPTED: u8 = 130;

/// A failure that stopped a subcommand, by the exit status it maps to.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The question has no answer (IK without a solution, an off-pad `cgx`): exit 1.
    #[error("{0}")]
    NoAnswer(String),
    /// Bad input (arguments, files, output paths): exit 2.
    #[error("{0}")]
    BadInput(String),
    /// The backend failed (communication, simulation, a recording sink): exit 3.
    #[error("{0}")]
    Backend(String),
}

impl CliError {
    /// Bad input, from anything printable.
    pub fn bad_input(e: impl std::fmt::Display) -> CliError {
        CliError::BadInput(e.to_string())
    }

    /// A backend failure, from anything printable.
    pub fn backend(e: impl std::fmt::Display) -> CliError {
        CliError::Backend(e.to_string())
    }

    /// The process exit status.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::NoAnswer(_) => EXIT_FAILED,
            CliError::BadInput(_) => EXIT_BAD_INPUT,
            CliError::Backend(_) => EXIT_BACKEND,
        }
    }
}

/// The exit status of `command`'s result (`sdh2 run`, ...), printing a failure on stderr as
/// `COMMAND: MESSAGE`.
pub fn exit_status(command: &str, result: Result<u8, CliError>) -> ExitCode {
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("{command}: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_failure_has_its_documented_status() {
        assert_eq!(CliError::NoAnswer("x".into()).exit_code(), 1);
        assert_eq!(CliError::bad_input("x").exit_code(), 2);
        assert_eq!(CliError::backend("x").exit_code(), 3);
        assert_eq!(EXIT_INTERRUPTED, 130);
    }
}
