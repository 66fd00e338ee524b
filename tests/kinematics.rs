//! Golden vectors (computed independently in Python from the conventions page with plain
//! rotation matrices and Newton iteration) and property tests of FK/IK.

use proptest::prelude::*;
use sdh2_testbed::hand::Finger;
use sdh2_testbed::kinematics::{
    Branch, CGX_MAX_MM, F2_BASE_X_MM, IkError, PROXIMAL_LENGTH_MM, Vec2, fk, ik, ik_branch,
    project_onto_surface, surface_point,
};

fn rad(d: f64) -> f64 {
    d.to_radians()
}

fn assert_close(a: Vec2, b: [f64; 2], tol: f64) {
    assert!(
        (a.x - b[0]).abs() < tol && (a.y - b[1]).abs() < tol,
        "{a:?} vs {b:?}"
    );
}

#[test]
fn golden_forward_kinematics() {
    // (finger, prox, dist, cgx) -> contact, normal
    type Case = (Finger, f64, f64, f64, [f64; 2], [f64; 2]);
    let cases: [Case; 7] = [
        (Finger::F1, 0.0, 0.0, 0.0, [15.0, 104.0], [1.0, 0.0]),
        (Finger::F1, 0.0, 0.0, 16.0, [15.0, 120.0], [1.0, 0.0]),
        (
            Finger::F1,
            0.0,
            0.0,
            CGX_MAX_MM,
            [5.175591675634479, 152.9],
            [0.8362598612605746, 0.5483333333333333],
        ),
        (
            Finger::F2,
            0.0,
            0.0,
            CGX_MAX_MM,
            [60.82440832436552, 152.9],
            [-0.8362598612605746, 0.5483333333333333],
        ),
        (
            Finger::F2,
            30.0,
            -20.0,
            10.0,
            [3.202558818976, 99.388687970186],
            [-0.984807753012, -0.173648177667],
        ),
        (
            Finger::F1,
            35.0,
            -20.0,
            30.0,
            [74.793829726073, 113.154291429068],
            [0.999594869230, -0.028462210204],
        ),
        (
            Finger::F2,
            -10.0,
            45.0,
            40.0,
            [39.996587872428, 125.880040670052],
            [-0.977850181183, -0.209306051416],
        ),
    ];
    for (f, p, d, cgx, point, normal) in cases {
        let c = fk(f, rad(p), rad(d), cgx).unwrap_or_else(|e| panic!("{e}"));
        assert_close(c.point, point, 1e-9);
        assert_close(c.normal, normal, 1e-9);
        // The paper's branch is theta_dist > phi - 90 deg.
        let branch = if d > phi_deg(cgx) - 90.0 {
            Branch::Paper
        } else {
            Branch::OtherElbow
        };
        let s = ik_branch(f, c.point, cgx, branch).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            (s.prox_rad.to_degrees() - p).abs() < 1e-9,
            "{f} {p} {d} {cgx}: {s:?}"
        );
        assert!((s.dist_rad.to_degrees() - d).abs() < 1e-9);
    }
}

#[test]
fn other_elbow_is_reported_but_never_chosen_silently() {
    // f1 at (30, -60) deg, cgx 0: theta3 < phi - 90 = -40.6 deg, so this is the other elbow.
    let point = Vec2::new(47.49038105676657, 97.56664199358163);
    let paper = ik(Finger::F1, point, 0.0).unwrap_or_else(|e| panic!("{e}"));
    // Newton's method from (0, 0) converges to the paper branch at:
    assert!((paper.prox_rad.to_degrees() - 21.908833243035108).abs() < 1e-9);
    assert!((paper.dist_rad.to_degrees() + 21.20258929000901).abs() < 1e-9);
    let other =
        ik_branch(Finger::F1, point, 0.0, Branch::OtherElbow).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(other.branch, Branch::OtherElbow);
    assert!((other.prox_rad.to_degrees() - 30.0).abs() < 1e-9);
    assert!((other.dist_rad.to_degrees() + 60.0).abs() < 1e-9);
}

#[test]
fn unreachable_points_are_typed_errors() {
    let far = ik(Finger::F1, Vec2::new(0.0, 200.0), 0.0);
    assert!(matches!(far, Err(IkError::Unreachable { .. })), "{far:?}");
    let near = ik(Finger::F2, Vec2::new(66.0, 1.0), 0.0);
    assert!(matches!(near, Err(IkError::Unreachable { .. })), "{near:?}");
    // Reachable by the triangle, but needs the proximal joint beyond -90 deg.
    let behind = ik(Finger::F1, Vec2::new(-90.0, -20.0), 0.0);
    assert!(
        matches!(behind, Err(IkError::JointLimit { .. })),
        "{behind:?}"
    );
    assert!(matches!(
        ik(Finger::F1, Vec2::new(f64::NAN, 1.0), 0.0),
        Err(IkError::NonFinite)
    ));
    assert!(matches!(
        ik(Finger::F1, Vec2::new(15.0, 104.0), 60.0),
        Err(IkError::OffSurface(_))
    ));
}

fn phi_deg(cgx: f64) -> f64 {
    let p = surface_point(cgx).unwrap_or_else(|e| panic!("{e}")).point;
    p.x.atan2(p.y).to_degrees()
}

