//! The simulated SDH2 against the requirements of issue 3: model vs kinematics, tactile
//! readings vs known contacts and solver forces, holding and releasing objects, determinism.
//!
//! Run with `cargo test --release --test sim_hand`.

use sdh2_testbed::backend::{GroundTruth, HandBackend};
use sdh2_testbed::hand::{Finger, JointLimits, JointVector};
use sdh2_testbed::kinematics::{CGX_MAX_MM, Vec2, fk};
use sdh2_testbed::model::{HandModel, axis_joint_name};
use sdh2_testbed::sim::{ObjectShape, SimConfig, SimHand};
use sdh2_testbed::tactile::{ContactExtraction, Matrix, TEXEL_MM, extract_contact};

fn ok<T, E: std::fmt::Display>(r: Result<T, E>) -> T {
    r.unwrap_or_else(|e| panic!("{e}"))
}

fn extraction(c: &SimConfig) -> ContactExtraction {
    ContactExtraction {
        threshold: c.tactile.threshold_counts,
        newtons_per_count: c.tactile.newtons_per_count,
        min_cells: 1,
    }
}

#[test]
fn urdf_parses_with_seven_actuated_axes_and_the_reference_limits() {
    // Valid for a standard URDF reader, straight from the file.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/sdh2.urdf");
    let robot = ok(urdf_rs::read_file(path));
    assert_eq!(robot.joints.len(), 9); // 7 axes + the base mimic + the thumb's fixed base
    let model = ok(HandModel::sdh2());
    assert_eq!(model.actuated_joints(), 7);
    let limits = JointLimits::sdh2();
    for a in sdh2_testbed::hand::Axis::ALL {
        let j = &model.joints[model.axis_joints[a.index()]];
        assert_eq!(j.name, axis_joint_name(a));
        assert!(
            (j.limits_rad[0] - limits.lower.get(a)).abs() < 1e-12,
            "{}",
            j.name
        );
        assert!(
            (j.limits_rad[1] - limits.upper.get(a)).abs() < 1e-12,
            "{}",
            j.name
        );
    }
    let f2_base = model.joints.iter().find(|j| j.name == "f2_base_joint");
    let mimic = f2_base
        .and_then(|j| j.mimic)
        .unwrap_or_else(|| panic!("f2_base_joint must be a mimic"));
    assert_eq!(model.joints[mimic.leader].name, "base_joint");
    assert_eq!((mimic.multiplier, mimic.offset_rad), (1.0, 0.0));
    let pads: Vec<_> = model.links.iter().filter_map(|l| l.matrix).collect();
    assert_eq!(pads.len(), 6);
}

/// Config with no object near the fingers and no gravity.
fn free_fingers(joints_deg: [f64; 7]) -> SimConfig {
    let mut c = SimConfig {
        gravity_m_s2: [0.0; 3],
        initial_joints_deg: joints_deg,
        ..SimConfig::default()
    };
    c.object.position_mm = [33.0, 0.0, 600.0];
    c
}

#[test]
fn physics_model_pad_points_match_the_paper_kinematics() {
    for q in [
        [10.0, -10.0, 25.0, -35.0],
        [-20.0, 20.0, 0.0, 0.0],
        [40.0, 30.0, -15.0, 60.0],
    ] {
        let c = free_fingers([90.0, q[0], q[1], -90.0, 0.0, q[2], q[3]]);
        let mut hand = ok(SimHand::new(&c));
        hand.command_targets(&JointVector::from_deg(c.initial_joints_deg))
            .ok();
        ok(hand.advance(0.2));
        let joints = ok(hand.read_joints()).planar();
        for finger in Finger::BOTH {
            let (prox, dist) = joints.finger(finger);
            for cgx in [0.0, 8.0, 16.0, 30.0, 44.0] {
                let want = ok(fk(finger, prox, dist, cgx)).point;
                let m = Matrix::of(finger, sdh2_testbed::hand::PadPart::Distal);
                let got = hand
                    .pad_point_world_mm(m, cgx, 0.0)
                    .unwrap_or_else(|| panic!("pad point"));
                let err = (Vec2::new(got[0], got[2]) - want).norm().hypot(got[1]);
                assert!(
                    err < 0.05,
                    "{finger} q={q:?} cgx={cgx}: physics {got:?} vs fk {want:?}"
                );
            }
        }
    }
}

