//! `sdh2`: run the paper's experiments, check scenarios, compute kinematics, emulate a hand.

use clap::Parser;
use sdh2_testbed::cli::{self, Cli, Command};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A flag that Ctrl-C sets (the run or campaign then winds down and keeps what it has).
fn ctrl_c_flag(command: &str) -> Arc<AtomicBool> {
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&cancel);
    if let Err(e) = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed)) {
        eprintln!("{command}: warning: cannot install the Ctrl-C handler: {e}");
    }
    cancel
}

fn main() -> ExitCode {
    let args = Cli::parse();
    match args.command {
        Command::Run(r) => {
            let cancel = ctrl_c_flag("sdh2 run");
            match cli::run::execute(&r, cancel) {
                Ok(code) => ExitCode::from(code),
                Err(e) => {
                    eprintln!("sdh2 run: {e}");
                    ExitCode::from(e.exit_code())
                }
            }
        }
        Command::Sweep(w) => {
            let cancel = ctrl_c_flag("sdh2 sweep");
            match cli::sweep::execute(&w, cancel) {
                Ok(code) => ExitCode::from(code),
                Err(e) => {
                    eprintln!("sdh2 sweep: {e}");
                    ExitCode::from(e.exit_code())
                }
            }
        }
        Command::Check(c) => {
            let bad = cli::check::execute(&c);
            ExitCode::from(if bad == 0 {
                cli::EXIT_OK
            } else {
                cli::EXIT_BAD_INPUT
            })
        }
        Command::Emulate(e) => match sdh2_testbed::emulator::run(&e) {
            Ok(()) => ExitCode::from(cli::EXIT_OK),
            Err(err) => {
                eprintln!("sdh2 emulate: {err}");
                use sdh2_testbed::emulator::EmulatorError;
                use sdh2_testbed::record::mcap::McapExportError;
                let bad_input = matches!(
                    err,
                    EmulatorError::Config { .. }
                        | EmulatorError::Scenario(_)
                        | EmulatorError::Mcap(McapExportError::Create { .. })
                );
                ExitCode::from(if bad_input {
                    cli::EXIT_BAD_INPUT
                } else {
                    cli::EXIT_BACKEND
                })
            }
        },
        Command::Bench(b) => cli::bench::main(&b),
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
