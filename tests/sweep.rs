//! `sdh2 sweep` end to end: the shipped campaigns load, bad campaign files and flags are
//! refused with the file, line and field named (exit 2), rows do not depend on the job count
//! or the sharding, shards merge into the unsharded result, an interrupted campaign keeps its
//! rows and `--resume` finishes it, and a small cylinder campaign reports what its rows say.

use sdh2_testbed::campaign::{Campaign, CampaignError, parse_campaign, plan_run};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

mod support;

use support::cli::{report, root, sdh2, text};

/// A campaign file in `dir` over the shipped cylinder scenario.
fn campaign(dir: &Path, name: &str, body: &str) -> PathBuf {
    let scenario = root().join("scenarios/cylinder.toml");
    let p = dir.join(format!("{name}.toml"));
    let text = format!("scenario = {:?}\n{body}", scenario.display().to_string());
    std::fs::write(&p, text).unwrap();
    p
}

/// Floors for the first 12 runs of a shipped object campaign.
struct Prefix {
    /// Runs that meet their expected outcome, at least.
    min_met: usize,
    /// Objects dropped, at most.
    max_drops: u64,
    /// The smallest Qc drop of any run, at least. The scenarios' own criterion (a drop of 0.75,
    /// 0.35 for the two-curvature body) is far below what the runs measure, so a regression
    /// that halves the Qc drop of every run would still meet it (seen with the stop rule taking
    /// a small improvement for a worsening: two-curvature drops of 0.50-0.73, 12 of 12 met).
    min_qc_drop: f64,
}

/// Among the first 12 runs of each shipped object campaign (`docs/campaigns/<name>/runs.csv`,
/// the rows are deterministic; re-measured 2026-12-18 with `sdh2 sweep campaigns/<name>.toml
/// --runs 12 --out DIR`, rows identical to the docs' first 12): the cylinder and the
/// two-curvature body meet 12, the ellipsoid 11 (its run 4 stops at a Qc drop of 0.7285, under
/// the scenario's 0.75), none drops. The met floors are the measured count minus one (cylinder,
/// two-curvature); the ellipsoid's stays at 11, the measured count (it was set as 12 measured
/// minus one; lowering it would loosen the test, which is for a physics change to argue). The Qc
/// drop floor is the
/// worst run's drop less 0.05, rounded down to two decimals: worst 0.9573 (cylinder run 9),
/// 0.7285 (ellipsoid run 4), 0.9713 (two-curvature run 4).
const CYLINDER: Prefix = Prefix {
    min_met: 11,
    max_drops: 0,
    min_qc_drop: 0.90,
};
/// Of the 20 runs of `small_cylinder_campaign_reports_its_rows`: measured 20 met, minus one.
const SMALL_CAMPAIGN_MIN_MET: usize = 19;
const ELLIPSOID: Prefix = Prefix {
    min_met: 11,
    max_drops: 0,
    min_qc_drop: 0.67,
};
const TWO_CURVATURE: Prefix = Prefix {
    min_met: 11,
    max_drops: 0,
    min_qc_drop: 0.92,
};

/// A quick campaign: few manipulation steps, so each run takes a fraction of a second.
const QUICK: &str = r#"runs = 6
seed = 11
[set]
"controller.max_steps" = 4
"control.hold_after_s" = 0.2
[vary]
"world.object.position_mm[0]" = { offset = [-3.0, 3.0] }
"world.tactile.noise_std_counts" = { choice = [0.0, 4.0] }
"#;

