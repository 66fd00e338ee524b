//! One SDH2 axis as a geared servo drive: a joint with its own inertia, a PI position
//! controller with velocity feedback tracking the trapezoidal [`Reference`], its torque
//! saturated at the current limit, and the load the fingers feel (contacts, gravity) as an
//! external torque. Pure math; the world turns the angles into kinematic link poses.
//!
//! Why a drive of its own rather than a rapier multibody: the SDH2's axes are stiff, highly
//! geared servos. Their encoders report what the gears do, and the coupling between the
//! links' inertias is far below what the servo rejects, so each axis is one scalar dof with
//! the diagonal of the fingers' mass matrix as its inertia. The compliance of a grasp is in
//! the fingertip pads (the simulator's compliant layer, `sim::pads`), whose stiffness the
//! drive takes with the load. The external torque is taken from the previous physics step's
//! contacts.

use super::servo::Reference;

/// The parameters of one axis drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DriveParams {
    /// Inertia about the joint axis (links and pads downstream), kg*m^2.
    pub inertia_kg_m2: f64,
    /// Torque per radian of position error, N*m/rad.
    pub stiffness_nm_per_rad: f64,
    /// Torque per rad/s of velocity error, N*m*s/rad.
    pub damping_nm_s_per_rad: f64,
    /// Largest motor torque (current-limited), N*m.
    pub max_torque_nm: f64,
    /// Integral gain: the integral of the error, times this, offsets the target, 1/s.
    pub integral_per_s: f64,
    /// Joint limits, rad.
    pub limits_rad: [f64; 2],
}

/// The load on one axis over a physics step: the torque measured at the angle `at_rad` (the
/// pose rapier last solved) and how fast it grows as the joint moves away from there (the
/// pads' springs seen through the joint's lever), so that the drive meets a contact
/// implicitly instead of one step late.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Load {
    /// Torque in the joint's positive sense, N*m.
    pub torque_nm: f64,
    /// d(torque)/d(angle) with the sign removed: the torque falls by this per radian the
    /// joint moves in its positive sense, N*m/rad (0 for a load that does not depend on the
    /// angle, such as weight).
    pub stiffness_nm_per_rad: f64,
    /// Angle at which `torque_nm` was measured, rad.
    pub at_rad: f64,
}

#[cfg(test)]
impl Load {
    /// A constant torque.
    pub fn constant(torque_nm: f64) -> Load {
        Load {
            torque_nm,
            ..Load::default()
        }
    }
}

/// The state of one axis drive.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Drive {
    /// Angle, rad.
    pub q_rad: f64,
    /// Velocity, rad/s.
    pub qd_rad_s: f64,
    /// Integral action, as a target offset, rad.
    pub integral_rad: f64,
    /// Motor torque of the last step, N*m.
    pub torque_nm: f64,
}

impl Drive {
    /// At rest at `q_rad`.
    pub fn at(q_rad: f64) -> Self {
        Drive {
            q_rad,
            ..Drive::default()
        }
    }

