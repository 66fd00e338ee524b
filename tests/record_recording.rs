//! Recordings from synthetic data: saved, reproducible, valid for the rerun CLI; and the URDF
//! forward kinematics agrees with the paper's planar kinematics.

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, ChunkId, LogMsg};
use sdh2_testbed::backend::{GroundTruthContact, ObjectState};
use sdh2_testbed::controller::StepRecord;
use sdh2_testbed::hand::{Axis, Finger, JointVector, PadPart};
use sdh2_testbed::kinematics;
use sdh2_testbed::model::{HandModel, VENDOR_VISUALS};
use sdh2_testbed::record::{ObjectVisual, Recorder, RerunSink, SceneSetup, TickSample};
use sdh2_testbed::tactile::{
    CELLS_PER_FRAME, CELLS_X, ContactExtraction, Matrix, TactileFrame, extract_contact,
};
use std::path::{Path, PathBuf};
use std::process::Command;

fn urdf_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sdh2.urdf")
}

/// A frame with a blob on both fingertip pads, moving with `t`.
fn frame(t: u32) -> TactileFrame {
    let mut cells = [0u16; CELLS_PER_FRAME];
    for finger in Finger::BOTH {
        let layout = Matrix::of(finger, PadPart::Distal).layout();
        let row0 = 6 + (t as usize % 3);
        for (row, col, v) in [(0, 0, 900), (0, 1, 1500), (1, 0, 1200), (1, 1, 4095)] {
            cells[layout.offset + (row0 + row) * CELLS_X + 2 + col] = v;
        }
    }
    TactileFrame::from_cells(10 * t, &cells).unwrap()
}

fn joints(t: f64) -> JointVector {
    JointVector::from_deg([90.0, 20.0 - t, 30.0 + t, 0.0, 0.0, 20.0 - t, 30.0 + t])
}

/// Write a recording of a few ticks and steps to `path`.
fn record(path: &Path) {
    let sink = RerunSink::Save(path.to_path_buf());
    let mut rec = Recorder::open(Some(sink), "synthetic", 7).unwrap().unwrap();
    rec.log_setup(&SceneSetup {
        urdf_path: urdf_path(),
        object: Some(ObjectVisual::Cylinder {
            radius_mm: 30.0,
            length_mm: 80.0,
            axis: [0.0, 1.0, 0.0],
        }),
        friction_coefficient: 0.4,
        gravity_m_s2: [0.0, 0.0, -9.81],
    })
    .unwrap();
    let extraction = ContactExtraction::default();
    for t in 0..6u32 {
        let frame = frame(t / 2);
        let pads = Finger::BOTH.map(|f| {
            let layout = Matrix::of(f, PadPart::Distal).layout();
            extract_contact(&frame, &layout, &extraction)
        });
        let solver = [GroundTruthContact {
            matrix: Matrix::F1Distal,
            point_mm: [3.0, 0.0, 110.0],
            normal: [1.0, 0.0, 0.0],
            force_n: 2.5 + f64::from(t),
        }];
        let solver_contacts: &[GroundTruthContact] = if t % 2 == 0 { &solver } else { &[] };
        let q = joints(f64::from(t));
        rec.log_tick(&TickSample {
            sim_time_s: 0.01 * f64::from(t),
            joints: q,
            targets: joints(f64::from(t) + 0.5),
            frame: &frame,
            pads,
            object: Some(ObjectState {
                position_mm: [33.0, 0.0, 110.0 + f64::from(t)],
                orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
                velocity_mm_s: [0.0, 0.0, 100.0],
            }),
            solver_contacts,
        })
        .unwrap();
        if t % 2 == 0 {
            let k = t / 2;
            let deg = q.planar().to_deg();
            rec.log_step(&StepRecord {
                k,
                qc: 0.08 / f64::from(k + 1),
                joints_deg: deg,
                targets_deg: deg,
                grasp_force_n: 3.0,
                pad_force_n: [pads[0].force_n, pads[1].force_n],
                cgx_mm: [pads[0].cgx_mm, pads[1].cgx_mm],
                contacts_mm: [[10.0, 110.0], [56.0, 110.0]],
                normals: [[1.0, 0.0], [-1.0, 0.0]],
                distance_mm: 46.0,
                commanded_distance_mm: 46.0,
                planned_distance_mm: 46.0,
                quality: Default::default(),
            })
            .unwrap();
        }
    }
    rec.finish().unwrap();
}

