//! SDH2 axes and the single mapping table between SDH axes, the paper's joints and pads.
//!
//! SDH axis numbering (fact sheet section 4.1): 0 = shared base rotation of SDH fingers 0 and 2
//! (mirrored), 1/2 = SDH finger 0 proximal/distal, 3/4 = thumb proximal/distal,
//! 5/6 = SDH finger 2 proximal/distal.
//!
//! The paper's finger f1 is SDH finger 0 (theta2 = axis 1, theta3 = axis 2) and f2 is SDH
//! finger 2 (theta5 = axis 5, theta6 = axis 6). A pad's tactile matrix is `tactile::Matrix::of`.

use std::fmt;

/// Number of actuated SDH2 axes.
pub const NUM_AXES: usize = 7;

/// One actuated SDH2 axis, numbered as the firmware numbers it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Axis {
    /// Axis 0: base rotation shared (mirrored) by SDH fingers 0 and 2.
    Base = 0,
    /// Axis 1: SDH finger 0 proximal (the paper's theta2).
    F1Proximal = 1,
    /// Axis 2: SDH finger 0 distal (the paper's theta3).
    F1Distal = 2,
    /// Axis 3: thumb proximal.
    ThumbProximal = 3,
    /// Axis 4: thumb distal.
    ThumbDistal = 4,
    /// Axis 5: SDH finger 2 proximal (the paper's theta5).
    F2Proximal = 5,
    /// Axis 6: SDH finger 2 distal (the paper's theta6).
    F2Distal = 6,
}

impl Axis {
    /// All axes in firmware order.
    pub const ALL: [Axis; NUM_AXES] = [
        Axis::Base,
        Axis::F1Proximal,
        Axis::F1Distal,
        Axis::ThumbProximal,
        Axis::ThumbDistal,
        Axis::F2Proximal,
        Axis::F2Distal,
    ];

    /// Firmware index of the axis.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Human-readable name.
    pub const fn name(self) -> &'static str {
        match self {
            Axis::Base => "base",
            Axis::F1Proximal => "f1_proximal",
            Axis::F1Distal => "f1_distal",
            Axis::ThumbProximal => "thumb_proximal",
            Axis::ThumbDistal => "thumb_distal",
            Axis::F2Proximal => "f2_proximal",
            Axis::F2Distal => "f2_distal",
        }
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "axis {} ({})", self.index(), self.name())
    }
}

/// A value per actuated axis, indexed by [`Axis`]. Angles are radians unless a name says `deg`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointVector(pub [f64; NUM_AXES]);

impl JointVector {
    /// All zeros.
    pub const ZERO: JointVector = JointVector([0.0; NUM_AXES]);

    /// From degrees, firmware order.
    pub fn from_deg(deg: [f64; NUM_AXES]) -> Self {
        JointVector(deg.map(f64::to_radians))
    }

    /// To degrees, firmware order.
    pub fn to_deg(&self) -> [f64; NUM_AXES] {
        self.0.map(f64::to_degrees)
    }

    /// Value of one axis.
    pub fn get(&self, axis: Axis) -> f64 {
        self.0[axis.index()]
    }

    /// Set one axis.
    pub fn set(&mut self, axis: Axis, value: f64) {
        self.0[axis.index()] = value;
    }

    /// The four joints of the paper's planar problem.
    pub fn planar(&self) -> PlanarJoints {
        PlanarJoints([
            self.get(Axis::F1Proximal),
            self.get(Axis::F1Distal),
            self.get(Axis::F2Proximal),
            self.get(Axis::F2Distal),
        ])
    }

    /// Replace the four planar joints, leaving base and thumb as they are.
    pub fn with_planar(mut self, q: PlanarJoints) -> Self {
        for (j, axis) in PlanarJoint::ALL.iter().map(|j| (j, j.axis())) {
            self.set(axis, q.get(*j));
        }
        self
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
}

/// The paper's four joints: theta2, theta3 (f1) and theta5, theta6 (f2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanarJoint {
    /// f1 proximal.
    Theta2 = 0,
    /// f1 distal.
    Theta3 = 1,
    /// f2 proximal.
    Theta5 = 2,
    /// f2 distal.
    Theta6 = 3,
}

impl PlanarJoint {
    /// All four in the paper's order.
    pub const ALL: [PlanarJoint; 4] = [
        PlanarJoint::Theta2,
        PlanarJoint::Theta3,
        PlanarJoint::Theta5,
        PlanarJoint::Theta6,
    ];

    /// The SDH axis that drives this joint.
    pub const fn axis(self) -> Axis {
        match self {
            PlanarJoint::Theta2 => Axis::F1Proximal,
            PlanarJoint::Theta3 => Axis::F1Distal,
            PlanarJoint::Theta5 => Axis::F2Proximal,
            PlanarJoint::Theta6 => Axis::F2Distal,
        }
    }

