//! `sdh2 check`: validate scenario files without running them.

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

/// Validate every file; prints one line per file. Returns the number of invalid files.
pub fn execute(args: &CheckArgs) -> usize {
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
    bad
}