/// runs.csv with the wall_s column blanked (the one column that may differ between repeats).
fn rows_without_wall(dir: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(dir.join("runs.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let wall = h.iter().position(|c| c == "wall_s").unwrap();
    let mut rows: Vec<Vec<String>> = vec![h.iter().map(str::to_owned).collect()];
    for rec in r.records() {
        let mut v: Vec<String> = rec.unwrap().iter().map(str::to_owned).collect();
        v[wall].clear();
        rows.push(v);
    }
    rows
}

fn report_without_throughput(dir: &Path) -> serde_json::Value {
    let mut r = report(dir);
    r.as_object_mut().unwrap().remove("throughput");
    r
}

fn svgs(dir: &Path) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn shipped_campaigns_load() {
    let dir = root().join("campaigns");
    let mut names = Vec::new();
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let c = Campaign::load(&p).unwrap_or_else(|e| panic!("{e}"));
            assert!(c.runs >= 20, "{}: {} runs", p.display(), c.runs);
            assert!(!c.vary.is_empty());
            names.push(c.name);
        }
    }
    names.sort();
    assert_eq!(
        names,
        [
            "controller_params",
            "cylinder",
            "cylinder_friction_margin",
            "cylinder_guarded",
            "cylinder_joint_limit_distance",
            "cylinder_manipulability",
            "cylinder_resense",
            "cylinder_weighted",
            "egg",
            "egg_guarded",
            "ellipsoid",
            "ellipsoid_friction_margin",
            "ellipsoid_guarded",
            "ellipsoid_joint_limit_distance",
            "ellipsoid_manipulability",
            "ellipsoid_weighted",
            "envelope_friction_mass",
            "envelope_friction_mass_contact_loss",
            "envelope_friction_mass_guarded",
            "envelope_friction_mass_resense",
            "envelope_friction_mass_swap",
            "envelope_geometry",
            "envelope_geometry_contact_loss",
            "envelope_geometry_guarded",
            "envelope_geometry_resense",
            "envelope_geometry_swap",
            "envelope_noise_dead",
            "envelope_noise_dead_contact_loss",
            "envelope_noise_dead_guarded",
            "envelope_noise_dead_resense",
            "envelope_noise_dead_swap",
            "envelope_sensor",
            "envelope_sensor_contact_loss",
            "envelope_sensor_guarded",
            "envelope_sensor_resense",
            "envelope_sensor_swap",
            "parity_cylinder",
            "push_grasp_axis",
            "push_in_plane",
            "two_curvature",
            "two_curvature_guarded"
        ]
    );
}

#[test]
fn columns_follow_the_file_order() {
    let dir = tempfile::tempdir().unwrap();
    let p = campaign(dir.path(), "c", QUICK);
    let c = Campaign::load(&p).unwrap();
    let paths: Vec<String> = c.vary.iter().map(|v| v.path.to_string()).collect();
    assert_eq!(
        paths,
        [
            "world.object.position_mm[0]",
            "world.tactile.noise_std_counts"
        ]
    );
}