    /// The paper's name.
    pub const fn name(self) -> &'static str {
        match self {
            PlanarJoint::Theta2 => "theta2",
            PlanarJoint::Theta3 => "theta3",
            PlanarJoint::Theta5 => "theta5",
            PlanarJoint::Theta6 => "theta6",
        }
    }
}

/// [theta2, theta3, theta5, theta6] in radians.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanarJoints(pub [f64; 4]);

impl PlanarJoints {
    /// From degrees [theta2, theta3, theta5, theta6].
    pub fn from_deg(deg: [f64; 4]) -> Self {
        PlanarJoints(deg.map(f64::to_radians))
    }

    /// To degrees.
    pub fn to_deg(&self) -> [f64; 4] {
        self.0.map(f64::to_degrees)
    }

    /// One joint.
    pub fn get(&self, j: PlanarJoint) -> f64 {
        self.0[j as usize]
    }

    /// (proximal, distal) of one finger.
    pub fn finger(&self, finger: Finger) -> (f64, f64) {
        match finger {
            Finger::F1 => (self.0[0], self.0[1]),
            Finger::F2 => (self.0[2], self.0[3]),
        }
    }

    /// Replace (proximal, distal) of one finger.
    pub fn set_finger(&mut self, finger: Finger, prox: f64, dist: f64) {
        match finger {
            Finger::F1 => {
                self.0[0] = prox;
                self.0[1] = dist;
            }
            Finger::F2 => {
                self.0[2] = prox;
                self.0[3] = dist;
            }
        }
    }
}

/// One of the paper's two opposed fingers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Finger {
    /// f1: SDH finger 0, base frame at the world origin.
    F1,
    /// f2: SDH finger 2, base at (66, 0), mirrored about x = 33.
    F2,
}

impl Finger {
    /// Both fingers.
    pub const BOTH: [Finger; 2] = [Finger::F1, Finger::F2];

    /// The other finger.
    pub const fn other(self) -> Finger {
        match self {
            Finger::F1 => Finger::F2,
            Finger::F2 => Finger::F1,
        }
    }

    /// Index 0 for f1, 1 for f2.
    pub const fn index(self) -> usize {
        match self {
            Finger::F1 => 0,
            Finger::F2 => 1,
        }
    }

    /// SDH finger number (0 = f1, 2 = f2; 1 is the thumb).
    pub const fn sdh_finger(self) -> usize {
        match self {
            Finger::F1 => 0,
            Finger::F2 => 2,
        }
    }

    /// (proximal, distal) SDH axes of this finger.
    pub const fn axes(self) -> (Axis, Axis) {
        match self {
            Finger::F1 => (Axis::F1Proximal, Axis::F1Distal),
            Finger::F2 => (Axis::F2Proximal, Axis::F2Distal),
        }
    }

    /// Name as the paper writes it.
    pub const fn name(self) -> &'static str {
        match self {
            Finger::F1 => "f1",
            Finger::F2 => "f2",
        }
    }
}

impl fmt::Display for Finger {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which pad of a finger.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PadPart {
    /// The proximal link's pad (6 x 14).
    Proximal = 0,
    /// The fingertip pad (6 x 13 with the factory mask).
    Distal = 1,
}

/// Position limits per axis, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower limits.
    pub lower: JointVector,
    /// Upper limits.
    pub upper: JointVector,
}

impl JointLimits {
    /// The SDHLibrary limits (fact sheet 4.4): axis 0 in [0, 90] deg, all others [-90, 90] deg.
    pub fn sdh2() -> Self {
        JointLimits {
            lower: JointVector::from_deg([0.0, -90.0, -90.0, -90.0, -90.0, -90.0, -90.0]),
            upper: JointVector::from_deg([90.0; NUM_AXES]),
        }
    }

    /// True when `q` lies inside the limits on every axis (with a tolerance in radians).
    pub fn contains(&self, q: &JointVector, tol: f64) -> bool {
        Axis::ALL.iter().all(|&a| {
            let v = q.get(a);
            v >= self.lower.get(a) - tol && v <= self.upper.get(a) + tol
        })
    }

    /// Clamp every axis into the limits. Callers must reject non-finite entries first.
    pub fn clamp(&self, q: &JointVector) -> JointVector {
        let mut out = *q;
        for a in Axis::ALL {
            out.set(a, q.get(a).clamp(self.lower.get(a), self.upper.get(a)));
        }
        out
    }

    /// Planar limits of the four paper joints.
    pub fn planar(&self) -> (PlanarJoints, PlanarJoints) {
        (self.lower.planar(), self.upper.planar())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_round_trip_keeps_base_and_thumb() {
        let q = JointVector::from_deg([90.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let p = q.planar();
        assert_eq!(p.to_deg().map(|v| v.round()), [1.0, 2.0, 5.0, 6.0]);
        let q2 = JointVector::ZERO.with_planar(p);
        assert_eq!(q2.get(Axis::ThumbProximal), 0.0);
        assert_eq!(q2.get(Axis::F2Distal), q.get(Axis::F2Distal));
    }
}
