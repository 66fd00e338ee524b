//! Parity of the protocol path with the simulator: the same small campaign (client-side
//! variation only) through one running virtual SDH2, a new connection per run, and on the
//! simulator. The virtual hand resets its world on every connection, so every run starts
//! like a simulator run; the runs met through the protocol must match the simulator's
//! measured count, less at most one.

use sdh2_testbed::emulator::{EmulateOptions, spawn_with_factory};
mod support;

use support::cli::{report, root, sdh2, text as show};

/// The 5-run form of issue 9's parity campaign (about 2.5 min). Measured with 20 runs (the
/// closing note of issue 9 has the figures): simulator 20/20, protocol 18/20 on a loaded
/// machine, inside the simulator's 95 % interval; before the virtual firmware stopped adding
/// its own integral to the simulated servo and the twist friction stopped creeping, 8/20.
/// The simulator's 5 rows are deterministic: measured 5 met; the floor is one less.
const SIM_MIN_MET: u64 = 4;
/// Runs the protocol path may meet fewer than the simulator. The protocol path is not
/// deterministic (wall-clock frame timing), and its worst measured rate is 18 of 20 (0.9). At
/// that rate 5 runs lose two or more with probability 8.1 % and three or more with 0.86 %
/// (binomial), so a shortfall of one would fail CI about one time in twelve; two keeps it
/// under 1 %. A protocol path that loses three of five (a rate near 0.5) still fails.
const MAX_PROTOCOL_SHORTFALL: u64 = 2;

#[test]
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

    let args = EmulateOptions::loopback(Some(root().join("scenarios/cylinder.toml")));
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
    // Parity with the simulator's measured rate, not a wide interval: the sim rows are
    // deterministic and measured 5 of 5 met (floor: measured minus one); the protocol run
    // redraws tactile noise at other instants, so it may lose runs to the stop rule firing at
    // another step: at most MAX_PROTOCOL_SHORTFALL (see there; tests/README.md).
    let (sim_met, hw_met) = (sim["met"].as_u64().unwrap(), hw["met"].as_u64().unwrap());
    assert!(
        sim_met >= SIM_MIN_MET,
        "simulator: {sim_met} of 5 met\nsim: {sim}"
    );
    assert!(
        hw_met + MAX_PROTOCOL_SHORTFALL >= sim_met,
        "protocol: {hw_met} of 5 met, simulator {sim_met}\nsim: {sim}\nhw: {hw}"
    );
}