/// The recording store's chunks with rerun's clock-based ids zeroed, printed as tables, plus
/// the store info messages; blueprint data is left out (its ids are random by design).
fn deterministic_content(path: &Path) -> Vec<String> {
    let file = std::fs::File::open(path).unwrap();
    let mut out = Vec::new();
    for msg in DecoderApp::decode_lazy(std::io::BufReader::new(file)) {
        match msg.unwrap() {
            LogMsg::SetStoreInfo(info) if info.info.store_id.is_recording() => {
                out.push(format!("{:?}", info.info.store_id));
            }
            LogMsg::ArrowMsg(store, arrow) if store.is_recording() => {
                let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
                out.push(chunk.zeroed().with_id(ChunkId::ZERO).to_string());
            }
            _ => {}
        }
    }
    out
}

/// The `rerun` executable on PATH, if any.
fn rerun_cli() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join("rerun"))
        .find(|p| p.is_file())
}

#[test]
fn recording_is_saved_reproducible_and_valid() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.rrd"), dir.path().join("b.rrd"));
    record(&a);
    record(&b);
    let len = std::fs::metadata(&a).unwrap().len();
    assert!(len > 1000, "recording is only {len} bytes");

    // Not byte-identical by design of rerun 0.36: every row and chunk id is a TUID made of the
    // wall clock and a per-process random counter, the blueprint's container and view ids are
    // random UUIDs, and the batcher emits the chunks of different entities in hash-map order.
    // Everything else is compared: the same chunks with the same rows and values.
    let (mut ca, mut cb) = (deterministic_content(&a), deterministic_content(&b));
    assert!(ca.len() > 10, "only {} messages decoded", ca.len());
    ca.sort();
    cb.sort();
    assert_eq!(
        ca.len(),
        cb.len(),
        "the recordings have different chunk counts"
    );
    if let Some((x, y)) = ca.iter().zip(&cb).find(|(x, y)| x != y) {
        panic!("two recordings of the same input differ:\n{x}\nvs\n{y}");
    }
    let all = ca.join("\n");
    for entity in [
        "/world/hand/f1_distal_link",
        "/world/object",
        "/world/contacts/friction_cones",
        "/world/contacts/solver",
        "/tactile/f1_tip",
        "/tactile/f2_tip",
        "/step/qc",
        "/step/joints_deg/theta6",
        "/physics/pad_force_n/f1",
    ] {
        assert!(all.contains(entity), "recording lacks {entity}");
    }

    match rerun_cli() {
        Some(cli) => {
            for file in [&a, &b] {
                let out = Command::new(&cli)
                    .args(["rrd", "verify"])
                    .arg(file)
                    .output()
                    .unwrap();
                assert!(
                    out.status.success(),
                    "rerun rrd verify failed: {}",
                    String::from_utf8_lossy(&out.stderr)
                );
            }
            let out = Command::new(&cli)
                .args(["rrd", "compare", "--unordered"])
                .args([&a, &b])
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "rerun rrd compare failed: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        None if std::env::var_os("CI").is_some() => panic!(
            "the rerun CLI is required in CI to verify recordings \
             (pip install rerun-sdk==0.36.3)"
        ),
        None => eprintln!(
            "note: rerun CLI not on PATH, skipping `rerun rrd verify` \
             (pip install rerun-sdk==0.36.3 to run it)"
        ),
    }
}

#[test]
fn no_flag_records_nothing() {
    assert!(Recorder::open(None, "x", 0).unwrap().is_none());
}