fn refused(body: &str, want_line: usize, want: &str) {
    let dir = tempfile::tempdir().unwrap();
    let p = campaign(dir.path(), "bad", body);
    let text = std::fs::read_to_string(&p).unwrap();
    match parse_campaign(&text, &p) {
        Err(CampaignError::At { line, message, .. }) => {
            assert_eq!(line, want_line, "{message}");
            assert!(message.contains(want), "`{message}` lacks `{want}`");
        }
        other => panic!("{body}: expected a located error, got {other:?}"),
    }
    // The command line says the same and exits 2 before running anything.
    let out = dir.path().join("out");
    let o = sdh2(&["sweep", p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text_of(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("bad.toml:{want_line}:")),
        "{}",
        text_of(&o)
    );
    assert!(!out.join("runs.csv").exists());
}

fn text_of(o: &Output) -> String {
    text(o)
}

#[test]
fn bad_campaign_files_name_the_line() {
    // Line 1 is the scenario line the helper writes.
    refused("runs = 5\nseed = 1\ncolour = 3\n", 4, "colour");
    refused(
        "runs = 5\nseed = 1\n[vary]\n\"world.object.colour\" = { uniform = [0.0, 1.0] }\n",
        5,
        "no field `world.object.colour`",
    );
    refused(
        "runs = 5\nseed = 1\n[vary]\n\"world.object.position_mm[3]\" = { offset = [0.0, 1.0] }\n",
        5,
        "no element 3",
    );
    refused(
        "runs = 5\nseed = 1\n[vary]\n\"world.tactile.patch_kernel\" = { uniform = [0.0, 1.0] }\n",
        5,
        "a string",
    );
    refused(
        "runs = 5\nseed = 1\n[vary]\n\"controller.max_steps\" = { uniform = [10.0, 20.0] }\n",
        5,
        "uniform_int",
    );
    refused(
        "runs = 5\nseed = 1\n[vary]\n\"world.object.mass_kg\" = { uniform = [0.2, 0.1] }\n",
        5,
        "lo <= hi",
    );
    refused(
        "runs = 5\nseed = 1\n[vary]\n\"world.object.mass_kg\" = { triangular = [0.1, 0.2] }\n",
        5,
        "triangular",
    );
    refused(
        "runs = 5\nseed = 1\n[vary]\n\"world.object.mass_kg\" = { choice = [0.1, \"heavy\"] }\n",
        5,
        "choice[1]",
    );
    refused(
        "runs = 5\nseed = 1\n[vary]\n\"seed\" = { uniform_int = [1, 9] }\n",
        5,
        "campaign seed",
    );
    refused("runs = 0\nseed = 1\n", 2, "runs must be in");
    refused(
        "runs = 5\nseed = 1\n[set]\n\"controller.mu\" = \"slippery\"\n",
        5,
        "controller.mu",
    );
}

#[test]
fn a_missing_base_scenario_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.toml");
    std::fs::write(&p, "scenario = \"nowhere.toml\"\nruns = 2\nseed = 1\n").unwrap();
    let err = Campaign::load(&p).unwrap_err().to_string();
    assert!(
        err.contains("c.toml:1:") && err.contains("nowhere.toml"),
        "{err}"
    );
}

#[test]
fn bad_flags_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let p = campaign(dir.path(), "c", QUICK);
    let c = p.to_str().unwrap();
    let out = dir.path().join("o");
    let o = out.to_str().unwrap();
    for args in [
        vec!["sweep", c, "--out", o, "--shard", "2/2"],
        vec!["sweep", c, "--out", o, "--shard", "x"],
        vec!["sweep", c, "--out", o, "--jobs", "0"],
        vec!["sweep", c],
        vec!["sweep", "/nonexistent/campaign.toml", "--out", o],
        vec!["sweep", c, "--out", o, "--backend", "sdh2"],
    ] {
        let r = sdh2(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", text(&r));
        assert!(!String::from_utf8_lossy(&r.stderr).contains("panicked"));
    }
}

