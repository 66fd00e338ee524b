//! Tests of the compliant pads' step: a cube resting on the layer, the patch's twist
//! friction.

use super::*;
use crate::kinematics::{FLAT_START_X3, FLAT_Y3};
use nalgebra::{Translation3, UnitQuaternion};

const H_S: f64 = 0.005;
const MU: f64 = 0.5;
const MASS_KG: f64 = 0.05;

/// A 10 mm cube of 50 g resting under gravity on the flat part of a fingertip pad whose
/// outward normal points up (+z), 2 x 2 samples a cell. Returns the world, the pads, the
/// link pose and the cube.
fn cube_on_pad() -> (
    PhysicsWorld,
    CompliantPads,
    Isometry3<f64>,
    RigidBodyHandle,
    ColliderHandle,
) {
    let u = Units::METRES;
    let mut pw = PhysicsWorld::new();
    pw.gravity = u.si([0.0, 0.0, -9.81]);
    pw.integration_parameters.dt = H_S as f32;
    // Link x (the flat part's normal) up.
    let link = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -std::f64::consts::FRAC_PI_2),
    );
    let centre = link * Point3::new(FLAT_Y3, 0.0, FLAT_START_X3 + 8.5);
    let body = pw.bodies.insert(
        RigidBodyBuilder::dynamic()
            .gravity_scale(0.0)
            .translation(u.point([centre.x, centre.y, centre.z + 5.0 - 0.2])),
    );
    let collider = pw.colliders.insert_with_parent(
        ColliderBuilder::cuboid(u.length(5.0), u.length(5.0), u.length(5.0)).mass(MASS_KG as f32),
        body,
        &mut pw.bodies,
    );
    let layer = Layer::calibrated(3.0, 3.0, 3.0);
    let pads = CompliantPads::new(layer, &[(0, 0, Matrix::F1Distal)], 2);
    (pw, pads, link, body, collider)
}

fn step(
    pw: &mut PhysicsWorld,
    pads: &mut CompliantPads,
    link: Isometry3<f64>,
    b: RigidBodyHandle,
    c: ColliderHandle,
) {
    let poses = [Some((link, link))];
    let input = StepInput {
        link_poses_mm: &poses,
        object_body: b,
        object_collider: c,
        units: Units::METRES,
        gravity_m_s2: [0.0, 0.0, -9.81],
        mu: MU,
        h_s: H_S,
    };
    pads.step(pw, &input);
    pw.step();
}

fn yaw_rad(pw: &PhysicsWorld, b: RigidBodyHandle) -> f64 {
    let q = Units::METRES.iso_mm(pw.bodies[b].position()).rotation;
    q.euler_angles().2
}

#[test]
fn a_cube_rests_on_the_layer_at_its_weight_over_the_layer_stiffness() {
    let (mut pw, mut pads, link, b, c) = cube_on_pad();
    for _ in 0..400 {
        step(&mut pw, &mut pads, link, b, c);
    }
    let p = &pads.patches[0];
    // The samples under the cube (6 x 6 of 1.7 mm: 104 mm^2) carry the weight at one
    // depth: m g / (k_a A), 0.61 mm.
    let w = MASS_KG * 9.81;
    let total: f64 = p.sample_force_n.iter().sum();
    assert!((total - w).abs() < 1e-3 * w, "{total}");
    let loaded: Vec<_> = p.sample_force_n.iter().filter(|f| **f > 0.0).collect();
    assert_eq!(loaded.len(), 36);
    let expected = w / (pads.layer.modulus_n_per_mm3 * 36.0 * 1.7 * 1.7);
    assert!(
        (p.depth_mm - expected).abs() < 0.01,
        "{} vs {expected}",
        p.depth_mm
    );
    assert!(Vector3::from(Units::METRES.mm(pw.bodies[b].linvel())).norm() < 0.01);
}

/// Twist about the pad's normal is resisted up to mu times the patch's integral of
/// p r dA, and slides beyond it.
#[test]
fn twist_is_held_below_mu_times_the_integral_of_p_r_and_slides_above() {
    let mut limit = 0.0;
    for fraction in [0.8, 1.2] {
        let (mut pw, mut pads, link, b, c) = cube_on_pad();
        for _ in 0..400 {
            step(&mut pw, &mut pads, link, b, c);
        }
        // mu * sum f_i r_i about the cube's vertical axis, N*m.
        let axis = Point3::from(Units::METRES.mm(pw.bodies[b].center_of_mass()));
        let p = &pads.patches[0];
        let bound: f64 = p
            .samples()
            .iter()
            .zip(&p.sample_force_n)
            .map(|(s, f)| {
                let w = link * Point3::from(s.link_mm);
                MU * f * ((w.x - axis.x).powi(2) + (w.y - axis.y).powi(2)).sqrt() / 1000.0
            })
            .sum();
        assert!(bound > 0.0);
        limit = bound;
        let torque = Units::METRES.torque(fraction * bound);
        pw.bodies[b].add_torque(Vector::new(0.0, 0.0, torque), true);
        // Below the bound the outer samples slide onto it and the cube settles at an
        // elastic twist; give that 1.5 s.
        for _ in 0..300 {
            step(&mut pw, &mut pads, link, b, c);
        }
        let a0 = yaw_rad(&pw, b);
        for _ in 0..100 {
            step(&mut pw, &mut pads, link, b, c);
        }
        let turned = (yaw_rad(&pw, b) - a0).abs().to_degrees();
        if fraction < 1.0 {
            assert!(
                turned < 0.2,
                "held at {fraction} of the bound: turned {turned} deg"
            );
        } else {
            assert!(
                turned > 20.0,
                "slides at {fraction} of the bound: turned {turned} deg"
            );
        }
    }
    // For a uniform pressure over the 10 mm square: mu * p * 10^3 * 0.3826 mm^3.
    let closed = MU * (MASS_KG * 9.81 / 100.0) * 382.6 / 1000.0;
    assert!(
        (limit - closed).abs() < 0.05 * closed,
        "{limit} vs {closed}"
    );
}
