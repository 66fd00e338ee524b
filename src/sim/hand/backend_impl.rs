//! [`SimHand`] as a backend: the hand's capabilities ([`HandBackend`]) and what only a
//! simulator knows or can do ([`GroundTruth`]).

use super::sim_hand::SimHand;
use crate::backend::{
    BackendError, Disturbance, GroundTruth, GroundTruthContact, HandBackend, ObjectState,
    SafetyError,
};
use crate::hand::{Axis, JointLimits, JointVector};
use crate::sim::actuation::servo::Reference;
use crate::tactile::{Imperfection, Matrix, TactileFrame};

impl HandBackend for SimHand {
    fn name(&self) -> &'static str {
        "sim"
    }

    fn joint_limits(&self) -> JointLimits {
        self.limits
    }

    fn read_joints(&mut self) -> Result<JointVector, BackendError> {
        let mut q = JointVector::ZERO;
        for a in Axis::ALL {
            q.set(a, self.world.joint_angle(a));
        }
        Ok(q)
    }

    fn command_targets(&mut self, targets: &JointVector) -> Result<(), BackendError> {
        if let Some(axis) = Axis::ALL.into_iter().find(|&a| !targets.get(a).is_finite()) {
            return Err(BackendError::Safety(SafetyError::NonFinite { axis }));
        }
        self.commanded = self.limits.clamp(targets);
        Ok(())
    }

    fn read_tactile(&mut self) -> Result<TactileFrame, BackendError> {
        Ok(self.patch.held().clone())
    }

    fn advance(&mut self, dt_s: f64) -> Result<(), BackendError> {
        if !(0.0..=3600.0).contains(&dt_s) {
            return Err(BackendError::Simulation(format!(
                "cannot advance by {dt_s} s"
            )));
        }
        let dt = self.config.physics.dt_s;
        self.owed_s += dt_s;
        let n = ((self.owed_s + 1e-9 * dt) / dt).floor().max(0.0) as u64;
        self.owed_s -= n as f64 * dt;
        for _ in 0..n {
            self.step()
                .map_err(|e| BackendError::Simulation(e.to_string()))?;
        }
        Ok(())
    }

    fn stop(&mut self) -> Result<(), BackendError> {
        let q = self.read_joints()?;
        self.commanded = self.limits.clamp(&q);
        for a in Axis::ALL {
            self.servo[a.index()] = Reference::at(self.commanded.get(a));
        }
        Ok(())
    }

    fn elapsed_s(&self) -> f64 {
        self.steps as f64 * self.config.physics.dt_s
    }
}

impl GroundTruth for SimHand {
    fn object_state(&self) -> Option<ObjectState> {
        Some(self.object_pose())
    }

    fn strongest_imperfection(&self, matrix: Matrix) -> Option<(Imperfection, f64)> {
        self.patch.strongest_imperfection(matrix)
    }

    fn ground_truth_contacts(&self) -> Vec<GroundTruthContact> {
        self.solver_contacts()
            .into_iter()
            .map(|c| GroundTruthContact {
                matrix: c.matrix,
                point_mm: c.point_mm,
                normal: c.normal,
                force_n: c.force_n,
            })
            .collect()
    }

    fn disturb(&mut self, d: Disturbance) -> Result<(), BackendError> {
        let v = match d {
            Disturbance::Impulse { impulse_ns } => impulse_ns,
            Disturbance::Force { force_n, .. } => force_n,
        };
        if v.iter().any(|x| !x.is_finite()) {
            return Err(BackendError::Simulation(
                "a disturbance must be finite".to_owned(),
            ));
        }
        // A push on the fixture lets go of it: the disturbance is meant for the object.
        if !self.released {
            self.release_object();
        }
        let vec = self.world.units.si(v);
        let body = self
            .world
            .pw
            .bodies
            .get_mut(self.world.object_body)
            .ok_or_else(|| BackendError::Simulation("the object body is gone".to_owned()))?;
        match d {
            Disturbance::Impulse { .. } => body.apply_impulse(vec, true),
            Disturbance::Force { duration_s, .. } => {
                if !(duration_s.is_finite() && duration_s >= 0.0) {
                    return Err(BackendError::Simulation(format!(
                        "force duration {duration_s} s is invalid"
                    )));
                }
                body.reset_forces(true);
                body.add_force(vec, true);
                let n = (duration_s / self.config.physics.dt_s).round() as u64;
                self.force_until_step = Some(self.steps + n);
            }
        }
        Ok(())
    }
}