/// Closest fingertip arc length to `p` along the paper's surface, by dense search (an
/// independent golden for the pad coordinate code).
fn closest_cgx(finger: Finger, prox: f64, dist: f64, p: Vec2) -> f64 {
    (0..=5082)
        .map(|i| f64::from(i) * 0.01)
        .filter(|cgx| *cgx <= CGX_MAX_MM)
        .map(|cgx| {
            (
                cgx,
                fk(finger, prox, dist, cgx).map_or(f64::INFINITY, |c| (c.point - p).norm()),
            )
        })
        .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
        .0
}

/// f1 presses a fixed 5 mm ball that touches its fingertip at `cgx` for joints (prox, dist).
/// `press_deg` past the touch: with the stiff servos a few tenths of a degree squeeze the pad
/// by about a millimetre.
fn press_fixture(
    prox_deg: f64,
    dist_deg: f64,
    cgx: f64,
    press_deg: f64,
) -> (f64, f64, f64, f64, usize) {
    let (prox, dist) = (prox_deg.to_radians(), dist_deg.to_radians());
    let touch = ok(fk(Finger::F1, prox, dist, cgx));
    let r = 5.0;
    let centre = touch.point + touch.normal * r;
    let mut c = free_fingers([90.0, prox_deg, dist_deg, -90.0, 0.0, -30.0, 0.0]);
    c.object.shape = ObjectShape::Sphere { radius_mm: r };
    c.object.position_mm = [centre.x, 0.0, centre.y];
    c.physics.object_release_force_n = 100.0; // stays a fixture
    c.tactile.noise_std_counts = 0.0;
    c.tactile.frame_rate_hz = 500.0;
    let mut hand = ok(SimHand::new(&c));
    ok(hand.command_targets(&JointVector::from_deg([
        90.0,
        prox_deg + press_deg,
        dist_deg,
        -90.0,
        0.0,
        -30.0,
        0.0,
    ])));
    ok(hand.advance(0.5));
    let q = ok(hand.read_joints()).planar();
    let (p1, d1) = q.finger(Finger::F1);
    let truth = closest_cgx(Finger::F1, p1, d1, centre);
    let frame = ok(hand.read_tactile());
    let read = extract_contact(&frame, &Matrix::F1Distal.layout(), &extraction(&c));
    let solver_n: f64 = hand
        .solver_contacts()
        .iter()
        .filter(|s| s.matrix == Matrix::F1Distal)
        .map(|s| s.force_n)
        .sum();
    eprintln!(
        "fixture at cgx {cgx}: contact {truth:.3} mm, read {:.3} mm; force read {:.3} N, solver {solver_n:.3} N, {} cells",
        read.cgx_mm, read.force_n, read.cells
    );
    (truth, read.cgx_mm, read.force_n, solver_n, read.cells)
}

#[test]
fn barycenter_within_one_texel_on_the_flat_part() {
    let (truth, cgx, force, solver, cells) = press_fixture(10.0, -10.0, 8.0, 1.5);
    // Pressing into a fixed ball rolls the contact a little along the pad.
    assert!(
        (truth - 8.0).abs() < 1.5,
        "the fixture touches at cgx {truth}"
    );
    // The cells integrate the layer's pressure: a patch a few cells long reads its centre to
    // a fraction of a cell (one sample a cell, a 1.5 deg press: measured 0.23 mm flat, 0.02 mm on the arc).
    assert!(
        (cgx - truth).abs() < TEXEL_MM / 6.0,
        "read {cgx} mm, contact at {truth} mm"
    );
    assert!(solver > 0.5, "solver force {solver} N");
    assert!(
        (force - solver).abs() < 0.1 * solver,
        "tactile {force} N vs solver {solver} N"
    );
    assert!(cells >= 4, "a contact lights several texels, got {cells}");
}