    /// Advance by `dt_s` tracking `reference` under the external torque `external_nm`
    /// (the load on the joint, in the joint's positive sense).
    ///
    /// The controller's linear part is integrated implicitly (backward Euler on the
    /// velocity, the position from the new velocity), so stiff gains are stable at any step;
    /// when the torque it asks for exceeds the limit the motor gives exactly the limit and
    /// the joint accelerates under that, the load and the damping `-d v`, taken as passive
    /// drag of the gear train that stays when the current saturates (an assumption: no data
    /// sheet splits the damping between servo and gears, so all of it is kept). Without it a
    /// saturated axis is an undamped mass on the pads' springs and two fingers squeezing at
    /// their limits shuttle the object about; with it a back-driven axis resists with its
    /// limit plus `d |v|`, and a saturated axis moves at most at limit / d (75 deg/s for a
    /// proximal axis at 0.5 A). At a joint limit the joint stops.
    pub fn step(&mut self, p: &DriveParams, reference: Reference, load: Load, dt_s: f64) {
        let (k, d, j, h) = (
            p.stiffness_nm_per_rad,
            p.damping_nm_s_per_rad,
            p.inertia_kg_m2,
            dt_s,
        );
        // The integral alone never asks for more than the current-limited torque.
        let bound = p.max_torque_nm / k;
        let err = reference.pos_rad - self.q_rad;
        self.integral_rad = (self.integral_rad + p.integral_per_s * err * h).clamp(-bound, bound);
        let target = reference.pos_rad + self.integral_rad;
        // The load at the new angle: ext = ext0 - ks (q' - q0), q' = q + h v'.
        let ks = load.stiffness_nm_per_rad;
        let external_nm = load.torque_nm - ks * (self.q_rad - load.at_rad);
        // Unsaturated: j (v' - v) = h (k (target - q - h v') + d (vr - v') + ext - ks h v').
        let v = (j * self.qd_rad_s
            + h * (k * (target - self.q_rad) + d * reference.vel_rad_s + external_nm))
            / (j + h * d + h * h * (k + ks));
        let torque = k * (target - self.q_rad - h * v) + d * (reference.vel_rad_s - v);
        let (v, torque) = if torque.abs() > p.max_torque_nm {
            let t = torque.clamp(-p.max_torque_nm, p.max_torque_nm);
            // Saturated: j (v' - v) = h (t - d v' + ext - ks h v').
            (
                (j * self.qd_rad_s + h * (t + external_nm)) / (j + h * d + h * h * ks),
                t,
            )
        } else {
            (v, torque)
        };
        self.torque_nm = torque;
        let q = self.q_rad + h * v;
        let [lo, hi] = p.limits_rad;
        if q < lo || q > hi {
            self.q_rad = q.clamp(lo, hi);
            self.qd_rad_s = 0.0;
        } else {
            self.q_rad = q;
            self.qd_rad_s = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SDH2 proximal servo as shipped, at the ROS driver's 0.5 A, on a proximal
    /// inertia of the right order (f1's links about their proximal axis).
    fn proximal() -> DriveParams {
        DriveParams {
            inertia_kg_m2: 1.0e-3,
            stiffness_nm_per_rad: 150.0,
            damping_nm_s_per_rad: 0.8,
            max_torque_nm: 1.05,
            integral_per_s: 20.0,
            limits_rad: [-1.57, 1.57],
        }
    }

    fn run(d: &mut Drive, p: &DriveParams, target: f64, ext: f64, seconds: f64) -> f64 {
        let dt = 0.0005;
        let mut r = Reference::at(d.q_rad);
        let mut t_in = f64::NAN;
        let n = (seconds / dt).round() as usize;
        for i in 0..n {
            r.step(target, 100f64.to_radians(), 400f64.to_radians(), dt);
            d.step(p, r, Load::constant(ext), dt);
            let within = (d.q_rad - target).abs() < 0.2f64.to_radians();
            if within && t_in.is_nan() {
                t_in = i as f64 * dt;
            } else if !within {
                t_in = f64::NAN;
            }
        }
        t_in
    }

    #[test]
    fn a_free_move_settles_on_its_target_within_the_sdh2_figures() {
        let p = proximal();
        let mut d = Drive::at(0.0);
        let t = run(&mut d, &p, 5f64.to_radians(), 0.0, 1.0);
        // Triangle profile of 5 deg at 400 deg/s^2: 0.224 s; in 0.2 deg and staying there
        // by 0.3 s.
        assert!(t <= 0.3, "settled after {t} s");
        assert!((d.q_rad - 5f64.to_radians()).abs() < 1e-4);
    }

    #[test]
    fn a_steady_load_is_rejected_by_the_integral() {
        let p = proximal();
        let mut d = Drive::at(0.0);
        run(&mut d, &p, 0.0, 0.3, 1.0);
        assert!(d.q_rad.abs() < 1e-4, "error {} rad under 0.3 N*m", d.q_rad);
        assert!((d.torque_nm + 0.3).abs() < 1e-3);
    }

    #[test]
    fn a_load_beyond_the_current_limit_back_drives_the_joint() {
        let p = proximal();
        let mut d = Drive::at(0.0);
        run(&mut d, &p, 0.0, -1.2, 0.2);
        assert!(d.torque_nm == p.max_torque_nm, "torque {}", d.torque_nm);
        // Driven back at the speed where the damping takes the 0.15 N*m excess:
        // (1.05 - 1.2) / 0.8 = -0.1875 rad/s (time constant j / d = 1.25 ms).
        assert!((d.qd_rad_s + 0.1875).abs() < 1e-6, "speed {}", d.qd_rad_s);
        // And on to its joint limit, the motor still pushing with its limit.
        run(&mut d, &p, 0.0, -1.2, 10.0);
        assert!(d.torque_nm == p.max_torque_nm, "torque {}", d.torque_nm);
        assert_eq!(d.q_rad, p.limits_rad[0]);
    }

    #[test]
    fn stiff_gains_stay_stable_at_a_coarse_step() {
        let p = DriveParams {
            inertia_kg_m2: 1e-5,
            ..proximal()
        };
        let mut d = Drive::at(0.0);
        let mut r = Reference::at(0.0);
        for _ in 0..2000 {
            r.step(0.3, 1.7, 7.0, 0.002);
            d.step(&p, r, Load::constant(0.0), 0.002);
            assert!(d.q_rad.is_finite() && d.q_rad.abs() < 0.4);
        }
        assert!((d.q_rad - 0.3).abs() < 1e-3);
    }

    #[test]
    fn joints_stop_at_their_limits() {
        let p = DriveParams {
            limits_rad: [-0.1, 0.1],
            ..proximal()
        };
        let mut d = Drive::at(0.0);
        run(&mut d, &p, 0.5, 0.0, 1.0);
        assert_eq!(d.q_rad, 0.1);
        assert_eq!(d.qd_rad_s, 0.0);
    }

    /// A drive commanded deep into a stiff contact (a wall at 0 rad, 3000 N*m/rad: a bottomed
    /// pad seen through a 0.12 m lever), its load measured once per physics step of `dt` and
    /// held over its 4 substeps, as the world does. Returns the last 0.2 s's angle range.
    fn press_wall(with_stiffness: bool, dt: f64) -> (f64, f64) {
        let p = proximal();
        let wall = 3000.0;
        let mut d = Drive::at(-0.05);
        let mut r = Reference::at(-0.05);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let steps = (2.0 / dt).round() as usize;
        for i in 0..steps {
            let touching = d.q_rad > 0.0;
            let load = Load {
                torque_nm: if touching { -wall * d.q_rad } else { 0.0 },
                stiffness_nm_per_rad: if touching && with_stiffness {
                    wall
                } else {
                    0.0
                },
                at_rad: d.q_rad,
            };
            for _ in 0..4 {
                r.step(0.3, 1.7, 7.0, dt / 4.0);
                d.step(&p, r, load, dt / 4.0);
            }
            if i as f64 * dt >= 1.8 {
                lo = lo.min(d.q_rad);
                hi = hi.max(d.q_rad);
            }
        }
        (lo, hi)
    }

    #[test]
    fn a_stiff_contact_met_implicitly_holds_still_at_the_current_limited_force() {
        // Rest where the wall's torque balances the motor's limit: 1.05 / 3000 rad; at the
        // scenarios' 5 ms step and at a finer 2 ms one.
        let rest = proximal().max_torque_nm / 3000.0;
        for dt in [0.005, 0.002] {
            let (lo, hi) = press_wall(true, dt);
            assert!(
                (lo - rest).abs() < 1e-5 && (hi - rest).abs() < 1e-5,
                "dt {dt}: {lo}..{hi}, rest {rest}"
            );
            // The same load held one step late, as a constant, does not settle: the joint
            // bounces off the wall (why the world passes the pads' stiffness with the load).
            let (lo, hi) = press_wall(false, dt);
            assert!(hi - lo > 10.0 * rest, "dt {dt}: {lo}..{hi}");
        }
    }

    /// A joint pushing at its current limit into a soft spring (a pad seen through the lever,
    /// 30 N*m/rad, its torque read afresh every step), released 0.02 rad from where the
    /// spring balances the limit: the swing rings down. When the limit also cut the damping,
    /// the axis was an undamped mass on the spring and kept swinging at full amplitude (two
    /// saturated fingers then shuttled a held object about).
    #[test]
    fn a_saturated_axis_keeps_its_damping() {
        let p = proximal();
        let spring = 30.0;
        let rest = p.max_torque_nm / spring;
        let mut d = Drive::at(rest + 0.02);
        let r = Reference::at(1.0);
        let dt = 0.0005;
        let mut swing: f64 = 0.0;
        for i in 0..2000 {
            d.step(&p, r, Load::constant(-spring * d.q_rad), dt);
            assert_eq!(d.torque_nm, p.max_torque_nm, "left the limit at step {i}");
            if i >= 1000 {
                swing = swing.max((d.q_rad - rest).abs());
            }
        }
        // Damping ratio d / (2 sqrt(spring j)) = 2.3: gone within the first 0.5 s.
        assert!(swing < 1e-6, "still swinging {swing} rad after 0.5 s");
    }
}
