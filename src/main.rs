//! `sdh2`: run the paper's experiments, check scenarios, compute kinematics, emulate a hand.

use clap::Parser;
use sdh2_testbed::cli::{self, Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = Cli::parse();
    match args.command {
        Command::Kin(k) => match cli::kin::run(&k) {
            Ok(line) => {
                println!("{line}");
                ExitCode::from(cli::EXIT_OK)
            }
            Err(e) => {
                eprintln!("sdh2 kin: {e}");
                ExitCode::from(cli::EXIT_FAILED)
            }
        },
    }
}
