//! The paper's figures as SVG: written for synthetic records, parsed back as SVG with each
//! series drawn from its points, and a typed error for a bad dir.

mod support;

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

    // Every file is well-formed SVG; each series is one curve through all 12 points, with a
    // marker per point, inside the figure.
    let qc = support::svg::read(&paths[0]);
    assert!(qc.texts.iter().any(|t| t == "cylinder: quality index"));
    assert!(qc.texts.iter().any(|t| t == "manipulation step"));
    let curve = qc.longest_curve("#000000");
    assert_eq!(curve.len(), 12, "qc.svg curve: {curve:?}");
    assert_eq!(qc.markers_of("#000000").len(), 12);
    assert!(curve.iter().all(|&p| qc.contains(p)), "{curve:?}");
    // Steps go right; Qc falls, so the curve goes down the page (SVG y grows downwards).
    assert!(
        curve.windows(2).all(|w| w[1].0 > w[0].0 && w[1].1 > w[0].1),
        "{curve:?}"
    );

    let joints_text = std::fs::read_to_string(&paths[1]).unwrap();
    let joints = support::svg::parse(&joints_text).unwrap_or_else(|e| panic!("joints.svg: {e}"));
    for name in ["theta2", "theta3", "theta5", "theta6"] {
        assert!(
            joints.texts.iter().any(|t| t == name),
            "legend lacks {name}"
        );
    }
    // One curve per joint, in the paper's colours (red, blue, black, green): theta2 and
    // theta5 fall with the step, theta3 and theta6 rise.
    for (color, falls) in [
        ("#FF0000", true),
        ("#0000FF", false),
        ("#000000", true),
        ("#009600", false),
    ] {
        let curve = joints.longest_curve(color);
        assert_eq!(curve.len(), 12, "joints.svg {color}: {curve:?}");
        assert_eq!(joints.markers_of(color).len(), 12, "joints.svg {color}");
        assert!(
            curve.windows(2).all(|w| (w[1].1 > w[0].1) == falls),
            "joints.svg {color}: {curve:?}"
        );
    }

    let distance = support::svg::read(&paths[2]);
    assert!(distance.texts.iter().any(|t| t == "sensed d"));
    assert!(distance.texts.iter().any(|t| t == "commanded d"));
    for color in ["#000000", "#FF0000"] {
        let curve = distance.longest_curve(color);
        assert_eq!(curve.len(), 12, "distance.svg {color}: {curve:?}");
        assert!(curve.iter().all(|&p| distance.contains(p)));
    }

    // Same input, same bytes.
    let again = write_figures(&records(12), &dir.path().join("again"), "cylinder").unwrap();
    assert_eq!(std::fs::read(&again[1]).unwrap(), joints_text.as_bytes());
}

#[test]
fn degenerate_input_still_draws() {
    // No records: three valid SVG files with axes and no data.
    let dir = tempfile::tempdir().unwrap();
    let empty = write_figures(&[], &dir.path().join("empty"), "empty").unwrap();
    for path in &empty {
        let fig = support::svg::read(path);
        assert!(
            fig.markers.is_empty(),
            "{}: {:?}",
            path.display(),
            fig.markers
        );
        assert!(
            fig.polylines.values().flatten().all(|c| c.len() <= 2),
            "{}: a curve with no records",
            path.display()
        );
    }
    // Non-finite values are left out of their own curve, and only of it.
    let mut bad = records(3);
    bad[1].qc = f64::NAN;
    bad[2].joints_deg[0] = f64::INFINITY;
    let paths = write_figures(&bad, &dir.path().join("bad"), "bad").unwrap();
    let qc = support::svg::read(&paths[0]);
    assert_eq!(qc.longest_curve("#000000").len(), 2, "the NaN Qc is drawn");
    assert_eq!(qc.markers_of("#000000").len(), 2);
    let joints = support::svg::read(&paths[1]);
    assert_eq!(
        joints.longest_curve("#FF0000").len(),
        2,
        "the infinite theta2 is drawn"
    );
    assert_eq!(joints.longest_curve("#0000FF").len(), 3);
    for path in &paths {
        let fig = support::svg::read(path);
        for p in fig.polylines.values().flatten().flatten() {
            assert!(
                fig.contains(*p),
                "{}: point {p:?} off the figure",
                path.display()
            );
        }
    }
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
