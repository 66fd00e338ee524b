//! The paper's figures as SVG: written for synthetic records, and a typed error for a bad dir.

use sdh2_testbed::controller::StepRecord;
use sdh2_testbed::plot::{DISTANCE_FILE, JOINTS_FILE, PlotError, QC_FILE, write_figures};

fn records(n: u32) -> Vec<StepRecord> {
    (0..n)
        .map(|k| {
            let t = f64::from(k);
            StepRecord {
                k,
                qc: 0.08 * (-0.2 * t).exp(),
                joints_deg: [40.0 - t, -35.0 + t, 38.0 - t, -30.0 + 0.5 * t],
                targets_deg: [0.0; 4],
                grasp_force_n: 3.0,
                pad_force_n: [3.0, 3.0],
                cgx_mm: [8.0, 8.0],
                contacts_mm: [[10.0, 110.0], [56.0, 110.0]],
                normals: [[1.0, 0.0], [-1.0, 0.0]],
                distance_mm: 46.0,
                commanded_distance_mm: 46.0,
                planned_distance_mm: 46.0,
                quality: Default::default(),
            }
        })
        .collect()
}

#[test]
fn figures_are_svg_with_every_series() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs/nested");
    let paths = write_figures(&records(12), &out, "cylinder").unwrap();
    assert_eq!(
        paths,
        vec![
            out.join(QC_FILE),
            out.join(JOINTS_FILE),
            out.join(DISTANCE_FILE)
        ]
    );

    let qc = std::fs::read_to_string(&paths[0]).unwrap();
    assert!(qc.starts_with("<svg") && qc.trim_end().ends_with("</svg>"));
    assert!(qc.contains("cylinder: quality index") && qc.contains("manipulation step"));
    assert!(qc.contains("<polyline"), "no curve in qc.svg");

    let joints = std::fs::read_to_string(&paths[1]).unwrap();
    assert!(joints.starts_with("<svg") && joints.trim_end().ends_with("</svg>"));
    for name in ["theta2", "theta3", "theta5", "theta6"] {
        assert!(joints.contains(name), "legend lacks {name}");
    }
    // One polyline per joint, in the paper's colours (red, blue, black, green).
    assert!(joints.matches("<polyline").count() >= 4);
    for color in ["#FF0000", "#0000FF", "#000000", "#009600"] {
        assert!(joints.contains(color), "joints.svg lacks colour {color}");
    }

    let distance = std::fs::read_to_string(&paths[2]).unwrap();
    assert!(distance.contains("sensed d") && distance.contains("commanded d"));
    assert!(distance.matches("<polyline").count() >= 2);

    // Same input, same bytes.
    let again = write_figures(&records(12), &dir.path().join("again"), "cylinder").unwrap();
    assert_eq!(std::fs::read(&again[1]).unwrap(), joints.as_bytes());
}

#[test]
fn degenerate_input_still_draws() {
    let dir = tempfile::tempdir().unwrap();
    write_figures(&[], dir.path(), "empty").unwrap();
    let mut bad = records(3);
    bad[1].qc = f64::NAN;
    bad[2].joints_deg[0] = f64::INFINITY;
    write_figures(&bad, dir.path(), "bad").unwrap();
}

#[test]
fn unwritable_dir_is_a_typed_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("not_a_dir");
    std::fs::write(&file, b"x").unwrap();
    let target = file.join("figs");
    match write_figures(&records(2), &target, "t") {
        Err(PlotError::CreateDir { path, .. }) => assert_eq!(path, target),
        other => panic!("expected a CreateDir error, got {other:?}"),
    }
    let err = write_figures(&records(2), &target, "t").unwrap_err();
    assert!(err.to_string().contains("not_a_dir"), "message: {err}");
}
