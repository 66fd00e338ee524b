//! Parity of the protocol path with the simulator: the same small campaign (client-side
//! variation only) through one running virtual SDH2, a new connection per run, and on the
//! simulator. The virtual hand resets its world on every connection, so every run starts
//! like a simulator run; the success rate through the protocol must lie in the simulator's
//! 95 % interval.

use sdh2_testbed::emulator::{EmulateArgs, FaultChannel, spawn_with_factory};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn sdh2(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sdh2"))
        .args(args)
        .output()
        .expect("sdh2 runs")
}

fn report(dir: &Path) -> serde_json::Value {
    let t = std::fs::read_to_string(dir.join("report.json")).unwrap();
    serde_json::from_str(&t).unwrap()
}

fn show(o: &Output) -> String {
    format!(
        "status {:?}\n{}\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Not run by default: parity is issue 9's open criterion and it does not hold on the
/// SDH2-like hand model (measured on an idle machine, 20 runs: 20/20 on the simulator,
/// 11/20 through the virtual hand, early `quality_worsened` stops; this 5-run form failed
/// with 2/5). Run it with `cargo test --release --test sweep_emulator -- --ignored`.
#[test]
#[ignore = "issue 9: protocol-path parity fails on the current hand model (11/20 vs 20/20)"]
fn parity_campaign_through_the_virtual_hand() {
    let campaign = root().join("campaigns/parity_cylinder.toml");
    let c = campaign.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let sim_out = dir.path().join("sim");
    let o = sdh2(&[
        "sweep",
        c,
        "--runs",
        "5",
        "--out",
        sim_out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", show(&o));

    let args = EmulateArgs {
        listen: [127, 0, 0, 1].into(),
        sdh_port: 0,
        dsa_port: 0,
        scenario: Some(root().join("scenarios/cylinder.toml")),
        keep_state: false,
        pty: false,
        kinematic: false,
        fault: None,
        fault_channel: FaultChannel::Sdh,
        fault_after: 0,
        fault_count: None,
        fault_seed: 1,
        boot_delay_s: 0.0,
        debug_lines: false,
        time_scale: 1.0,
        encoder_error_deg: 0.0,
        duration_s: None,
    };
    let emu = spawn_with_factory(args.config().unwrap(), args.hand_factory().unwrap())
        .unwrap_or_else(|e| panic!("{e}"));
    let (sp, dp) = (
        emu.sdh_addr.port().to_string(),
        emu.dsa_addr.port().to_string(),
    );
    let hw_out = dir.path().join("hw");
    let o = sdh2(&[
        "sweep",
        c,
        "--runs",
        "5",
        "--out",
        hw_out.to_str().unwrap(),
        "--backend",
        "sdh2",
        "--tcp",
        "127.0.0.1",
        "--sdh-port",
        &sp,
        "--dsa-port",
        &dp,
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", show(&o));
    let (sim, hw) = (report(&sim_out), report(&hw_out));
    assert_eq!(hw["backend"], "sdh2");
    assert_eq!(
        hw["ok"], 5,
        "every run carried out through the protocol: {hw}"
    );
    assert_eq!(hw["object_dropped"], 0, "{hw}");
    let rate = hw["success_rate"].as_f64().unwrap();
    let ci = sim["success_ci"].as_array().unwrap();
    let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
    assert!(
        lo <= rate && rate <= hi,
        "protocol success rate {rate} outside the simulator's 95% interval [{lo}, {hi}]\nsim: {sim}\nhw: {hw}"
    );
}
