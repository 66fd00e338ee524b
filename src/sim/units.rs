//! The length unit of a hand world in rapier, and the conversions at its edge (everything
//! outside `sim::world` is mm, N, N*m and f64). Every hand world is in millimetres, at the
//! scale parry's f32 tolerances suit: its queries on a 20-60 mm object in metres are off by
//! up to millimetres (a ray cast from inside a hull, `sim::pads::query` tests). The pinch
//! bench's own scene is in metres, as MuJoCo's.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rapier3d::prelude::*;

/// The length unit of one world (mass in kg and time in s always), as millimetres per unit
/// (so that a world in metres converts exactly as a plain `/ 1000.0`, `* 1000.0` would).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Units {
    mm_per_unit: f64,
}

impl Units {
    /// Metres (the pinch bench's world, and the pads' tests).
    pub const METRES: Units = Units {
        mm_per_unit: 1000.0,
    };
    /// Millimetres.
    pub const MILLIMETRES: Units = Units { mm_per_unit: 1.0 };

    /// Length units per metre.
    pub fn per_m(self) -> f64 {
        1000.0 / self.mm_per_unit
    }

    /// A length, mm -> units.
    pub fn length(self, mm: f64) -> f32 {
        (mm / self.mm_per_unit) as f32
    }

    /// A length, units -> mm.
    pub fn length_mm(self, length: f32) -> f64 {
        f64::from(length) * self.mm_per_unit
    }

    /// A point, mm -> units.
    pub fn point(self, p_mm: [f64; 3]) -> Vector {
        let p = p_mm.map(|x| x / self.mm_per_unit);
        Vector::new(p[0] as f32, p[1] as f32, p[2] as f32)
    }

    /// A point or velocity, units -> mm (mm/s).
    pub fn mm(self, v: Vector) -> [f64; 3] {
        [v.x, v.y, v.z].map(|x| self.length_mm(x))
    }

    /// A vector measured in metres (m/s^2, N, N*s) -> units.
    pub fn si(self, v: [f64; 3]) -> Vector {
        let v = v.map(|x| x * self.per_m());
        Vector::new(v[0] as f32, v[1] as f32, v[2] as f32)
    }

    /// A torque or a rotational stiffness (N*m, N*m/rad, N*m*s/rad) -> units.
    pub fn torque(self, nm: f64) -> f32 {
        (nm * self.per_m() * self.per_m()) as f32
    }

    /// A moment of inertia, kg*m^2 -> units.
    pub fn inertia(self, kg_m2: f64) -> f32 {
        self.torque(kg_m2)
    }

    /// A pose, mm -> units.
    pub fn pose(self, iso_mm: &Isometry3<f64>) -> Pose {
        let t = iso_mm.translation.vector / self.mm_per_unit;
        let q = iso_mm.rotation.quaternion();
        Pose::from_parts(
            Vector::new(t.x as f32, t.y as f32, t.z as f32),
            Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
        )
    }

    /// A pose, units -> mm.
    pub fn iso_mm(self, p: &Pose) -> Isometry3<f64> {
        let [x, y, z] = self.mm(p.translation);
        let q = p.rotation;
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                f64::from(q.w),
                f64::from(q.x),
                f64::from(q.y),
                f64::from(q.z),
            )),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_round_trip_in_both_units() {
        let iso = Isometry3::from_parts(
            Translation3::new(12.5, -3.0, 140.0),
            UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1),
        );
        for u in [Units::METRES, Units::MILLIMETRES] {
            let back = u.iso_mm(&u.pose(&iso));
            assert!((back.translation.vector - iso.translation.vector).norm() < 1e-4);
            assert!(back.rotation.angle_to(&iso.rotation) < 1e-6);
            // f32 inside: a mm in metres is 0.001 rounded to 24 bits.
            let p = u.mm(u.point([1.0, 2.0, 3.0]));
            assert!(
                p.iter()
                    .zip([1.0, 2.0, 3.0])
                    .all(|(a, b)| (a - b).abs() < 1e-6)
            );
        }
        assert_eq!(Units::METRES.length(1000.0), 1.0);
        assert_eq!(Units::MILLIMETRES.si([0.0, 0.0, -9.81]).z, -9810.0);
        assert_eq!(Units::MILLIMETRES.torque(2.0), 2.0e6);
    }
}
