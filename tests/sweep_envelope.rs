//! The envelope tooling of `sdh2 sweep`: `--only RUN` writes a scenario that `sdh2 run`
//! reproduces exactly, `runs.csv` is in run order whatever the job count, `[report] grid`
//! draws a two-parameter heat map and is checked against `[vary]`, and the shipped envelope
//! campaigns load.

use std::path::{Path, PathBuf};

mod support;

use support::cli::{root, sdh2, text};

fn campaign(dir: &Path, name: &str, body: &str) -> PathBuf {
    let scenario = root().join("scenarios/cylinder_envelope.toml");
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(
        &p,
        format!("scenario = {:?}\n{body}", scenario.display().to_string()),
    )
    .unwrap();
    p
}

/// The printed row of `sweep --only`: header and values, as (column, value) pairs.
fn printed_row(stdout: &str) -> Vec<(String, String)> {
    let mut r = csv::Reader::from_reader(stdout.as_bytes());
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
    let rec = r.records().next().unwrap().unwrap();
    header
        .into_iter()
        .zip(rec.iter().map(str::to_owned))
        .collect()
}

/// The last value of the summary's `qc` array, parsed from its text.
fn last_qc_in(summary: &str) -> f64 {
    let start = summary.find("\"qc\"").unwrap();
    let open = start + summary[start..].find('[').unwrap();
    let close = open + summary[open..].find(']').unwrap();
    summary[open + 1..close]
        .split(',')
        .next_back()
        .unwrap()
        .trim()
        .parse()
        .unwrap()
}

fn get<'a>(row: &'a [(String, String)], col: &str) -> &'a str {
    &row.iter().find(|(c, _)| c == col).unwrap().1
}

