//! The reference an SDH2 axis servo tracks: a trapezoidal velocity profile toward the
//! commanded angle (accelerate at most `a_max`, cruise at most `v_max`, brake so as to stop on
//! the target). Pure math; the servo itself is the rapier joint motor that follows it.

/// Position and velocity of one axis's servo reference.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// Angle, rad.
    pub pos_rad: f64,
    /// Velocity, rad/s.
    pub vel_rad_s: f64,
}

impl Reference {
    /// At rest at `pos_rad`.
    pub fn at(pos_rad: f64) -> Self {
        Reference {
            pos_rad,
            vel_rad_s: 0.0,
        }
    }

    /// Advance by `dt_s` toward `target_rad` with speed at most `v_max` (rad/s) and
    /// acceleration at most `a_max` (rad/s^2). Lands exactly on the target and stops there
    /// when the remaining distance is within one step.
    pub fn step(&mut self, target_rad: f64, v_max: f64, a_max: f64, dt_s: f64) {
        let err = target_rad - self.pos_rad;
        let dv = a_max * dt_s;
        // The speed from which braking at a_max stops on the target (discrete-time safe).
        let brake = (2.0 * a_max * err.abs()).sqrt() - 0.5 * dv;
        let want = err.signum() * brake.max(0.0).min(v_max);
        let vel = self.vel_rad_s + (want - self.vel_rad_s).clamp(-dv, dv);
        let next = self.pos_rad + vel * dt_s;
        if err == 0.0 || (target_rad - next) * err <= 0.0 || err.abs() <= dv * dt_s {
            *self = Reference::at(target_rad);
        } else {
            self.pos_rad = next;
            self.vel_rad_s = vel;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Time-optimal duration of a rest-to-rest move of `d` with limits `v`, `a`.
    fn optimal_s(d: f64, v: f64, a: f64) -> f64 {
        if d <= v * v / a {
            2.0 * (d / a).sqrt()
        } else {
            d / v + v / a
        }
    }

    #[test]
    fn a_three_degree_move_takes_the_triangle_profile_time() {
        let (v, a, dt) = (100f64.to_radians(), 400f64.to_radians(), 0.002);
        let d = 3f64.to_radians();
        let mut r = Reference::at(0.0);
        let mut n = 0;
        while r != Reference::at(d) && n < 10_000 {
            r.step(d, v, a, dt);
            n += 1;
        }
        let t = n as f64 * dt;
        // Triangle profile: 2 * sqrt(3 / 400) s = 0.173 s; discrete braking adds a few steps.
        assert!((t - 0.1732).abs() < 0.02, "took {t} s");
    }

    proptest! {
        #[test]
        fn moves_end_on_target_within_limits_and_near_optimal_time(
            start in -1.5f64..1.5, target in -1.5f64..1.5,
            v in 0.5f64..3.0, a in 2.0f64..100.0,
        ) {
            let dt = 0.002;
            let mut r = Reference::at(start);
            let bound = optimal_s((target - start).abs(), v, a) * 1.2 + 0.05;
            let mut t = 0.0;
            let mut last_v = 0.0;
            while r != Reference::at(target) {
                r.step(target, v, a, dt);
                t += dt;
                prop_assert!(r.vel_rad_s.abs() <= v + 1e-12);
                prop_assert!((r.vel_rad_s - last_v).abs() <= a * dt + 1e-9 || r.vel_rad_s == 0.0);
                // Never beyond the target.
                prop_assert!((r.pos_rad - start) * (target - start).signum()
                    <= (target - start).abs() + 1e-12);
                last_v = r.vel_rad_s;
                prop_assert!(t <= bound, "{t} s > {bound} s");
            }
        }
    }
}
