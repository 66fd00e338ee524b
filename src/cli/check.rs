//! `sdh2 check`: validate scenario files without running them.

use super::{CliError, EXIT_BAD_INPUT, EXIT_OK};
use crate::scenario::Scenario;
use clap::Args;
use std::path::PathBuf;

/// `sdh2 check` arguments.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Scenario files to validate.
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
}

/// Validate every file; prints one line per file (each invalid one's error on stderr). The
/// verdict is exit 0 when every file is valid, else 2.
pub fn execute(args: &CheckArgs) -> Result<u8, CliError> {
    let mut bad = 0;
    for path in &args.scenarios {
        match Scenario::load(path) {
            Ok(s) => println!("{}: ok ({})", path.display(), s.name),
            Err(e) => {
                eprintln!("{e}");
                bad += 1;
            }
        }
    }
    Ok(if bad == 0 { EXIT_OK } else { EXIT_BAD_INPUT })
}
