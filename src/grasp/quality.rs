//! Pluggable grasp-quality measures: a value (lower is better, as the paper's Qc) and, where
//! one is known in closed form, its gradient with respect to one finger's two joints.
//!
//! Every measure is a pure function of the sensed [`GraspState`]. The built-ins follow the
//! split of Roa & Suárez, "Grasp quality measures: review and performance", Autonomous Robots
//! 38 (2015): measures of the contact points' positions (`friction_margin`) and measures of
//! the hand's configuration (`comfort`, `manipulability`, `joint_limit_distance`).

use super::comfort::{JOINT_RANGE_DEG, comfort_index};
use super::friction::friction_check;
use crate::hand::{Finger, PlanarJoints};
use crate::kinematics::{F2_BASE_X_MM, PROXIMAL_LENGTH_MM, Vec2};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// What a quality measure sees: the sensed grasp at one manipulation step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspState {
    /// Sensed [theta2, theta3, theta5, theta6], rad.
    pub joints: PlanarJoints,
    /// Sensed contact points [P1, P2], world (x, z), mm.
    pub points_mm: [Vec2; 2],
    /// Outward sensor normals at [P1, P2], world, unit.
    pub normals: [Vec2; 2],
    /// Sensed [cgx1, cgx2], mm.
    pub cgx_mm: [f64; 2],
    /// F = (F1 + F2) / 2, N.
    pub grasp_force_n: f64,
    /// Friction coefficient estimate.
    pub mu: f64,
}

/// A grasp-quality measure. Lower is better.
pub trait QualityMeasure {
    /// The measure's value at `s`.
    fn value(&self, s: &GraspState) -> f64;

    /// d value / d (proximal, distal) of `finger`, per rad, at `s`, when a closed form is
    /// known; `None` when the gradient must be estimated online.
    fn gradient(&self, s: &GraspState, finger: Finger) -> Option<[f64; 2]>;
}

/// The single built-in measures (everything `weighted` can combine).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BaseMeasure {
    /// The paper's comfort index Qc (Eq. 17), see [`Comfort`].
    Comfort,
    /// How far the contacts sit inside their friction cones, see [`FrictionMargin`].
    FrictionMargin,
    /// The fingers' manipulability at their contacts, see [`Manipulability`].
    Manipulability,
    /// Distance to the nearest joint limit, see [`JointLimitDistance`].
    JointLimitDistance,
}

impl BaseMeasure {
    /// Every single measure, in report order.
    pub const ALL: [BaseMeasure; 4] = [
        BaseMeasure::Comfort,
        BaseMeasure::FrictionMargin,
        BaseMeasure::Manipulability,
        BaseMeasure::JointLimitDistance,
    ];

    /// The scenario-file and summary name.
    pub const fn name(self) -> &'static str {
        match self {
            BaseMeasure::Comfort => "comfort",
            BaseMeasure::FrictionMargin => "friction_margin",
            BaseMeasure::Manipulability => "manipulability",
            BaseMeasure::JointLimitDistance => "joint_limit_distance",
        }
    }

    /// Whether [`QualityMeasure::gradient`] has a closed form for this measure.
    pub const fn has_analytic_gradient(self) -> bool {
        matches!(self, BaseMeasure::Comfort | BaseMeasure::JointLimitDistance)
    }

    /// Whether the value depends on the sensed contacts (points, normals), which the pads
    /// read with noise, and not on the joints alone.
    pub const fn reads_contacts(self) -> bool {
        matches!(
            self,
            BaseMeasure::FrictionMargin | BaseMeasure::Manipulability
        )
    }

    /// The measure's value at `s`.
    pub fn value(self, s: &GraspState) -> f64 {
        match self {
            BaseMeasure::Comfort => Comfort.value(s),
            BaseMeasure::FrictionMargin => FrictionMargin.value(s),
            BaseMeasure::Manipulability => Manipulability.value(s),
            BaseMeasure::JointLimitDistance => JointLimitDistance.value(s),
        }
    }

    /// The closed-form gradient for `finger`, per rad, when there is one.
    pub fn gradient(self, s: &GraspState, finger: Finger) -> Option<[f64; 2]> {
        match self {
            BaseMeasure::Comfort => Comfort.gradient(s, finger),
            BaseMeasure::FrictionMargin => FrictionMargin.gradient(s, finger),
            BaseMeasure::Manipulability => Manipulability.gradient(s, finger),
            BaseMeasure::JointLimitDistance => JointLimitDistance.gradient(s, finger),
        }
    }
}