/// `sweep --only RUN`, then `sdh2 run DIR/run-RUN.toml`: the same steps, stop reason and
/// final Qc, bit for bit, and the row equals that run's row of the whole campaign.
fn reproduce(campaign_file: &Path, run: u64, runs: u64) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("only");
    let o = sdh2(&[
        "sweep",
        campaign_file.to_str().unwrap(),
        "--only",
        &run.to_string(),
        "--runs",
        &runs.to_string(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    let row = printed_row(&stdout);
    assert_eq!(get(&row, "run"), run.to_string());
    let file = out.join(format!("run-{run}.toml"));
    let summary = dir.path().join("s.json");
    let r = sdh2(&[
        "run",
        file.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
    ]);
    assert!(matches!(r.status.code(), Some(0 | 1)), "{}", text(&r));
    let summary_text = std::fs::read_to_string(&summary).unwrap();
    let s: serde_json::Value = serde_json::from_str(&summary_text).unwrap();
    assert_eq!(s["seed"].as_u64().unwrap().to_string(), get(&row, "seed"));
    assert_eq!(s["steps"].as_u64().unwrap().to_string(), get(&row, "steps"));
    assert_eq!(s["stop_reason"].as_str().unwrap(), get(&row, "stop_reason"));
    assert_eq!(
        s["expected_met"].as_bool().unwrap().to_string(),
        get(&row, "expected_met")
    );
    let qc = s["qc"].as_array().unwrap();
    match get(&row, "qc_final") {
        // No grasp, no Qc.
        "" => assert!(qc.is_empty()),
        text => {
            let last: f64 = text.parse().unwrap();
            // Read with Rust's exact float parser: serde_json's default one can be an ulp off.
            assert_eq!(last_qc_in(&summary_text).to_bits(), last.to_bits());
        }
    }
    // The same row as in a sweep of the first `runs` runs.
    let all = dir.path().join("all");
    let o = sdh2(&[
        "sweep",
        campaign_file.to_str().unwrap(),
        "--runs",
        &runs.to_string(),
        "--jobs",
        "2",
        "--out",
        all.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
    let mut csv = csv::Reader::from_path(all.join("runs.csv")).unwrap();
    let header: Vec<String> = csv.headers().unwrap().iter().map(str::to_owned).collect();
    let rows: Vec<Vec<String>> = csv
        .records()
        .map(|r| r.unwrap().iter().map(str::to_owned).collect())
        .collect();
    let runs_col: Vec<String> = rows.iter().map(|r| r[0].clone()).collect();
    let in_order: Vec<String> = (0..runs).map(|i| i.to_string()).collect();
    assert_eq!(runs_col, in_order, "runs.csv is in run order");
    let full = &rows[run as usize];
    for (j, col) in header.iter().enumerate() {
        if col != "wall_s" {
            assert_eq!(&full[j], get(&row, col), "column {col}");
        }
    }
}

#[test]
fn only_run_writes_a_scenario_that_reproduces_the_row() {
    // Run 3 fails to grasp, run 2 is held and stops on a worse Qc.
    reproduce(&root().join("campaigns/envelope_friction_mass.toml"), 3, 4);
    reproduce(&root().join("campaigns/envelope_friction_mass.toml"), 2, 4);
}

#[test]
fn only_run_reproduces_a_run_with_a_drawn_imperfection_table() {
    reproduce(&root().join("campaigns/envelope_sensor.toml"), 2, 3);
}

#[test]
fn only_refuses_a_run_the_campaign_does_not_plan() {
    let dir = tempfile::tempdir().unwrap();
    let o = sdh2(&[
        "sweep",
        root()
            .join("campaigns/envelope_sensor.toml")
            .to_str()
            .unwrap(),
        "--only",
        "250",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--only 250"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_seed_above_the_largest_toml_integer_is_written_as_a_string_and_loads() {
    let text = std::fs::read_to_string(root().join("scenarios/cylinder.toml")).unwrap();
    let text = text.replace("seed = 7", "seed = \"18446744073709551615\"");
    let s = sdh2_testbed::scenario::parse_scenario(&text, Path::new("x.toml")).unwrap();
    assert_eq!(s.seed, u64::MAX);
    let neg = text.replace("\"18446744073709551615\"", "-3");
    let e = sdh2_testbed::scenario::parse_scenario(&neg, Path::new("x.toml")).unwrap_err();
    assert!(e.to_string().contains("x.toml:"), "{e}");
}

#[test]
fn a_grid_draws_a_heat_map_with_the_counts_of_its_cells() {
    let dir = tempfile::tempdir().unwrap();
    let c = campaign(
        dir.path(),
        "grid",
        "runs = 4\nseed = 3\n[vary]\n\"world.tactile.noise_std_counts\" = { choice = [0.0, 40.0] }\n\"world.tactile.imperfections.dead_cell_fraction\" = { choice = [0.0, 1.0] }\n[report]\ngrid = [\"world.tactile.noise_std_counts\", \"world.tactile.imperfections.dead_cell_fraction\"]\n",
    );
    let out = dir.path().join("out");
    let o = sdh2(&[
        "sweep",
        c.to_str().unwrap(),
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
    let svg = std::fs::read_to_string(out.join(
        "success_grid_world.tactile.noise_std_counts__world.tactile.imperfections.dead_cell_fraction.svg",
    ))
    .unwrap();
    // Every run is in one cell: the cells' run counts add up to 4, and every cell with runs
    // writes its count.
    let mut csv = csv::Reader::from_path(out.join("runs.csv")).unwrap();
    let header: Vec<String> = csv.headers().unwrap().iter().map(str::to_owned).collect();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let (a, b, met) = (
        col("world.tactile.noise_std_counts"),
        col("world.tactile.imperfections.dead_cell_fraction"),
        col("expected_met"),
    );
    let mut cells: std::collections::BTreeMap<(String, String), (u32, u32)> =
        std::collections::BTreeMap::new();
    for r in csv.records() {
        let r = r.unwrap();
        let e = cells.entry((r[a].to_owned(), r[b].to_owned())).or_default();
        e.1 += 1;
        if &r[met] == "true" {
            e.0 += 1;
        }
    }
    assert_eq!(cells.values().map(|c| c.1).sum::<u32>(), 4);
    // The cells' texts: plotters writes each on its own line.
    let mut found: Vec<String> = svg
        .lines()
        .map(str::trim)
        .filter(|l| {
            l.split_once('/').is_some_and(|(a, b)| {
                !a.is_empty()
                    && !b.is_empty()
                    && a.chars().all(|c| c.is_ascii_digit())
                    && b.chars().all(|c| c.is_ascii_digit())
            })
        })
        .map(str::to_owned)
        .collect();
    let mut expected: Vec<String> = cells.values().map(|(k, n)| format!("{k}/{n}")).collect();
    expected.sort();
    found.sort();
    assert_eq!(found, expected);
    // All cells dead: the controller never feels a contact and no run meets the outcome.
    for ((_, dead), (k, _)) in &cells {
        if dead == "1" {
            assert_eq!(*k, 0);
        }
    }
}

#[test]
fn a_grid_must_name_two_varied_paths() {
    let dir = tempfile::tempdir().unwrap();
    for (grid, what) in [
        ("[\"world.object.mass_kg\"]", "exactly two"),
        (
            "[\"world.object.mass_kg\", \"world.object.friction\"]",
            "world.object.friction",
        ),
    ] {
        let c = campaign(
            dir.path(),
            "bad",
            &format!(
                "runs = 2\nseed = 1\n[vary]\n\"world.object.mass_kg\" = {{ uniform = [0.03, 0.1] }}\n[report]\ngrid = {grid}\n"
            ),
        );
        let o = sdh2(&[
            "sweep",
            c.to_str().unwrap(),
            "--out",
            dir.path().join("o").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(
            err.contains("bad.toml:7:") && err.contains(what),
            "{}",
            text(&o)
        );
    }
}

#[test]
fn the_shipped_envelope_campaigns_load_and_their_grids_name_varied_paths() {
    let mut n = 0;
    for e in std::fs::read_dir(root().join("campaigns")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with("envelope_") {
            let c = sdh2_testbed::campaign::Campaign::load(&p)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            if let Some(g) = &c.grid {
                for path in g {
                    assert!(c.vary.iter().any(|v| v.path.as_str() == path));
                }
            }
            // Every drawn scenario is valid.
            for run in 0..c.runs.min(60) {
                let plan = sdh2_testbed::campaign::plan_run(&c, run);
                assert!(
                    plan.scenario.is_ok(),
                    "{name} run {run}: {:?}",
                    plan.scenario
                );
            }
            n += 1;
        }
    }
    assert!(n >= 8, "{n} envelope campaigns");
}

/// A mesh object's path is relative to its scenario: the run's file, written into another
/// folder, names the mesh by its absolute path, and reproduces the row from there.
#[test]
fn only_run_reproduces_a_mesh_objects_run_from_another_folder() {
    reproduce(&root().join("campaigns/egg.toml"), 1, 2);
}
