//! `sdh2 emulate`: serve a virtual SDH2 until Ctrl-C.

use super::{CliError, EXIT_OK};
use crate::emulator::{EmulateArgs, EmulatorError};
use crate::record::mcap::McapExportError;

/// Serve the virtual hand; a bad configuration, scenario or MCAP path is bad input, any
/// other failure the backend's.
pub fn execute(args: &EmulateArgs) -> Result<u8, CliError> {
    crate::emulator::run(args).map_err(|e| {
        let bad_input = matches!(
            e,
            EmulatorError::Config { .. }
                | EmulatorError::Scenario(_)
                | EmulatorError::Mcap(McapExportError::Create { .. })
        );
        if bad_input {
            CliError::bad_input(e)
        } else {
            CliError::backend(e)
        }
    })?;
    Ok(EXIT_OK)
}