#[test]
fn barycenter_within_one_texel_on_the_arc_part() {
    let (truth, cgx, force, solver, cells) = press_fixture(10.0, 15.0, 30.0, 1.5);
    // Pressing into a fixed ball rolls the contact a little along the arc.
    assert!(
        (truth - 30.0).abs() < 2.0,
        "the fixture touches at cgx {truth}"
    );
    // The cells integrate the layer's pressure: a patch a few cells long reads its centre to
    // a fraction of a cell (one sample a cell, a 1.5 deg press: measured 0.23 mm flat, 0.02 mm on the arc).
    assert!(
        (cgx - truth).abs() < TEXEL_MM / 6.0,
        "read {cgx} mm, contact at {truth} mm"
    );
    assert!(solver > 0.5, "solver force {solver} N");
    assert!(
        (force - solver).abs() < 0.1 * solver,
        "tactile {force} N vs solver {solver} N"
    );
    assert!(cells >= 4, "a contact lights several texels, got {cells}");
}

fn object_config(shape: ObjectShape) -> SimConfig {
    let mut c = SimConfig::default();
    c.object.shape = shape;
    c
}

const CLOSE_DEG: [f64; 7] = [90.0, 6.0, -6.0, -90.0, 0.0, 6.0, -6.0];
const OPEN_DEG: [f64; 7] = [90.0, -20.0, 20.0, -90.0, 0.0, -20.0, 20.0];