#[test]
fn an_unreachable_hand_exits_3() {
    // A port nobody listens on: the first connection fails and the campaign stops.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let dir = tempfile::tempdir().unwrap();
    let client_side =
        "runs = 3\nseed = 1\n[vary]\n\"controller.joint_step_deg\" = { uniform = [0.4, 0.6] }\n";
    let p = campaign(dir.path(), "c", client_side);
    let out = dir.path().join("o");
    let port = port.to_string();
    // A campaign that changes the world cannot run on a hand: refused before connecting.
    let world = campaign(dir.path(), "w", QUICK);
    let r = sdh2(&[
        "sweep",
        world.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--backend",
        "sdh2",
        "--tcp",
        "127.0.0.1",
        "--sdh-port",
        &port,
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", text(&r));
    assert!(String::from_utf8_lossy(&r.stderr).contains("world.object.position_mm[0]"));
    let r = sdh2(&[
        "sweep",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--backend",
        "sdh2",
        "--tcp",
        "127.0.0.1",
        "--sdh-port",
        &port,
        "--dsa-port",
        &port,
    ]);
    assert_eq!(r.status.code(), Some(3), "{}", text(&r));
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "one error row: {csv}");
    assert!(csv.contains(",error,"), "{csv}");
}

#[test]
fn invalid_draws_are_recorded_with_their_reason() {
    let dir = tempfile::tempdir().unwrap();
    let p = campaign(
        dir.path(),
        "c",
        "runs = 4\nseed = 5\n[vary]\n\"world.object.mass_kg\" = { uniform = [-0.2, -0.1] }\n",
    );
    // The planner says why, naming the run and the drawn value.
    let c = Campaign::load(&p).unwrap();
    let why = plan_run(&c, 2).scenario.unwrap_err();
    assert!(
        why.starts_with("run 2 (world.object.mass_kg = -0.1") && why.contains("mass_kg"),
        "{why}"
    );
    let out = dir.path().join("o");
    let r = sdh2(&["sweep", p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(0), "{}", text(&r));
    let rows = rows_without_wall(&out);
    assert_eq!(rows.len(), 5);
    let status = rows[0].iter().position(|c| c == "status").unwrap();
    let failure = rows[0].iter().position(|c| c == "failure").unwrap();
    for (i, row) in rows[1..].iter().enumerate() {
        assert_eq!(row[status], "invalid");
        assert!(row[failure].starts_with(&format!("run {i} ")), "{row:?}");
    }
    let rep = report(&out);
    assert_eq!(rep["invalid"], 4);
    assert_eq!(rep["ok"], 0);
}

fn sweep_into(campaign: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "sweep",
        campaign.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = sdh2(&args);
    assert_eq!(o.status.code(), Some(0), "{extra:?}: {}", text(&o));
    o
}

#[test]
fn rows_are_the_same_whatever_the_jobs_and_shards() {
    let dir = tempfile::tempdir().unwrap();
    let p = campaign(dir.path(), "c", QUICK);
    let d = dir.path();
    sweep_into(&p, &d.join("j1"), &["--jobs", "1"]);
    sweep_into(&p, &d.join("j2"), &["--jobs", "2"]);
    sweep_into(&p, &d.join("s0"), &["--jobs", "2", "--shard", "0/2"]);
    sweep_into(&p, &d.join("s1"), &["--jobs", "1", "--shard", "1/2"]);
    let whole = rows_without_wall(&d.join("j1"));
    assert_eq!(whole.len(), 7, "{whole:?}");
    assert_eq!(whole, rows_without_wall(&d.join("j2")));
    // `--runs 3` previews the first three rows of the same campaign.
    sweep_into(&p, &d.join("r3"), &["--runs", "3"]);
    assert_eq!(&whole[..4], &rows_without_wall(&d.join("r3"))[..]);
    let s0 = rows_without_wall(&d.join("s0"));
    assert_eq!(s0.len(), 4);
    assert!(
        s0[1..]
            .iter()
            .all(|r| r[0].parse::<u64>().unwrap() % 2 == 0)
    );
    let m = sdh2(&[
        "sweep",
        "merge",
        d.join("s1").to_str().unwrap(),
        d.join("s0").to_str().unwrap(),
        "--out",
        d.join("merged").to_str().unwrap(),
    ]);
    assert_eq!(m.status.code(), Some(0), "{}", text(&m));
    assert_eq!(whole, rows_without_wall(&d.join("merged")));
    assert_eq!(
        report_without_throughput(&d.join("j1")),
        report_without_throughput(&d.join("merged"))
    );
    assert_eq!(svgs(&d.join("j1")), svgs(&d.join("merged")));
    assert_eq!(
        svgs(&d.join("j1")).len(),
        4,
        "2 parameters + qc drop + stop reasons"
    );
    // A merge into a folder that has rows, or of different campaigns, is refused.
    let again = sdh2(&[
        "sweep",
        "merge",
        d.join("s0").to_str().unwrap(),
        "--out",
        d.join("merged").to_str().unwrap(),
    ]);
    assert_eq!(again.status.code(), Some(2), "{}", text(&again));
    let other = campaign(d, "other", &QUICK.replace("seed = 11", "seed = 12"));
    sweep_into(&other, &d.join("other"), &["--shard", "0/2"]);
    let mixed = sdh2(&[
        "sweep",
        "merge",
        d.join("s1").to_str().unwrap(),
        d.join("other").to_str().unwrap(),
        "--out",
        d.join("mixed").to_str().unwrap(),
    ]);
    assert_eq!(mixed.status.code(), Some(2), "{}", text(&mixed));
    assert!(String::from_utf8_lossy(&mixed.stderr).contains("different campaigns"));
}

#[test]
fn resume_carries_out_only_the_missing_rows() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p = campaign(d, "c", QUICK);
    sweep_into(&p, &d.join("full"), &[]);
    // An interrupted campaign: the manifest, and three rows of six, the last one cut off.
    let part = d.join("part");
    std::fs::create_dir_all(&part).unwrap();
    std::fs::copy(d.join("full/campaign.json"), part.join("campaign.json")).unwrap();
    let csv = std::fs::read_to_string(d.join("full/runs.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let kept = format!(
        "{}\n{}\n{}\n{}",
        lines[0],
        lines[1],
        lines[2],
        &lines[3][..10]
    );
    std::fs::write(part.join("runs.csv"), kept).unwrap();
    // Without --resume the rows are never overwritten.
    let o = sdh2(&[
        "sweep",
        p.to_str().unwrap(),
        "--out",
        part.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    let o = sweep_into(&p, &part, &["--resume"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("2 of 6 runs already"), "{err}");
    assert!(err.contains("cut off"), "{err}");
    assert_eq!(rows_without_wall(&d.join("full")), rows_without_wall(&part));
    assert_eq!(report(&part)["throughput"]["runs_executed"], 4);
    // Rows of another campaign are refused.
    let other = campaign(d, "other", &QUICK.replace("seed = 11", "seed = 12"));
    let o = sdh2(&[
        "sweep",
        other.to_str().unwrap(),
        "--out",
        part.to_str().unwrap(),
        "--resume",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

#[test]
fn ctrl_c_keeps_every_finished_row() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p = campaign(d, "c", &QUICK.replace("runs = 6", "runs = 40"));
    let out = d.join("o");
    let child = Command::new(env!("CARGO_BIN_EXE_sdh2"))
        .args(["sweep", p.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(["--jobs", "1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let rows = out.join("runs.csv");
    support::poll::wait_until("3 rows in runs.csv", Duration::from_secs(60), || {
        std::fs::read_to_string(&rows).is_ok_and(|t| t.lines().count() >= 3)
    });
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    let after = rows_without_wall(&out);
    assert!(after.len() >= 3 && after.len() < 41, "{} rows", after.len());
    let c = Campaign::load(&p).unwrap();
    for row in &after[1..] {
        let run: u64 = row[0].parse().unwrap();
        assert_eq!(row[1], plan_run(&c, run).seed.to_string());
    }
    sweep_into(&p, &out, &["--resume"]);
    let done = rows_without_wall(&out);
    assert_eq!(done.len(), 41);
    assert_eq!(&done[..after.len()], &after[..]);
}

/// The small campaign CI runs: 20 cylinders placed within +-2 mm, with their own seeds. The
/// report must say what the rows say, computed here independently of the report code.
#[test]
fn small_cylinder_campaign_reports_its_rows() {
    let dir = tempfile::tempdir().unwrap();
    let p = campaign(
        dir.path(),
        "ci",
        "runs = 20\nseed = 2026\nmin_success_rate = 0.4\n[vary]\n\
         \"world.object.position_mm[0]\" = { offset = [-2.0, 2.0] }\n\
         \"world.object.position_mm[2]\" = { offset = [-2.0, 2.0] }\n",
    );
    let out = dir.path().join("o");
    let o = sweep_into(&p, &out, &[]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("success:"), "{stdout}");
    let rows = rows_without_wall(&out);
    assert_eq!(rows.len(), 21);
    let col = |name: &str| rows[0].iter().position(|c| c == name).unwrap();
    let (status, met, dropped, reason) = (
        col("status"),
        col("expected_met"),
        col("object_dropped"),
        col("stop_reason"),
    );
    let ok = rows[1..].iter().filter(|r| r[status] == "ok").count();
    let k = rows[1..].iter().filter(|r| r[met] == "true").count();
    let drops = rows[1..].iter().filter(|r| r[dropped] == "true").count();
    assert_eq!(ok, 20, "every run carried out");
    let rep = report(&out);
    assert_eq!(rep["runs"], 20);
    assert_eq!(rep["ok"], 20);
    assert_eq!(rep["met"], k as u64);
    assert_eq!(rep["object_dropped"], drops as u64);
    let rate = rep["success_rate"].as_f64().unwrap();
    assert!((rate - k as f64 / 20.0).abs() < 1e-12);
    let ci = rep["success_ci"].as_array().unwrap();
    let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
    assert!(
        lo <= rate && rate <= hi && hi - lo > 0.05,
        "{lo} {rate} {hi}"
    );
    let reasons: u64 = rep["stop_reasons"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(reasons, 20);
    let first_reason = &rows[1][reason];
    assert!(rep["stop_reasons"][first_reason].as_u64().unwrap() >= 1);
    // The grasp holds near the shipped placement. The rows are deterministic (each run's
    // seed comes from the campaign's): measured 20 of 20 met, 0 dropped (tests/README.md,
    // the command is this test). The floor is measured minus one, as for the campaign
    // prefixes below; no drop is allowed.
    assert_eq!(drops, 0, "objects dropped: {rows:?}");
    assert!(
        k >= SMALL_CAMPAIGN_MIN_MET,
        "only {k} of 20 runs met their expected outcome, at least {SMALL_CAMPAIGN_MIN_MET} expected: {rows:?}"
    );
}

/// The first runs of each object's shipped campaign (placement +-6 mm, size +-15 %, mass,
/// friction, tactile noise): the success rate must not fall below what the full campaign
/// measured for these rows (see `docs/campaigns/<name>/runs.csv`), nor the drops rise.
fn object_campaign_prefix(name: &str, runs: usize, floors: &Prefix) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(name);
    let file = root().join("campaigns").join(format!("{name}.toml"));
    let o = sdh2(&[
        "sweep",
        file.to_str().unwrap(),
        "--runs",
        &runs.to_string(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let rep = report(&out);
    assert_eq!(rep["ok"], runs as u64, "{rep}");
    let drops = rep["object_dropped"].as_u64().unwrap();
    assert!(
        drops <= floors.max_drops,
        "{name}: {drops} objects dropped: {rep}"
    );
    let met = rep["met"].as_u64().unwrap() as usize;
    assert!(
        met >= floors.min_met,
        "{name}: {met} of the first {runs} runs met their expected outcome, at least {} expected: {rep}",
        floors.min_met
    );
    // The worst run's Qc drop, from the rows (computed here, not by the report code).
    let rows = rows_without_wall(&out);
    let col = rows[0]
        .iter()
        .position(|c| c == "qc_drop_fraction")
        .unwrap();
    assert_eq!(rows.len(), runs + 1, "{rows:?}");
    let (worst_run, worst) = rows[1..]
        .iter()
        .map(|r| {
            r[col]
                .parse::<f64>()
                .unwrap_or_else(|e| panic!("{name}: qc_drop_fraction {:?}: {e}", r[col]))
        })
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |a, (i, d)| if d < a.1 { (i, d) } else { a },
        );
    assert!(
        worst >= floors.min_qc_drop,
        "{name}: run {worst_run} of the first {runs} drops Qc by {worst:.4} only, at least {} expected",
        floors.min_qc_drop
    );
}

#[test]
fn cylinder_campaign_prefix_meets_its_measured_rate() {
    object_campaign_prefix("cylinder", 12, &CYLINDER);
}

#[test]
fn ellipsoid_campaign_prefix_meets_its_measured_rate() {
    object_campaign_prefix("ellipsoid", 12, &ELLIPSOID);
}

#[test]
fn two_curvature_campaign_prefix_meets_its_measured_rate() {
    object_campaign_prefix("two_curvature", 12, &TWO_CURVATURE);
}