#[test]
fn urdf_kinematics_matches_the_planar_model() {
    let model = HandModel::load(&urdf_path()).unwrap();
    let mut poses_checked = 0;
    for (prox_deg, dist_deg) in [(0.0, 0.0), (25.0, 40.0), (-30.0, 70.0), (60.0, -20.0)] {
        for finger in Finger::BOTH {
            let mut q = JointVector::ZERO;
            q.set(Axis::Base, 90f64.to_radians());
            let (p_axis, d_axis) = finger.axes();
            let (prox, dist) = (f64::to_radians(prox_deg), f64::to_radians(dist_deg));
            q.set(p_axis, prox);
            q.set(d_axis, dist);
            let poses = model.world_from_links_mm(&q);
            let link = format!("{}_distal_link", finger.name());
            let pose = poses[model.link(&link).unwrap()];
            let origin_mm = pose.translation.vector;
            let c = kinematics::fk(finger, prox, dist, 10.0).unwrap();
            let expected = [c.distal_joint.x, 0.0, c.distal_joint.y];
            for (got, want) in origin_mm.iter().zip(expected) {
                assert!(
                    (got - want).abs() < 0.5,
                    "{link} at {prox_deg}/{dist_deg} deg: URDF {origin_mm:?} vs fk {expected:?}"
                );
            }
            // The distal link's z axis is the paper's x3 direction (sin a, cos a), mirrored
            // for f2.
            let a = prox + dist;
            let sign = if finger == Finger::F1 { 1.0 } else { -1.0 };
            let z = pose.rotation * nalgebra::Vector3::z();
            assert!((z - nalgebra::Vector3::new(sign * a.sin(), 0.0, a.cos())).norm() < 1e-9);
            poses_checked += 1;
        }
    }
    assert_eq!(poses_checked, 8);
    // The palm-to-world transform puts f1's proximal axis at the world origin (the paper's
    // frame), whatever the proximal angle.
    for prox_deg in [-40.0, 0.0, 55.0] {
        let mut q = JointVector::ZERO;
        q.set(Axis::Base, 90f64.to_radians());
        q.set(Axis::F1Proximal, f64::to_radians(prox_deg));
        let poses = model.world_from_links_mm(&q);
        let origin_mm = poses[model.link("f1_proximal_link").unwrap()]
            .translation
            .vector;
        assert!(
            origin_mm.norm() < 1e-6,
            "f1's proximal axis at {origin_mm:?} mm for {prox_deg} deg"
        );
    }
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, b"x").unwrap();
    let sink = RerunSink::Save(blocker.join("run.rrd"));
    let opened = Recorder::open(Some(sink), "bad", 1);
    // The file sink may report the bad path when it is opened or when it is flushed.
    if let Ok(Some(rec)) = opened {
        assert!(
            rec.finish().is_err(),
            "saving under a regular file succeeded"
        );
    } else {
        let err = opened.err().unwrap().to_string();
        assert!(err.contains("run.rrd"), "message: {err}");
    }

    let sink = RerunSink::Save(dir.path().join("ok.rrd"));
    let mut rec = Recorder::open(Some(sink), "bad", 1).unwrap().unwrap();
    let mut setup = SceneSetup {
        urdf_path: dir.path().join("missing.urdf"),
        object: None,
        friction_coefficient: f64::NAN,
        gravity_m_s2: [f64::NAN; 3],
    };
    let err = rec.log_setup(&setup).unwrap_err().to_string();
    assert!(err.contains("missing.urdf"), "message: {err}");
    setup.urdf_path = urdf_path();
    setup.object = Some(ObjectVisual::Mesh {
        vertices_mm: vec![[0.0; 3]; 3],
        triangles: vec![[0, 1, 3]],
    });
    let err = rec.log_setup(&setup).unwrap_err().to_string();
    assert!(err.contains("vertex 3"), "message: {err}");
    setup.object = Some(ObjectVisual::ConvexHull {
        points_mm: vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
    });
    let err = rec.log_setup(&setup).unwrap_err().to_string();
    assert!(err.contains("degenerate"), "message: {err}");
    let cube: Vec<[f64; 3]> = (0..8)
        .map(|i| [i & 1, (i >> 1) & 1, (i >> 2) & 1].map(|b| 20.0 * f64::from(b)))
        .collect();
    setup.object = Some(ObjectVisual::ConvexHull { points_mm: cube });
    rec.log_setup(&setup).unwrap();

    // Non-finite samples are skipped, not drawn and not fatal: a tick with a NaN joint, an
    // infinite time and a NaN object, then a finite one. Only the finite values reach the
    // file.
    let frame = frame(0);
    let good = joints(0.0);
    let mut q = good;
    q.set(Axis::F1Distal, f64::NAN);
    let object = ObjectState {
        position_mm: [f64::NAN; 3],
        orientation_xyzw: [0.0; 4],
        velocity_mm_s: [f64::INFINITY; 3],
    };
    rec.log_tick(&TickSample {
        sim_time_s: f64::INFINITY,
        joints: q,
        targets: q,
        frame: &frame,
        pads: Default::default(),
        object: Some(object),
        solver_contacts: &[],
    })
    .unwrap();
    rec.log_tick(&TickSample {
        sim_time_s: 0.0,
        joints: good,
        targets: good,
        frame: &frame,
        pads: Default::default(),
        object: Some(ObjectState {
            position_mm: [0.0, 0.0, 50.0],
            orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
            velocity_mm_s: [0.0; 3],
        }),
        solver_contacts: &[],
    })
    .unwrap();
    rec.finish().unwrap();
    let saved = dir.path().join("ok.rrd");
    let rows = |entity: &str| rows_of(&saved, entity);
    assert_eq!(
        rows("/physics/joints_deg/f1_distal/actual"),
        1,
        "NaN joint drawn"
    );
    assert_eq!(rows("/physics/joints_deg/f1_proximal/actual"), 2);
    assert_eq!(
        rows("/world/hand/f1_distal_link"),
        1,
        "hand drawn with a NaN joint"
    );
    assert_eq!(rows("/world/object"), 1, "NaN object pose drawn");
    assert_eq!(
        rows("/physics/object/speed_mm_s"),
        1,
        "infinite speed drawn"
    );
}