fn dist_mm(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Close both opposed fingers from `OPEN_DEG` toward `CLOSE_DEG` in 0.1 deg steps (every
/// 20 ms), each until its pads press the object with `force_n` (solver force), as the
/// controller's grasp phase does; then hold 0.5 s. With stiff servos the squeeze, not the
/// target, sets the force.
fn grasp(hand: &mut SimHand, force_n: f64) {
    let mut q = JointVector::from_deg(OPEN_DEG).to_deg();
    for _ in 0..2000 {
        let f = hand.finger_forces_n();
        if f.iter().all(|&x| x >= force_n) {
            break;
        }
        for (i, axes) in [(0, [1, 2]), (1, [5, 6])] {
            if f[i] < force_n && q[axes[0]] < CLOSE_DEG[axes[0]] {
                q[axes[0]] += 0.1;
                q[axes[1]] -= 0.1;
            }
        }
        ok(hand.command_targets(&JointVector::from_deg(q)));
        ok(hand.advance(0.02));
    }
    ok(hand.advance(0.5));
}

// Largest slip of the object over a 5 s hold, per object. Rule (tests/README.md): twice the
// worst of ten placements plus 0.01 mm, rounded up. Measured 2026-12-18 on the compliant pads
// with `cargo test --release --test sim_hand -- --ignored --nocapture measure_`: worst slip
// 0.0000 mm for all three (the pads' stick anchors hold; on the sprung pads it was 0.0002,
// 0.0336 and 0.0002 mm).
/// Cylinder: measured worst 0.0000 mm.
const CYLINDER_SLIP_BOUND_MM: f64 = 0.01;
/// Ellipsoid: measured worst 0.0000 mm.
const ELLIPSOID_SLIP_BOUND_MM: f64 = 0.01;
/// Two-curvature body: measured worst 0.0000 mm.
const TWO_CURVATURE_SLIP_BOUND_MM: f64 = 0.01;
/// Smallest fall of the object after the fingers open, mm: 80 % of the least measured over the
/// same placements (121.7 mm, the ellipsoid; 125.8 mm the cylinder and the two-curvature body,
/// re-measured 2026-12-18), rounded down. A grasp that still holds after opening falls by
/// nothing.
const MIN_DROP_AFTER_OPENING_MM: f64 = 97.0;
/// Smallest force f1's fingertip pad feels at the end of the hold, N: 80 % of the least
/// measured over the same placements (1.723 N, the ellipsoid; 1.808 N the cylinder and the
/// two-curvature body), rounded down to 0.05 N. The slip bound alone does not see a softer
/// pad: at a tenth of the pad stiffness the ellipsoid is still held without slip (0.0000 mm),
/// and its pad feels 0.762 N.
const MIN_HELD_PAD_FORCE_N: f64 = 1.35;

/// Close, hold 5 s against gravity, open. Returns (slip during the hold, drop after opening,
/// f1's fingertip force at the end of the hold).
fn hold_and_release(c: &SimConfig) -> (f64, f64, f64) {
    let mut hand = ok(SimHand::new(c));
    grasp(&mut hand, 2.0);
    ok(hand.advance(1.0));
    assert!(
        hand.object_released(),
        "the fingers never pressed the object hard enough"
    );
    let start = hand.object_pose().position_mm;
    let mut slip: f64 = 0.0;
    let mut trace = Vec::new();
    for i in 0..50 {
        ok(hand.advance(0.1));
        slip = slip.max(dist_mm(hand.object_pose().position_mm, start));
        if i % 10 == 9 {
            trace.push(format!("{slip:.2}"));
        }
    }
    eprintln!("hold: slip after 1..5 s: {trace:?} mm");
    let f = extract_contact(
        &ok(hand.read_tactile()),
        &Matrix::F1Distal.layout(),
        &extraction(c),
    );
    assert!(
        f.in_contact && f.force_n > 0.5,
        "f1's fingertip must feel the object: {f:?}"
    );
    let before = hand.object_pose().position_mm;
    ok(hand.command_targets(&JointVector::from_deg(OPEN_DEG)));
    ok(hand.advance(1.0));
    let after = hand.object_pose().position_mm;
    eprintln!(
        "hold: slip {slip:.4} mm over 5 s, drop after opening {:.1} mm",
        before[2] - after[2]
    );
    (slip, before[2] - after[2], f.force_n)
}

fn cylinder() -> ObjectShape {
    ObjectShape::Cylinder {
        radius_mm: 15.0,
        length_mm: 60.0,
    }
}

fn ellipsoid() -> ObjectShape {
    ObjectShape::Ellipsoid {
        semi_axes_mm: [15.0, 25.0, 20.0],
    }
}

fn two_curvature() -> ObjectShape {
    ObjectShape::TwoCurvature {
        radius_a_mm: 15.0,
        radius_b_mm: 8.0,
        center_distance_mm: 20.0,
        length_mm: 40.0,
        facet_deg: 3.0,
    }
}

#[test]
fn holds_a_cylinder_and_lets_go() {
    let (slip, drop, force) = hold_and_release(&object_config(cylinder()));
    assert!(slip < CYLINDER_SLIP_BOUND_MM, "slip {slip} mm");
    assert!(drop > MIN_DROP_AFTER_OPENING_MM, "dropped only {drop} mm");
    assert!(
        force >= MIN_HELD_PAD_FORCE_N,
        "f1's pad feels {force:.3} N at the end of the hold, at least {MIN_HELD_PAD_FORCE_N} N expected"
    );
}

#[test]
fn holds_an_ellipsoid_and_lets_go() {
    let (slip, drop, force) = hold_and_release(&object_config(ellipsoid()));
    assert!(slip < ELLIPSOID_SLIP_BOUND_MM, "slip {slip} mm");
    assert!(drop > MIN_DROP_AFTER_OPENING_MM, "dropped only {drop} mm");
    assert!(
        force >= MIN_HELD_PAD_FORCE_N,
        "f1's pad feels {force:.3} N at the end of the hold, at least {MIN_HELD_PAD_FORCE_N} N expected"
    );
}

#[test]
fn holds_the_two_curvature_body_and_lets_go() {
    let (slip, drop, force) = hold_and_release(&object_config(two_curvature()));
    assert!(slip < TWO_CURVATURE_SLIP_BOUND_MM, "slip {slip} mm");
    assert!(drop > MIN_DROP_AFTER_OPENING_MM, "dropped only {drop} mm");
    assert!(
        force >= MIN_HELD_PAD_FORCE_N,
        "f1's pad feels {force:.3} N at the end of the hold, at least {MIN_HELD_PAD_FORCE_N} N expected"
    );
}

/// The physics is deterministic (the seed only draws tactile noise, which this open-loop
/// grasp does not read), so the ten samples behind the slip bounds are ten placements: the
/// shipped one and nine offsets of the object along x0 (between the fingers) and z0 (along
/// them), -2..2 mm and -4..4 mm.
fn placements() -> [[f64; 2]; 10] {
    [
        [0.0, 0.0],
        [-2.0, 0.0],
        [2.0, 0.0],
        [0.0, -4.0],
        [0.0, 4.0],
        [-1.0, -2.0],
        [1.0, 2.0],
        [-2.0, 4.0],
        [2.0, -4.0],
        [1.0, -2.0],
    ]
}

/// Prints the worst slip and the smallest drop over the ten placements, per object: the
/// measurements behind the slip bounds (tests/README.md). Re-run after a physics change:
/// `cargo test --release --test sim_hand -- --ignored --nocapture measure_`.
#[test]
#[ignore = "measurement for tests/README.md: 30 holds"]
fn measure_the_hold_slip_over_ten_placements() {
    for (name, shape) in [
        ("cylinder", cylinder()),
        ("ellipsoid", ellipsoid()),
        ("two_curvature", two_curvature()),
    ] {
        let (mut worst_slip, mut least_drop, mut least_force) =
            (0.0f64, f64::INFINITY, f64::INFINITY);
        for [dx, dz] in placements() {
            let mut c = object_config(shape.clone());
            c.object.position_mm[0] += dx;
            c.object.position_mm[2] += dz;
            let (slip, drop, force) = hold_and_release(&c);
            worst_slip = worst_slip.max(slip);
            least_drop = least_drop.min(drop);
            least_force = least_force.min(force);
        }
        println!(
            "bounds: {name}: slip worst {worst_slip:.4} mm, drop after opening least {least_drop:.1} mm, f1 pad force least {least_force:.3} N over 10 placements"
        );
    }
}

#[test]
fn sensed_grasp_contact_through_fk_lies_on_the_object() {
    let c = SimConfig::default();
    let mut hand = ok(SimHand::new(&c));
    grasp(&mut hand, 2.0);
    let q = ok(hand.read_joints()).planar();
    let frame = ok(hand.read_tactile());
    for finger in Finger::BOTH {
        let m = Matrix::of(finger, sdh2_testbed::hand::PadPart::Distal);
        let read = extract_contact(&frame, &m.layout(), &extraction(&c));
        assert!(read.in_contact, "{finger}");
        let (prox, dist) = q.finger(finger);
        let predicted = ok(fk(finger, prox, dist, read.cgx_mm)).point;
        let (mut w, mut p) = (0.0, [0.0; 3]);
        for s in hand.solver_contacts().iter().filter(|s| s.matrix == m) {
            w += s.force_n;
            (0..3).for_each(|k| p[k] += s.force_n * s.point_mm[k]);
        }
        let p = p.map(|v| v / w);
        let err = (Vec2::new(p[0], p[2]) - predicted).norm();
        // The sensed contact mapped through FK (onto the pad's rest surface) lies on the exact
        // cylinder (radius 15 mm), up to how far the object indents the layer there.
        let sink = hand.pad_compression_mm()[m.index()];
        let o = hand.object_pose();
        let [qx, qy, qz, qw] = o.orientation_xyzw;
        let rot =
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(qw, qx, qy, qz));
        let axis = rot * nalgebra::Vector3::y();
        let rel = nalgebra::Vector3::new(predicted.x, p[1], predicted.y)
            - nalgebra::Vector3::from(o.position_mm);
        let off_surface = ((rel - axis * rel.dot(&axis)).norm() - 15.0).abs();
        eprintln!(
            "{finger}: sensed cgx {:.3} mm; fk point {off_surface:.3} mm off the cylinder, {err:.3} mm from the solver contact",
            read.cgx_mm
        );
        assert!(
            off_surface < sink + 0.3,
            "{finger}: fk of the sensed contact is {off_surface} mm off the object, indentation {sink} mm"
        );
        // The solver's line-contact end points carry an arbitrary force split, so their
        // barycenter wanders by a few tenths of a millimetre.
        assert!(
            err < 1.0,
            "{finger}: solver contact {p:?} vs fk {predicted:?} ({err} mm)"
        );
    }
}

#[test]
fn two_runs_are_bit_identical() {
    let run = || {
        let mut hand = ok(SimHand::new(&SimConfig::default()));
        ok(hand.command_targets(&JointVector::from_deg(CLOSE_DEG)));
        let mut trace = Vec::new();
        for _ in 0..20 {
            ok(hand.advance(0.05));
            let o = hand.object_pose();
            trace.push((
                o.position_mm.map(f64::to_bits),
                ok(hand.read_joints()).0.map(f64::to_bits),
                ok(hand.read_tactile()),
            ));
        }
        trace
    };
    let (a, b) = (run(), run());
    assert!(
        a.iter().any(|t| t.2.cells.iter().any(|&v| v > 0)),
        "the run must touch the object"
    );
    assert!(a == b, "two runs of the same setup differ");
}

#[test]
fn servo_references_respect_the_velocity_and_acceleration_limits() {
    let c = free_fingers(OPEN_DEG);
    let mut hand = ok(SimHand::new(&c));
    ok(hand.command_targets(&JointVector::from_deg([
        45.0, 60.0, -60.0, 0.0, 30.0, 60.0, -60.0,
    ])));
    let before = hand.servo_targets().to_deg();
    let t = 0.1;
    ok(hand.advance(t));
    let after = hand.servo_targets().to_deg();
    // The fact sheet's limits (SDHLibrary defaults): deg/s and deg/s^2 per axis.
    let v = [80.0, 100.0, 100.0, 100.0, 100.0, 100.0, 100.0];
    let a = [5000.0, 400.0, 1500.0, 400.0, 1500.0, 400.0, 1500.0];
    for i in 0..7 {
        // Farthest a rest-to-rest profile gets in t: accelerate at a, cruise at v.
        let reach = if t <= v[i] / a[i] {
            0.5 * a[i] * t * t
        } else {
            v[i] * t - v[i] * v[i] / (2.0 * a[i])
        };
        let moved = (after[i] - before[i]).abs();
        // The discrete profile may run one 2 ms step at full speed ahead of the ideal one.
        let reach = reach + v[i] * c.physics.dt_s;
        assert!(
            moved <= reach + 1e-9,
            "axis {i} moved {moved} deg in {t} s, the limits allow {reach}"
        );
        assert!(
            moved > 0.9 * reach,
            "axis {i} should be moving at its limits, moved {moved} of {reach} deg"
        );
    }
}

#[test]
fn the_base_coupling_mirrors_both_fingers() {
    let c = free_fingers([60.0, 10.0, 0.0, -90.0, 0.0, 10.0, 0.0]);
    let mut hand = ok(SimHand::new(&c));
    ok(hand.command_targets(&JointVector::from_deg(c.initial_joints_deg)));
    ok(hand.advance(0.5));
    let poses = hand.link_poses();
    let tip = |name: &str| {
        poses
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.translation_mm)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let (f1, f2) = (tip("f1_distal_link"), tip("f2_distal_link"));
    // Mirror image about x = 33 in the world frame.
    assert!((f1[0] + f2[0] - 66.0).abs() < 0.2, "{f1:?} {f2:?}");
    assert!(
        (f1[1] - f2[1]).abs() < 0.2 && (f1[2] - f2[2]).abs() < 0.2,
        "{f1:?} {f2:?}"
    );
    assert!(
        f1[1].abs() > 5.0,
        "at 60 deg the fingers leave the x-z plane: {f1:?}"
    );
    assert!((ok(hand.read_joints()).0[0].to_degrees() - 60.0).abs() < 0.5);
}

#[test]
fn advance_runs_whole_steps_and_keeps_the_remainder() {
    let mut hand = ok(SimHand::new(&free_fingers(OPEN_DEG)));
    // 1/30 s is 16.67 steps of 2 ms: 16 now, the remainder carried into the next call.
    ok(hand.advance(1.0 / 30.0));
    assert_eq!(hand.steps(), 16);
    ok(hand.advance(1.0 / 30.0));
    assert_eq!(hand.steps(), 33);
    for _ in 0..28 {
        ok(hand.advance(1.0 / 30.0));
    }
    assert_eq!(hand.steps(), 500, "30 calls of 1/30 s are exactly 1 s");
    assert!((hand.elapsed_s() - 1.0).abs() < 1e-12);
    assert!(hand.advance(f64::NAN).is_err() && hand.advance(-1.0).is_err());
}

#[test]
fn stop_holds_the_fingers_where_they_are() {
    let mut hand = ok(SimHand::new(&free_fingers(OPEN_DEG)));
    ok(hand.command_targets(&JointVector::from_deg(CLOSE_DEG)));
    ok(hand.advance(0.1));
    ok(hand.stop());
    ok(hand.stop());
    let at_stop = ok(hand.read_joints());
    ok(hand.advance(0.5));
    let later = ok(hand.read_joints());
    for i in 0..7 {
        assert!(
            (later.0[i] - at_stop.0[i]).abs().to_degrees() < 1.0,
            "axis {i} kept moving after stop"
        );
    }
}

#[test]
fn disturbances_push_the_held_object() {
    use sdh2_testbed::backend::Disturbance;
    let mut hand = ok(SimHand::new(&SimConfig::default()));
    ok(hand.command_targets(&JointVector::from_deg(CLOSE_DEG)));
    ok(hand.advance(1.0));
    let before = hand.object_pose().position_mm;
    // A sharp sideways knock across the pads (along y0) moves the object.
    ok(hand.disturb(Disturbance::Impulse {
        impulse_ns: [0.0, 0.05, 0.0],
    }));
    // The pads' rubber takes the knock in shear and springs back: the object swings out.
    let mut swing: f64 = 0.0;
    for _ in 0..20 {
        ok(hand.advance(0.01));
        swing = swing.max(dist_mm(hand.object_pose().position_mm, before));
    }
    assert!(swing > 1.0, "{before:?}: swung out {swing} mm");
    let knocked = hand.object_pose().position_mm;
    // A strong downward force for 0.3 s pulls it out of the grasp.
    ok(hand.disturb(Disturbance::Force {
        force_n: [0.0, 0.0, -20.0],
        duration_s: 0.3,
    }));
    ok(hand.advance(1.0));
    let pulled = hand.object_pose().position_mm;
    assert!(knocked[2] - pulled[2] > 10.0, "{knocked:?} -> {pulled:?}");
    assert!(
        hand.disturb(Disturbance::Impulse {
            impulse_ns: [f64::NAN, 0.0, 0.0]
        })
        .is_err()
    );
}

/// Rotation angle between two orientations (x, y, z, w), rad.
fn angle_between(a: [f64; 4], b: [f64; 4]) -> f64 {
    let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
    2.0 * dot.abs().min(1.0).acos()
}

/// Spin a pinched cylinder about the grasp axis (x0) at 5 rad/s: the pads' patches hold it
/// (twist friction is the patches' own, mu times the integral of p r over each).
#[test]
fn the_pads_patches_stop_a_spin_about_the_grasp_axis() {
    let c = object_config(ObjectShape::Cylinder {
        radius_mm: 20.0,
        length_mm: 60.0,
    });
    let mut hand = ok(SimHand::new(&c));
    grasp(&mut hand, 2.0);
    assert!(hand.object_released());
    let before = hand.object_pose().orientation_xyzw;
    ok(hand.spin_object([5.0, 0.0, 0.0]));
    ok(hand.advance(0.3));
    let turn = angle_between(before, hand.object_pose().orientation_xyzw);
    // A line contact 2 x 10 mm long at about 2 N per pad, mu 0.7: about mu F L / 4 = 3.5 mN*m
    // per pad; the 50 g cylinder's I_x = m (3 r^2 + L^2) / 12 = 2.0e-5 kg m^2 stops 5 rad/s
    // within 15 ms, after 2 deg at most. Allow 6 deg for the force varying during the spin.
    assert!(turn.to_degrees() < 6.0, "turned {} deg", turn.to_degrees());
}

#[test]
fn spinning_a_fixture_or_by_nan_is_an_error() {
    let mut hand = ok(SimHand::new(&SimConfig::default()));
    assert!(hand.spin_object([1.0, 0.0, 0.0]).is_err());
    ok(hand.command_targets(&JointVector::from_deg(CLOSE_DEG)));
    ok(hand.advance(1.0));
    assert!(hand.spin_object([f64::NAN, 0.0, 0.0]).is_err());
    assert!(hand.spin_object([0.0, 0.0, 1.0]).is_ok());
}