/// `comfort`: the paper's Qc (Eq. 17), dimensionless.
///
/// Qc = sum over i in {theta2, theta3, theta5, theta6} of (theta_i / 180 deg)^2, angles in
/// degrees (Montaño & Suárez: the joints' distance from their mid-range 0, scaled by the
/// range). Gradient, per rad: dQc/dtheta_i = 2 theta_i (in deg) / (180 * pi).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Comfort;

impl QualityMeasure for Comfort {
    fn value(&self, s: &GraspState) -> f64 {
        comfort_index(&s.joints)
    }

    fn gradient(&self, s: &GraspState, finger: Finger) -> Option<[f64; 2]> {
        let (p, d) = s.joints.finger(finger);
        let per_rad = |t: f64| 2.0 * t.to_degrees() / (JOINT_RANGE_DEG * std::f64::consts::PI);
        Some([per_rad(p), per_rad(d)])
    }
}

/// `friction_margin`: how far the contacts sit inside their friction cones, dimensionless.
///
/// Q_f = 1 - min_i (alpha - beta_i) / alpha = max(beta1, beta2) / alpha, with
/// alpha = atan(mu) the cone half-angle and beta_i the angle between the outward normal at
/// P_i and the segment to the other contact (the two-contact test of [`friction_check`]).
/// 0: both contacts on their cone axes; 1: one contact on its cone boundary; above 1: outside.
/// For mu = 0 alpha is taken as 1e-6 rad. A measure of the contact points' positions (Roa &
/// Suárez 2015, section 3), from what the pads sense. No closed-form joint gradient: the
/// contacts roll on the object as the joints move.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrictionMargin;

impl QualityMeasure for FrictionMargin {
    fn value(&self, s: &GraspState) -> f64 {
        let [p1, p2] = s.points_mm;
        let [n1, n2] = s.normals;
        let c = friction_check(p1, n1, p2, n2, s.mu);
        c.beta1_rad.max(c.beta2_rad) / c.alpha_rad.max(1e-6)
    }

    fn gradient(&self, _s: &GraspState, _finger: Finger) -> Option<[f64; 2]> {
        None
    }
}

/// `manipulability`: the two fingers' manipulability at their contacts, dimensionless.
///
/// Each finger is a planar two-link chain: the proximal link O->C (86.5 mm) and the virtual
/// link C->P to the sensed contact. Yoshikawa's w_f = sqrt(det(J J^T)) = |det J| =
/// |(C - O) x (P - C)|, mm^2 (Yoshikawa, "Manipulability of robotic mechanisms", IJRR 4(2),
/// 1985; a hand-configuration measure in Roa & Suárez 2015, section 4). Its largest value for
/// a contact at distance r_f = |P - C| is 86.5 r_f (links at right angles). Taken so that
/// lower is better:
///
/// Q_m = 1 - (w1 + w2) / (86.5 (r1 + r2)), in [0, 1]; 0 when both chains are at right angles.
/// No closed-form joint gradient: r_f and the link angle change as the contact rolls.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Manipulability;

fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

impl Manipulability {
    /// Yoshikawa's w_f (mm^2) and the virtual link length r_f (mm) of `finger`.
    pub fn finger_manipulability(s: &GraspState, finger: Finger) -> (f64, f64) {
        let (prox, _) = s.joints.finger(finger);
        let (sp, cp) = prox.sin_cos();
        let (base, c) = match finger {
            Finger::F1 => (Vec2::zeros(), PROXIMAL_LENGTH_MM * Vec2::new(sp, cp)),
            Finger::F2 => (
                Vec2::new(F2_BASE_X_MM, 0.0),
                Vec2::new(
                    F2_BASE_X_MM - PROXIMAL_LENGTH_MM * sp,
                    PROXIMAL_LENGTH_MM * cp,
                ),
            ),
        };
        let link = s.points_mm[finger.index()] - c;
        (cross(c - base, link).abs(), link.norm())
    }
}