/// Temporal (non-static) rows logged on one entity of a saved recording.
fn rows_of(path: &Path, entity: &str) -> usize {
    let file = std::fs::File::open(path).unwrap();
    DecoderApp::decode_lazy(std::io::BufReader::new(file))
        .filter_map(|msg| match msg.unwrap() {
            LogMsg::ArrowMsg(store, arrow) if store.is_recording() => {
                Some(Chunk::from_arrow_msg(&arrow).unwrap())
            }
            _ => None,
        })
        .filter(|c| !c.is_static() && c.entity_path().to_string() == entity)
        .map(|c| c.num_rows())
        .sum()
}

#[test]
fn ticks_are_thinned_to_the_interval() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("thin.rrd");
    let sink = RerunSink::Save(path.clone());
    let mut rec = Recorder::open(Some(sink), "thin", 3).unwrap().unwrap();
    let frame = frame(0);
    for t in 0..30u32 {
        rec.log_tick(&TickSample {
            sim_time_s: 0.001 * f64::from(t),
            joints: joints(0.0),
            targets: joints(0.0),
            frame: &frame,
            pads: Default::default(),
            object: None,
            solver_contacts: &[],
        })
        .unwrap();
    }
    rec.finish().unwrap();
    // The default interval is 10 ms: ticks at 0, 10 and 20 ms.
    assert_eq!(rows_of(&path, "/physics/solver_force_n"), 3);
}

/// Vertices of the static `Mesh3D` on each entity of a saved recording.
fn mesh_vertices(path: &Path) -> std::collections::BTreeMap<String, usize> {
    let positions = rerun::Mesh3D::descriptor_vertex_positions().component;
    let file = std::fs::File::open(path).unwrap();
    let mut out = std::collections::BTreeMap::new();
    for msg in DecoderApp::decode_lazy(std::io::BufReader::new(file)) {
        if let LogMsg::ArrowMsg(store, arrow) = msg.unwrap() {
            let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
            if !store.is_recording() || !chunk.is_static() {
                continue;
            }
            if let Some(values) = chunk.raw_component_array(positions) {
                *out.entry(chunk.entity_path().to_string()).or_insert(0) += values.len();
            }
        }
    }
    out
}

/// Every link with a visual carries the vendor's mesh, with as many vertices as its STL file
/// has triangle corners (the count read from the file's own header).
#[test]
fn every_link_with_a_visual_is_drawn_with_the_vendor_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("meshes.rrd");
    record(&path);
    let vertices = mesh_vertices(&path);
    let model = HandModel::load(&urdf_path()).unwrap();
    let mut links = 0;
    for link in model.links.iter().filter(|l| !l.visuals.is_empty()) {
        let v = VENDOR_VISUALS
            .iter()
            .find(|v| v.link == link.name)
            .unwrap_or_else(|| panic!("no vendor mesh for {}", link.name));
        let file = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets")
            .join(v.file);
        let bytes = std::fs::read(&file).unwrap();
        let triangles = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
        assert_eq!(
            bytes.len(),
            84 + 50 * triangles,
            "{} is a binary STL",
            v.file
        );
        let entity = format!("/world/hand/{}/mesh", link.name);
        assert_eq!(vertices.get(&entity), Some(&(3 * triangles)), "{entity}");
        links += 1;
    }
    assert_eq!(links, 10);
    // The URDF's own visuals stay in the recording, beside the meshes.
    assert!(vertices.contains_key("/world/hand/f1_distal_link/primitives/visual_0"));
}
