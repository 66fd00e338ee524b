//! The bridge from the run loop to a rerun recording: one observer that forwards ticks and
//! steps, and the scene description of a scenario.

use crate::controller::StepRecord;
use crate::record::mcap::{McapExportError, McapRecorder};
use crate::record::{ObjectVisual, RecordError, Recorder, SceneSetup, TickSample};
use crate::runner::{RunObserver, TickInfo};
use crate::scenario::Scenario;
use crate::sim::{ObjectShape, two_curvature_points_mm};
use std::path::PathBuf;

/// Where the hand model lives.
pub fn urdf_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join("sdh2.urdf")
}

/// The object's drawable geometry (none for a mesh shape that was not loaded).
pub fn object_visual(shape: &ObjectShape) -> Option<ObjectVisual> {
    Some(match *shape {
        ObjectShape::Cylinder {
            radius_mm,
            length_mm,
        } => ObjectVisual::Cylinder {
            radius_mm,
            length_mm,
            axis: [0.0, 1.0, 0.0],
        },
        ObjectShape::Ellipsoid { semi_axes_mm, .. } => ObjectVisual::Ellipsoid { semi_axes_mm },
        ObjectShape::TwoCurvature {
            radius_a_mm,
            radius_b_mm,
            center_distance_mm,
            length_mm,
            facet_deg,
        } => ObjectVisual::ConvexHull {
            points_mm: two_curvature_points_mm(
                radius_a_mm,
                radius_b_mm,
                center_distance_mm,
                length_mm,
                facet_deg,
            ),
        },
        ObjectShape::Sphere { radius_mm } => ObjectVisual::Sphere { radius_mm },
        ObjectShape::Box { size_mm } => ObjectVisual::Box {
            half_sizes_mm: size_mm.map(|s| 0.5 * s),
        },
        // The mesh as it is (the collider is its hull or its convex pieces).
        ObjectShape::Mesh { ref loaded, .. } => {
            let m = loaded.get()?;
            ObjectVisual::Mesh {
                vertices_mm: m.vertices_mm.clone(),
                triangles: m.triangles.clone(),
            }
        }
    })
}

/// The static scene of `scenario`.
pub fn scene(scenario: &Scenario) -> SceneSetup {
    SceneSetup {
        urdf_path: urdf_path(),
        object: object_visual(&scenario.world.object.shape),
        friction_coefficient: scenario.controller.mu,
        gravity_m_s2: scenario.world.gravity_m_s2,
    }
}

/// Forwards a run to a recorder; keeps the first recording error (the run goes on, the error
/// is reported at the end).
pub struct RecordingObserver<'a> {
    recorder: &'a mut Recorder,
    /// The first error, if any.
    pub error: Option<RecordError>,
}

impl<'a> RecordingObserver<'a> {
    /// Observe into `recorder`.
    pub fn new(recorder: &'a mut Recorder) -> Self {
        RecordingObserver {
            recorder,
            error: None,
        }
    }

    fn keep(&mut self, r: Result<(), RecordError>) {
        if let (Err(e), None) = (r, &self.error) {
            self.error = Some(e);
        }
    }
}

impl RunObserver for RecordingObserver<'_> {
    fn on_tick(&mut self, t: &TickInfo<'_>) {
        let sample = TickSample {
            sim_time_s: t.time_s,
            joints: *t.joints,
            targets: *t.targets,
            frame: t.frame,
            pads: t.pads,
            object: t.object,
            solver_contacts: t.ground_truth,
        };
        let r = self.recorder.log_tick(&sample);
        self.keep(r);
    }

    fn on_step(&mut self, step: &StepRecord) {
        let r = self.recorder.log_step(step);
        self.keep(r);
    }
}

/// Forwards a run to an MCAP export; keeps the first error (the run goes on, the error is
/// reported at the end).
pub struct McapObserver<'a> {
    recorder: &'a mut McapRecorder,
    /// The first error, if any.
    pub error: Option<McapExportError>,
}

impl<'a> McapObserver<'a> {
    /// Observe into `recorder`.
    pub fn new(recorder: &'a mut McapRecorder) -> Self {
        McapObserver {
            recorder,
            error: None,
        }
    }
}

impl RunObserver for McapObserver<'_> {
    fn on_tick(&mut self, t: &TickInfo<'_>) {
        if self.error.is_some() {
            return;
        }
        let sample = TickSample {
            sim_time_s: t.time_s,
            joints: *t.joints,
            targets: *t.targets,
            frame: t.frame,
            pads: t.pads,
            object: t.object,
            solver_contacts: t.ground_truth,
        };
        if let Err(e) = self.recorder.log_tick(&sample) {
            self.error = Some(e);
        }
    }

    fn on_step(&mut self, step: &StepRecord) {
        self.recorder.log_step(step);
    }
}