impl QualityMeasure for Manipulability {
    fn value(&self, s: &GraspState) -> f64 {
        let (w1, r1) = Manipulability::finger_manipulability(s, Finger::F1);
        let (w2, r2) = Manipulability::finger_manipulability(s, Finger::F2);
        let reach = PROXIMAL_LENGTH_MM * (r1 + r2);
        if reach > 0.0 {
            1.0 - (w1 + w2) / reach
        } else {
            1.0
        }
    }

    fn gradient(&self, _s: &GraspState, _finger: Finger) -> Option<[f64; 2]> {
        None
    }
}

/// `joint_limit_distance`: the distance to the nearest joint limit, scaled by half the
/// range, dimensionless.
///
/// Q_l = 1 - min_i min(theta_i - theta_min, theta_max - theta_i) / ((theta_max - theta_min)/2)
/// = max_i |theta_i| / 90 deg for the SDH2's [-90, 90] deg planar joints: 0 with every joint
/// at mid-range, 1 with one at a limit (Roa & Suárez 2015, section 4: distance from the joint
/// limits; unlike Qc's sum of squares only the worst joint counts). Gradient, per rad:
/// sign(theta_j) / (pi / 2) for the worst joint j (the first on a tie) if it belongs to the
/// finger asked about, 0 otherwise.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct JointLimitDistance;

impl JointLimitDistance {
    /// Index of the joint with the largest |theta| (the first on a tie).
    fn worst(q: &PlanarJoints) -> usize {
        q.0.iter()
            .enumerate()
            .fold(
                (0, -1.0),
                |(j, m), (i, t)| {
                    if t.abs() > m { (i, t.abs()) } else { (j, m) }
                },
            )
            .0
    }
}

impl QualityMeasure for JointLimitDistance {
    fn value(&self, s: &GraspState) -> f64 {
        s.joints.0[Self::worst(&s.joints)].abs() / FRAC_PI_2
    }

    fn gradient(&self, s: &GraspState, finger: Finger) -> Option<[f64; 2]> {
        let j = Self::worst(&s.joints);
        let mut g = [0.0; 2];
        if j / 2 == finger.index() {
            let t = s.joints.0[j];
            g[j % 2] = if t == 0.0 {
                0.0
            } else {
                t.signum() / FRAC_PI_2
            };
        }
        Some(g)
    }
}

/// Weights of `weighted`'s terms (absent = 0). Each is finite and at least 0; at least one
/// is above 0.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Weights {
    /// Weight of `comfort`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub comfort: Option<Weight>,
    /// Weight of `friction_margin`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_margin: Option<Weight>,
    /// Weight of `manipulability`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub manipulability: Option<Weight>,
    /// Weight of `joint_limit_distance`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_limit_distance: Option<Weight>,
}

/// One term's weight: finite and at least 0 (checked when read).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(try_from = "f64", into = "f64")]
pub struct Weight(f64);

impl Weight {
    /// The weight.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl TryFrom<f64> for Weight {
    type Error = String;
    fn try_from(v: f64) -> Result<Self, String> {
        if v.is_finite() && v >= 0.0 {
            Ok(Weight(v))
        } else {
            Err(format!("a weight must be a finite number >= 0, got {v}"))
        }
    }
}

impl From<Weight> for f64 {
    fn from(w: Weight) -> f64 {
        w.0
    }
}

impl Weights {
    /// Weights from (measure, weight) pairs; a negative or non-finite weight is refused.
    pub fn from_pairs(pairs: &[(BaseMeasure, f64)]) -> Result<Weights, String> {
        let mut w = Weights::default();
        for &(m, v) in pairs {
            let v = Some(Weight::try_from(v)?);
            match m {
                BaseMeasure::Comfort => w.comfort = v,
                BaseMeasure::FrictionMargin => w.friction_margin = v,
                BaseMeasure::Manipulability => w.manipulability = v,
                BaseMeasure::JointLimitDistance => w.joint_limit_distance = v,
            }
        }
        Ok(w)
    }

