//! Outcomes of the paper's three experiments over perturbed runs (object shifted by a few mm,
//! other seeds): the before/after check for physics changes, until campaigns (`sdh2 sweep`)
//! take it over. Slow (about 40 runs), so ignored by default:
//!
//!     cargo test --release --test sim_outcomes -- --ignored --nocapture
//!
//! It prints one line per run and a tally per scenario, and fails when fewer than 80 % of the
//! runs of a scenario meet its expected outcome or hold the object.

use sdh2_testbed::cli::bench::run_on_sim;
use sdh2_testbed::scenario::Scenario;
use std::path::Path;

fn load(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
#[ignore = "slow: about 40 full runs; run with --ignored"]
fn perturbed_runs_meet_their_expectations() {
    let shifts_mm = [[0.0, 0.0], [-2.0, 0.0], [2.0, 0.0], [0.0, -3.0], [0.0, 3.0]];
    for name in ["cylinder", "ellipsoid", "two_curvature"] {
        let base = load(name);
        let (mut met, mut held, mut total) = (0, 0, 0);
        let mut qc_drop_sum = 0.0;
        for (k, d) in shifts_mm.iter().enumerate() {
            for seed in [base.seed, base.seed + 100 + k as u64] {
                let mut s = base.clone();
                s.world.object.position_mm[0] += d[0];
                s.world.object.position_mm[2] += d[1];
                let (summary, wall_s) = run_on_sim(&s, seed).unwrap_or_else(|e| panic!("{e}"));
                let qc = &summary.qc;
                let drop = match (qc.first(), qc.last()) {
                    (Some(a), Some(b)) if *a > 0.0 => (a - b) / a,
                    _ => 0.0,
                };
                println!(
                    "{name} dx {:+.0} dz {:+.0} seed {seed}: {} steps {} qc drop {:.3} dropped {} met {} ({:.0}x real time)",
                    d[0],
                    d[1],
                    summary.stop_reason,
                    summary.steps,
                    drop,
                    summary.object_dropped,
                    summary.expected_met,
                    summary.sim_time_s / wall_s
                );
                total += 1;
                met += usize::from(summary.expected_met);
                held += usize::from(!summary.object_dropped);
                qc_drop_sum += drop;
            }
        }
        println!(
            "{name}: met {met}/{total}, held {held}/{total}, mean qc drop {:.3}",
            qc_drop_sum / total as f64
        );
        assert!(5 * met >= 4 * total, "{name}: met {met}/{total}");
        assert!(5 * held >= 4 * total, "{name}: held {held}/{total}");
    }
}
