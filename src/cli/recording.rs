//! The bridge from the run loop to a rerun recording: one observer that forwards ticks and
//! steps, and the scene description of a scenario.

use crate::controller::StepRecord;
use crate::record::mcap::{McapExportError, McapRecorder};
use crate::record::{
    DEFAULT_CONNECT_URL, ObjectVisual, RecordError, Recorder, RerunSink, SceneSetup, TickSample,
};
use crate::runner::{RunObserver, TickInfo};
use crate::scenario::Scenario;
use crate::sim::{ObjectShape, two_curvature_points_mm};
use std::path::PathBuf;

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
        urdf_path: crate::model::urdf_path(),
        object: object_visual(&scenario.world.object.shape),
        friction_coefficient: scenario.controller.mu,
        gravity_m_s2: scenario.world.gravity_m_s2,
    }
}

/// The first error of a sink that a run keeps feeding: the run goes on, and the error is
/// reported once at the end.
#[derive(Debug)]
pub struct FirstError<E>(Option<E>);

impl<E> Default for FirstError<E> {
    fn default() -> Self {
        FirstError(None)
    }
}

impl<E> FirstError<E> {
    /// Keep `r`'s error unless an earlier one is kept.
    pub fn keep(&mut self, r: Result<(), E>) {
        if let (Err(e), None) = (r, &self.0) {
            self.0 = Some(e);
        }
    }

    /// An error was kept.
    pub fn is_set(&self) -> bool {
        self.0.is_some()
    }

    /// The kept error.
    pub fn into_inner(self) -> Option<E> {
        self.0
    }
}

/// A run's tick as the recorders take it.
fn tick_sample<'a>(t: &TickInfo<'a>) -> TickSample<'a> {
    TickSample {
        sim_time_s: t.time_s,
        joints: *t.joints,
        targets: *t.targets,
        frame: t.frame,
        pads: t.pads,
        object: t.object,
        solver_contacts: t.ground_truth,
    }
}

/// Forwards a run to a recorder; keeps the first recording error and logs on after it.
pub struct RecordingObserver<'a> {
    recorder: &'a mut Recorder,
    /// The first error, if any.
    pub error: FirstError<RecordError>,
}

impl<'a> RecordingObserver<'a> {
    /// Observe into `recorder`.
    pub fn new(recorder: &'a mut Recorder) -> Self {
        RecordingObserver {
            recorder,
            error: FirstError::default(),
        }
    }
}

impl RunObserver for RecordingObserver<'_> {
    fn on_tick(&mut self, t: &TickInfo<'_>) {
        self.error.keep(self.recorder.log_tick(&tick_sample(t)));
    }

    fn on_step(&mut self, step: &StepRecord) {
        self.error.keep(self.recorder.log_step(step));
    }
}

/// Forwards a run to an MCAP export; keeps the first error and writes nothing after it.
pub struct McapObserver<'a> {
    recorder: &'a mut McapRecorder,
    /// The first error, if any.
    pub error: FirstError<McapExportError>,
}

impl<'a> McapObserver<'a> {
    /// Observe into `recorder`.
    pub fn new(recorder: &'a mut McapRecorder) -> Self {
        McapObserver {
            recorder,
            error: FirstError::default(),
        }
    }
}

impl RunObserver for McapObserver<'_> {
    fn on_tick(&mut self, t: &TickInfo<'_>) {
        if self.error.is_set() {
            return;
        }
        self.error.keep(self.recorder.log_tick(&tick_sample(t)));
    }

    fn on_step(&mut self, step: &StepRecord) {
        self.recorder.log_step(step);
    }
}

/// Where to send a rerun recording: `--save FILE.rrd`, `--spawn` or `--connect [URL]`, at
/// most one of them; with none, nothing is recorded.
///
/// `--connect` takes an optional URL, so write it after the positional arguments or as
/// `--connect=URL`.
#[derive(Debug, Clone, Default, PartialEq, Eq, clap::Args)]
pub struct RerunArgs {
    /// Save a rerun recording to this .rrd file (open it with `rerun FILE.rrd`).
    #[arg(long, value_name = "FILE.rrd", conflicts_with_all = ["spawn", "connect"])]
    pub save: Option<PathBuf>,
    /// Start a rerun viewer (the `rerun` binary on PATH) and stream the recording to it.
    #[arg(long, conflicts_with = "connect")]
    pub spawn: bool,
    /// Stream the recording to a running rerun viewer [default URL:
    /// rerun+http://127.0.0.1:9876/proxy].
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = DEFAULT_CONNECT_URL)]
    pub connect: Option<String>,
}

impl RerunArgs {
    /// The chosen sink, or `None` when no flag was given. When built by hand with several
    /// flags set (clap rejects that), `--save` wins over `--spawn` over `--connect`.
    pub fn sink(&self) -> Option<RerunSink> {
        if let Some(path) = &self.save {
            Some(RerunSink::Save(path.clone()))
        } else if self.spawn {
            Some(RerunSink::Spawn)
        } else {
            self.connect.clone().map(RerunSink::Connect)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        rerun: RerunArgs,
    }

    fn parse(args: &[&str]) -> Result<RerunArgs, clap::Error> {
        Cli::try_parse_from(std::iter::once("sdh2").chain(args.iter().copied())).map(|c| c.rerun)
    }

    #[test]
    fn flags_choose_one_sink() {
        assert_eq!(parse(&[]).unwrap().sink(), None);
        assert_eq!(
            parse(&["--save", "a.rrd"]).unwrap().sink(),
            Some(RerunSink::Save("a.rrd".into()))
        );
        assert_eq!(parse(&["--spawn"]).unwrap().sink(), Some(RerunSink::Spawn));
        assert_eq!(
            parse(&["--connect"]).unwrap().sink(),
            Some(RerunSink::Connect(DEFAULT_CONNECT_URL.into()))
        );
        assert_eq!(
            parse(&["--connect", "rerun+http://h:1/proxy"])
                .unwrap()
                .sink(),
            Some(RerunSink::Connect("rerun+http://h:1/proxy".into()))
        );
    }

    #[test]
    fn flags_are_mutually_exclusive() {
        assert!(parse(&["--save", "a.rrd", "--spawn"]).is_err());
        assert!(parse(&["--spawn", "--connect"]).is_err());
        assert!(parse(&["--connect", "--save", "a.rrd"]).is_err());
    }
}
