//! Golden values of every built-in quality measure at hand-computed configurations. The
//! expected numbers are worked out here from the formulas (geometry by hand), not by the
//! code under test.

use sdh2_testbed::grasp::{
    BaseMeasure, Comfort, FrictionMargin, GraspState, JointLimitDistance, Manipulability, Measure,
    QualityMeasure, Weighted, Weights,
};
use sdh2_testbed::hand::{Finger, PlanarJoints};
use sdh2_testbed::kinematics::Vec2;
use std::f64::consts::PI;

fn state(joints_deg: [f64; 4], points: [[f64; 2]; 2], normals: [[f64; 2]; 2]) -> GraspState {
    let v = |p: [f64; 2]| Vec2::new(p[0], p[1]);
    GraspState {
        joints: PlanarJoints::from_deg(joints_deg),
        points_mm: points.map(v),
        normals: normals.map(|n| v(n).normalize()),
        cgx_mm: [10.0, 10.0],
        grasp_force_n: 2.0,
        mu: 0.4,
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

const Q: [f64; 4] = [30.0, -20.0, 40.0, -10.0];

fn plain() -> GraspState {
    state(Q, [[0.0, 0.0], [10.0, 0.0]], [[1.0, 0.0], [-1.0, 0.0]])
}

#[test]
fn comfort_is_eq_17_with_its_gradient() {
    let s = plain();
    // (30^2 + 20^2 + 40^2 + 10^2) / 180^2 = 3000 / 32400.
    assert!(close(Comfort.value(&s), 3000.0 / 32400.0, 1e-15));
    // d/dtheta (theta_deg / 180)^2 = 2 theta_deg / 180^2 * (180 / pi) per rad.
    let g1 = Comfort.gradient(&s, Finger::F1).unwrap();
    assert!(close(g1[0], 60.0 / (180.0 * PI), 1e-15));
    assert!(close(g1[1], -40.0 / (180.0 * PI), 1e-15));
    let g2 = Comfort.gradient(&s, Finger::F2).unwrap();
    assert!(close(g2[0], 80.0 / (180.0 * PI), 1e-15));
    assert!(close(g2[1], -20.0 / (180.0 * PI), 1e-15));
}

#[test]
fn friction_margin_is_the_worse_cone_angle_over_atan_mu() {
    // Both normals on the segment: beta = 0, the best value.
    assert!(close(FrictionMargin.value(&plain()), 0.0, 1e-15));
    // Segment (10, 3): beta1 = beta2 = atan(3/10); alpha = atan(0.4).
    let s = state(Q, [[0.0, 0.0], [10.0, 3.0]], [[1.0, 0.0], [-1.0, 0.0]]);
    assert!(close(
        FrictionMargin.value(&s),
        0.3f64.atan() / 0.4f64.atan(),
        1e-12
    ));
    // Only n2 tilted, by atan(0.2) from the segment: the worse contact counts.
    let s = state(Q, [[0.0, 0.0], [10.0, 0.0]], [[1.0, 0.0], [-1.0, 0.2]]);
    assert!(close(
        FrictionMargin.value(&s),
        0.2f64.atan() / 0.4f64.atan(),
        1e-12
    ));
    // On the cone boundary: exactly 1.
    let s = state(Q, [[0.0, 0.0], [10.0, 4.0]], [[1.0, 0.0], [-1.0, 0.0]]);
    assert!(close(FrictionMargin.value(&s), 1.0, 1e-12));
    assert_eq!(FrictionMargin.gradient(&s, Finger::F1), None);
}

#[test]
fn manipulability_golden() {
    let c = 86.5_f64;
    let (s30, c30) = (0.5, 3f64.sqrt() / 2.0);
    // f1 proximal at 30 deg: C1 = 86.5 (sin 30, cos 30); P1 = C1 + (10, 20).
    // w1 = |C1 x (P1 - C1)| = |86.5 s30 * 20 - 86.5 c30 * 10|, r1 = sqrt(500).
    // f2 proximal at 0: C2 = (66, 86.5); P2 = C2 + (-10, 20); w2 = |(0, 86.5) x (-10, 20)| = 865.
    let p1 = [c * s30 + 10.0, c * c30 + 20.0];
    let p2 = [56.0, c + 20.0];
    let s = state([30.0, 0.0, 0.0, 0.0], [p1, p2], [[1.0, 0.0], [-1.0, 0.0]]);
    let w1 = (c * s30 * 20.0 - c * c30 * 10.0).abs();
    let r = 500f64.sqrt();
    let expected = 1.0 - (w1 + 865.0) / (c * 2.0 * r);
    assert!(close(Manipulability.value(&s), expected, 1e-12));
    assert!(close(expected, 0.746_435_571_810_413, 1e-12));
    // Both virtual links at right angles to the proximal links: 0, the best.
    let s = state(
        [0.0; 4],
        [[20.0, c], [66.0 - 20.0, c]],
        [[1.0, 0.0], [-1.0, 0.0]],
    );
    assert!(close(Manipulability.value(&s), 0.0, 1e-12));
    // Both in line with the proximal links (singular): 1, the worst.
    let s = state(
        [0.0; 4],
        [[0.0, c + 30.0], [66.0, c + 30.0]],
        [[1.0, 0.0], [-1.0, 0.0]],
    );
    assert!(close(Manipulability.value(&s), 1.0, 1e-12));
}

#[test]
fn joint_limit_distance_is_the_worst_joint_over_half_the_range() {
    let s = plain();
    // Worst joint theta5 = 40 deg: 1 - (90 - 40) / 90 = 40 / 90.
    assert!(close(JointLimitDistance.value(&s), 40.0 / 90.0, 1e-15));
    // Its gradient lives on f2's proximal joint: 1 / (pi / 2) per rad; f1's is 0.
    assert_eq!(
        JointLimitDistance.gradient(&s, Finger::F1),
        Some([0.0, 0.0])
    );
    let g = JointLimitDistance.gradient(&s, Finger::F2).unwrap();
    assert!(close(g[0], 2.0 / PI, 1e-15) && g[1] == 0.0);
    let s = state(
        [-60.0, 10.0, 5.0, 0.0],
        plain().points_mm.map(|p| [p.x, p.y]),
        [[1.0, 0.0], [-1.0, 0.0]],
    );
    assert!(close(JointLimitDistance.value(&s), 60.0 / 90.0, 1e-15));
    let g = JointLimitDistance.gradient(&s, Finger::F1).unwrap();
    assert!(close(g[0], -2.0 / PI, 1e-15) && g[1] == 0.0);
}

#[test]
fn weighted_is_the_normalised_sum() {
    let s = state(Q, [[0.0, 0.0], [10.0, 3.0]], [[1.0, 0.0], [-1.0, 0.0]]);
    let w = Weights::from_pairs(&[
        (BaseMeasure::Comfort, 1.0),
        (BaseMeasure::JointLimitDistance, 0.5),
    ])
    .unwrap();
    let m = Measure::Weighted(Weighted::new(w).unwrap());
    let expected = (3000.0 / 32400.0 + 0.5 * 40.0 / 90.0) / 1.5;
    assert!(close(m.value(&s), expected, 1e-15));
    assert!(m.has_analytic_gradient());
    let g = m.gradient(&s, Finger::F2).unwrap();
    assert!(close(
        g[0],
        (80.0 / (180.0 * PI) + 0.5 * 2.0 / PI) / 1.5,
        1e-15
    ));
    assert!(close(g[1], (-20.0 / (180.0 * PI)) / 1.5, 1e-15));
    // With friction_margin in it there is no closed form.
    let w = Weights::from_pairs(&[
        (BaseMeasure::Comfort, 2.0),
        (BaseMeasure::FrictionMargin, 1.0),
    ])
    .unwrap();
    let m = Measure::Weighted(Weighted::new(w).unwrap());
    let expected = (2.0 * 3000.0 / 32400.0 + 0.3f64.atan() / 0.4f64.atan()) / 3.0;
    assert!(close(m.value(&s), expected, 1e-12));
    assert!(!m.has_analytic_gradient());
    assert_eq!(m.gradient(&s, Finger::F1), None);
    // All-zero and negative weights are refused.
    assert!(Weighted::new(Weights::from_pairs(&[(BaseMeasure::Comfort, 0.0)]).unwrap()).is_none());
    assert!(Weights::from_pairs(&[(BaseMeasure::Comfort, -1.0)]).is_err());
}
