//! A kinematic stand-in for the hand and object: a stiff hand (actual joints = commanded) and
//! an ideal circle squeezed between the two fingertip surfaces, with a linear contact
//! stiffness. The circle's centre moves the least it must to balance the two penetrations.

use sdh2_testbed::controller::{ControllerParams, Observation};
use sdh2_testbed::hand::{Finger, JointVector};
use sdh2_testbed::kinematics::{Vec2, fk, project_onto_surface};
use sdh2_testbed::tactile::PadContact;

/// Sensing length of the distal pad (13 rows of 3.4 mm), mm.
const SENSED_CGX_MAX_MM: f64 = 44.2;

/// The plant the controller tests share: a 22 mm circle at (33, 125) mm, 2 N/mm, the hand
/// stretched.
pub fn plant() -> RollingCircle {
    RollingCircle::new(22.0, Vec2::new(33.0, 125.0), 2.0, JointVector::ZERO)
}

/// Controller parameters for [`plant`]: a 1-3.5 N band around 2 N, fingers opened to
/// -10/10 deg and closed by 0.05 deg per tick, at most 400 steps.
pub fn plant_params() -> ControllerParams {
    ControllerParams {
        open_deg: [-10.0, 10.0, -10.0, 10.0],
        close_step_deg: [0.05, 0.0, 0.05, 0.0],
        desired_force_n: 2.0,
        min_force_n: 1.0,
        max_force_n: 3.5,
        max_steps: 400,
        ..ControllerParams::default()
    }
}

pub struct RollingCircle {
    pub radius_mm: f64,
    pub center: Vec2,
    pub stiffness_n_per_mm: f64,
    pub joints: JointVector,
    /// When false, pad 2 reads no contact (to lose the object on purpose).
    pub pad2_alive: bool,
    /// When false there is no object at all.
    pub present: bool,
}

pub struct PadGeometry {
    pub signed_distance_mm: f64,
    pub cgx_mm: f64,
    pub normal: Vec2,
}

impl RollingCircle {
    pub fn new(radius_mm: f64, center: Vec2, stiffness_n_per_mm: f64, joints: JointVector) -> Self {
        RollingCircle {
            radius_mm,
            center,
            stiffness_n_per_mm,
            joints,
            pad2_alive: true,
            present: true,
        }
    }

    /// Distance of the circle centre from finger `f`'s fingertip surface.
    pub fn pad(&self, f: Finger) -> PadGeometry {
        let (p, d) = self.joints.planar().finger(f);
        let c0 = fk(f, p, d, 0.0).unwrap_or_else(|e| panic!("{e}"));
        let c1 = fk(f, p, d, 1.0).unwrap_or_else(|e| panic!("{e}"));
        let x3 = c1.point - c0.point; // the flat part runs along x3, 1 mm per mm of cgx
        let y3 = c0.normal;
        let rel = self.center - c0.distal_joint;
        let local = Vec2::new(rel.dot(&x3), rel.dot(&y3));
        let pr = project_onto_surface(local);
        let n = x3 * pr.surface.normal.x + y3 * pr.surface.normal.y;
        PadGeometry {
            signed_distance_mm: pr.signed_distance_mm,
            cgx_mm: pr.cgx_mm,
            normal: n,
        }
    }

    fn balance(&mut self) {
        if !self.present {
            return;
        }
        for _ in 0..100 {
            let (a, b) = (self.pad(Finger::F1), self.pad(Finger::F2));
            let (pa, pb) = (
                self.radius_mm - a.signed_distance_mm,
                self.radius_mm - b.signed_distance_mm,
            );
            let step = if pa > 0.0 && pb > 0.0 {
                let g = a.signed_distance_mm - b.signed_distance_mm;
                let grad = a.normal - b.normal;
                -grad * (g / grad.norm_squared())
            } else if pa > 0.0 {
                a.normal * pa
            } else if pb > 0.0 {
                b.normal * pb
            } else {
                break;
            };
            self.center += step;
            if step.norm() < 1e-12 {
                break;
            }
        }
    }

    /// Apply targets (the stiff hand reaches them at once) and re-balance the circle.
    pub fn command(&mut self, targets: &JointVector) {
        self.joints = *targets;
        self.balance();
    }

    pub fn contact(&self, f: Finger) -> PadContact {
        let g = self.pad(f);
        let pen = self.radius_mm - g.signed_distance_mm;
        let alive = f == Finger::F1 || self.pad2_alive;
        if pen <= 0.0 || !alive || !self.present || g.cgx_mm <= 0.0 || g.cgx_mm >= SENSED_CGX_MAX_MM
        {
            return PadContact::default();
        }
        PadContact {
            in_contact: true,
            cgx_mm: g.cgx_mm,
            cgy_mm: 0.0,
            force_n: self.stiffness_n_per_mm * pen,
            area_mm2: 11.56,
            cells: 1,
        }
    }

    pub fn observe(&self) -> Observation {
        Observation {
            joints: self.joints,
            pads: [self.contact(Finger::F1), self.contact(Finger::F2)],
        }
    }
}