fn finger() -> impl Strategy<Value = Finger> {
    prop_oneof![Just(Finger::F1), Just(Finger::F2)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// IK(FK(q)) = q on the paper's branch (theta_dist > phi - 90 deg), kept 2 deg away from
    /// the straight distal joint (rho = 180 deg), over the whole pad.
    #[test]
    fn ik_inverts_fk(f in finger(), prox in -90.0f64..90.0, u in 0.0f64..1.0, cgx in 0.0..CGX_MAX_MM) {
        let lo = phi_deg(cgx) - 90.0 + 2.0;
        let dist = lo + u * (90.0 - lo);
        let c = fk(f, rad(prox), rad(dist), cgx).unwrap_or_else(|e| panic!("{e}"));
        let s = ik(f, c.point, cgx).unwrap_or_else(|e| panic!("{f} {prox} {dist} {cgx}: {e}"));
        prop_assert!((s.prox_rad.to_degrees() - prox).abs() < 1e-6, "prox {} vs {}", s.prox_rad.to_degrees(), prox);
        prop_assert!((s.dist_rad.to_degrees() - dist).abs() < 1e-6, "dist {} vs {}", s.dist_rad.to_degrees(), dist);
    }

    /// FK(IK(p)) = p for every point IK accepts, and every point it refuses is refused for a
    /// reason the test checks on its own: out of the reach annulus |86.5 - r| .. 86.5 + r
    /// around the finger's base (r from FK at zero joints), or a joint past +-90 deg.
    #[test]
    fn fk_inverts_ik(f in finger(), x in -120.0f64..190.0, z in -60.0f64..200.0, cgx in 0.0..CGX_MAX_MM) {
        let p = Vec2::new(x, z);
        match ik(f, p, cgx) {
            Ok(s) => {
                let c = fk(f, s.prox_rad, s.dist_rad, cgx).unwrap_or_else(|e| panic!("{e}"));
                prop_assert!((c.point - p).norm() < 1e-6, "{:?} vs {:?}", c.point, p);
            }
            Err(IkError::Unreachable { finger, distance_mm, min_mm, max_mm }) => {
                prop_assert_eq!(finger, f);
                let base = match f {
                    Finger::F1 => Vec2::new(0.0, 0.0),
                    Finger::F2 => Vec2::new(F2_BASE_X_MM, 0.0),
                };
                let at_zero = fk(f, 0.0, 0.0, cgx).unwrap_or_else(|e| panic!("{e}"));
                let r = (at_zero.point - at_zero.distal_joint).norm();
                let d = (p - base).norm();
                prop_assert!((distance_mm - d).abs() < 1e-9, "distance {} vs {}", distance_mm, d);
                prop_assert!((min_mm - (PROXIMAL_LENGTH_MM - r).abs()).abs() < 1e-9);
                prop_assert!((max_mm - (PROXIMAL_LENGTH_MM + r)).abs() < 1e-9);
                prop_assert!(d < min_mm || d > max_mm, "{} mm is inside [{}, {}]", d, min_mm, max_mm);
            }
            Err(IkError::JointLimit { finger, value_deg, .. }) => {
                prop_assert_eq!(finger, f);
                prop_assert!(value_deg.abs() > 90.0, "refused a joint at {} deg", value_deg);
            }
            Err(e) => prop_assert!(false, "a finite point on the surface gave {:?}", e),
        }
    }

    /// Within 2 deg of the straight distal joint the problem is ill-conditioned: IK must give
    /// either a solution that reproduces the point (FK(IK(p)) = p, 1e-6 mm) or a clean error,
    /// never NaN.
    #[test]
    fn near_straight_distal_joint_is_correct_or_clean(f in finger(), prox in -80.0f64..80.0, e in -2.0f64..2.0, cgx in 0.0..CGX_MAX_MM) {
        let dist = (phi_deg(cgx) - 90.0 + e).clamp(-90.0, 90.0);
        let c = fk(f, rad(prox), rad(dist), cgx).unwrap_or_else(|e| panic!("{e}"));
        for branch in [Branch::Paper, Branch::OtherElbow] {
            match ik_branch(f, c.point, cgx, branch) {
                Ok(s) => {
                    prop_assert!(s.prox_rad.is_finite() && s.dist_rad.is_finite());
                    let back = fk(f, s.prox_rad, s.dist_rad, cgx).unwrap_or_else(|e| panic!("{e}"));
                    prop_assert!((back.point - c.point).norm() < 1e-6);
                }
                Err(err) => {
                    let clean = matches!(err, IkError::JointLimit { .. } | IkError::Unreachable { .. });
                    prop_assert!(clean, "unexpected error {}", err);
                }
            }
        }
    }

    /// The projection onto the surface inverts the parametrisation, and normals are unit.
    #[test]
    fn surface_projection_round_trip(cgx in 0.0..CGX_MAX_MM, off in -0.5f64..3.0) {
        let s = surface_point(cgx).unwrap_or_else(|e| panic!("{e}"));
        prop_assert!((s.normal.norm() - 1.0).abs() < 1e-12);
        let pr = project_onto_surface(s.point + s.normal * off);
        prop_assert!((pr.cgx_mm - cgx).abs() < 1e-7, "{} vs {}", pr.cgx_mm, cgx);
        prop_assert!((pr.signed_distance_mm - off).abs() < 1e-7);
    }
}
