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
    let (command, result) = match args.command {
        Command::Run(r) => ("sdh2 run", cli::run::execute(&r, ctrl_c_flag("sdh2 run"))),
        Command::Sweep(w) => (
            "sdh2 sweep",
            cli::sweep::execute(&w, ctrl_c_flag("sdh2 sweep")),
        ),
        Command::Check(c) => ("sdh2 check", cli::check::execute(&c)),
        Command::Emulate(e) => ("sdh2 emulate", cli::emulate::execute(&e)),
        Command::Bench(b) => ("sdh2 bench", cli::bench::execute(&b)),
        Command::Kin(k) => ("sdh2 kin", cli::kin::execute(&k)),
    };
    cli::exit_status(command, result)
}