    /// The weight of `m` (0 when absent).
    pub fn of(&self, m: BaseMeasure) -> f64 {
        let w = match m {
            BaseMeasure::Comfort => self.comfort,
            BaseMeasure::FrictionMargin => self.friction_margin,
            BaseMeasure::Manipulability => self.manipulability,
            BaseMeasure::JointLimitDistance => self.joint_limit_distance,
        };
        w.map_or(0.0, Weight::get)
    }

    /// Sum of the weights.
    pub fn total(&self) -> f64 {
        BaseMeasure::ALL.iter().map(|&m| self.of(m)).sum()
    }
}

/// `weighted`: a normalised weighted sum of the single measures, dimensionless.
///
/// Q_w = sum_m w_m Q_m / sum_m w_m over the measures with w_m > 0. Its gradient has a closed
/// form when every term with w_m > 0 has one (then it is the same weighted sum of theirs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weighted {
    weights: Weights,
    total: f64,
}

impl Weighted {
    /// The combination of `weights`; `None` when they sum to 0.
    pub fn new(weights: Weights) -> Option<Weighted> {
        let total = weights.total();
        (total > 0.0).then_some(Weighted { weights, total })
    }

    /// The terms with a weight above 0, in report order.
    pub fn terms(&self) -> impl Iterator<Item = (BaseMeasure, f64)> + '_ {
        BaseMeasure::ALL
            .into_iter()
            .map(|m| (m, self.weights.of(m)))
            .filter(|&(_, w)| w > 0.0)
    }

    /// Whether every term has a closed-form gradient.
    pub fn has_analytic_gradient(&self) -> bool {
        self.terms().all(|(m, _)| m.has_analytic_gradient())
    }

    /// Whether any term reads the sensed contacts ([`BaseMeasure::reads_contacts`]).
    pub fn reads_contacts(&self) -> bool {
        self.terms().any(|(m, _)| m.reads_contacts())
    }
}

impl QualityMeasure for Weighted {
    fn value(&self, s: &GraspState) -> f64 {
        self.terms().map(|(m, w)| w * m.value(s)).sum::<f64>() / self.total
    }

    fn gradient(&self, s: &GraspState, finger: Finger) -> Option<[f64; 2]> {
        let mut g = [0.0; 2];
        for (m, w) in self.terms() {
            let gm = m.gradient(s, finger)?;
            g[0] += w * gm[0] / self.total;
            g[1] += w * gm[1] / self.total;
        }
        Some(g)
    }
}

/// The measure driving a run: one of the built-ins or a weighted combination.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measure {
    /// A single measure.
    Single(BaseMeasure),
    /// A normalised weighted sum.
    Weighted(Weighted),
}

impl Measure {
    /// The scenario-file and summary name.
    pub fn name(&self) -> &'static str {
        match self {
            Measure::Single(m) => m.name(),
            Measure::Weighted(_) => "weighted",
        }
    }

    /// Whether [`QualityMeasure::gradient`] has a closed form.
    pub fn has_analytic_gradient(&self) -> bool {
        match self {
            Measure::Single(m) => m.has_analytic_gradient(),
            Measure::Weighted(w) => w.has_analytic_gradient(),
        }
    }

    /// Whether the value depends on the sensed contacts ([`BaseMeasure::reads_contacts`]).
    pub fn reads_contacts(&self) -> bool {
        match self {
            Measure::Single(m) => m.reads_contacts(),
            Measure::Weighted(w) => w.reads_contacts(),
        }
    }
}

impl QualityMeasure for Measure {
    fn value(&self, s: &GraspState) -> f64 {
        match self {
            Measure::Single(m) => m.value(s),
            Measure::Weighted(w) => w.value(s),
        }
    }

    fn gradient(&self, s: &GraspState, finger: Finger) -> Option<[f64; 2]> {
        match self {
            Measure::Single(m) => m.gradient(s, finger),
            Measure::Weighted(w) => w.gradient(s, finger),
        }
    }
}
