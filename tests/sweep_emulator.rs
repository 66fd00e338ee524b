//! Parity of the protocol path with the simulator: the same small campaign (client-side
//! variation only) through one running virtual SDH2, a new connection per run, and on the
//! simulator. The virtual hand resets its world on every connection, so every run starts
//! like a simulator run; the runs met through the protocol must match the simulator's
//! measured count, less at most one, and each protocol run must drop Qc nearly as far as
//! measured.

use sdh2_testbed::emulator::{EmulateOptions, spawn_with_factory};
mod support;

use support::cli::{report, root, sdh2, text as show};

/// The 5-run form of issue 9's parity campaign (2.5-3.5 min of wall-clock time). Re-measured
/// 2026-12-18 on the compliant pads with the full 20 runs on a loaded two-core machine (the command
/// is in tests/README.md): simulator 20 of 20 met, protocol 20 of 20, no drop on either; the
/// smallest Qc drop of a run 0.9825 (simulator), 0.9859 (protocol). (Issue 9 measured 18 of 20
/// through the protocol on an older model; before the virtual firmware stopped adding its own
/// integral to the simulated servo and the twist friction stopped creeping, 8 of 20.) The
/// simulator's 5 rows are deterministic: measured 5 met; the floor is one less.
const SIM_MIN_MET: u64 = 4;
/// Runs the protocol path may meet fewer than the simulator: measured minus one. The protocol
/// path is not deterministic (wall-clock frame timing), but it met 30 of 30 runs measured
/// (the 20 above and the ten of `hw_e2e`'s measurement). At a rate of 0.95, 5 runs lose two or
/// more with probability 2.3 % (binomial), at 0.99 with 0.1 %. (It was 2, from the rate 0.9 of
/// issue 9, which let a protocol path that meets 3 of 5 pass.)
const MAX_PROTOCOL_SHORTFALL: u64 = 1;
/// The smallest Qc drop of any protocol run, at least: the worst measured over the 20 runs
/// (0.9859) less 0.05, rounded down. A protocol path that meets its runs with half the Qc drop
/// (the scenario asks for 0.75 only) fails here.
const MIN_PROTOCOL_QC_DROP: f64 = 0.93;

/// The smallest `qc_drop_fraction` of the rows in `dir/runs.csv`, with its run.
fn worst_qc_drop(dir: &std::path::Path) -> (usize, f64) {
    let path = dir.join("runs.csv");
    let mut r = csv::Reader::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let col = r
        .headers()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .iter()
        .position(|c| c == "qc_drop_fraction")
        .unwrap_or_else(|| panic!("{}: no qc_drop_fraction column", path.display()));
    r.records()
        .map(|rec| {
            let rec = rec.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            rec[col].parse::<f64>().unwrap_or_else(|e| {
                panic!("{}: qc_drop_fraction {:?}: {e}", path.display(), &rec[col])
            })
        })
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |a, (i, d)| if d < a.1 { (i, d) } else { a },
        )
}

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
    let (run, drop) = worst_qc_drop(&hw_out);
    assert!(
        drop >= MIN_PROTOCOL_QC_DROP,
        "protocol run {run} dropped Qc by {drop:.4} only, at least {MIN_PROTOCOL_QC_DROP} expected\nhw: {hw}"
    );
}
