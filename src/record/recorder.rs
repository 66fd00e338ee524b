//! The [`Recorder`]: one rerun recording stream per run, opened on a [`RerunSink`].

use super::blueprint::blueprint;
use super::error::RecordError;
use super::paths;
use super::sink::RerunSink;
use crate::controller::StepRecord;
use crate::model::HandModel;
use rerun::{RecordingStream, RecordingStreamBuilder};
use std::time::Duration;

/// rerun application id of every recording of this crate.
pub const APPLICATION_ID: &str = "sdh2_testbed";
/// Timeline of the control ticks, seconds of simulated time.
pub const SIM_TIME_TIMELINE: &str = "sim_time";
/// Sequence timeline of the accepted manipulation steps (k = 0 is the initial grasp).
pub const STEP_TIMELINE: &str = "step";
/// How long [`Recorder::finish`] waits for a viewer to take the data.
const NETWORK_FLUSH_TIMEOUT: Duration = Duration::from_secs(30);
/// Default shortest simulated time between two logged ticks, s (100 Hz).
pub const DEFAULT_TICK_INTERVAL_S: f64 = 0.01;
/// Rows per entity after which a saved recording's batcher cuts a chunk (bounds memory).
const SAVE_FLUSH_ROWS: u64 = 1024;

/// A rerun recording of one run.
///
/// The 3D scene lives under `world/` in the paper's world frame, in metres (the URDF's unit;
/// the inputs in mm are converted). Scalars keep the unit their entity path names.
/// The recording id is `<scenario>-seed<seed>` and no wall-clock timeline is logged, so the
/// same scenario and seed give the same data; for `--save` the batcher cuts chunks by row
/// count and size. (Row and chunk ids are rerun's clock-based ids and the blueprint's ids are
/// random. Two saves of a whole `sdh2 run` can still cut some entity's chunks at other rows,
/// seen as 999 vs 1023 rows on `world/contacts/friction_cones`, which
/// `rerun rrd compare --unordered` reports as a difference: compare such recordings row by
/// row.) Every tick also carries the `step` timeline: the last accepted step, 0 before the
/// initial grasp is accepted.
pub struct Recorder {
    pub(super) rec: RecordingStream,
    pub(super) hand: Option<HandModel>,
    pub(super) friction_coefficient: f64,
    /// Unit vector against gravity in the world frame (z when there is no gravity).
    pub(super) up: [f64; 3],
    pub(super) last_frame_ms: Option<u32>,
    /// Shortest simulated time between two logged ticks, s.
    pub(super) tick_interval_s: f64,
    /// Simulated time of the last logged tick, s.
    pub(super) last_tick_s: Option<f64>,
    network: bool,
}

/// The recording id for a scenario and seed: readable and the same on every run.
pub fn recording_id(scenario_name: &str, seed: u64) -> String {
    format!("{scenario_name}-seed{seed}")
}

impl Recorder {
    /// Open `sink`, or return `None` when there is none (nothing is recorded).
    pub fn open(
        sink: Option<RerunSink>,
        scenario_name: &str,
        seed: u64,
    ) -> Result<Option<Recorder>, RecordError> {
        let Some(sink) = sink else {
            return Ok(None);
        };
        let builder = RecordingStreamBuilder::new(APPLICATION_ID)
            .recording_id(recording_id(scenario_name, seed))
            .with_blueprint(blueprint());
        let (rec, network) = match &sink {
            RerunSink::Save(path) => {
                // No time-based flushing: the chunk layout then depends on the data alone.
                let config = rerun::log::ChunkBatcherConfig {
                    flush_tick: Duration::MAX,
                    flush_num_rows: SAVE_FLUSH_ROWS,
                    ..rerun::log::ChunkBatcherConfig::DEFAULT
                };
                let rec = builder
                    .batcher_config(config)
                    .save(path)
                    .map_err(|source| RecordError::Save {
                        path: path.clone(),
                        source,
                    })?;
                (rec, false)
            }
            RerunSink::Spawn => {
                let rec = builder
                    .spawn()
                    .map_err(|source| RecordError::Spawn { source })?;
                (rec, true)
            }
            RerunSink::Connect(url) => {
                let rec = builder.connect_grpc_opts(url.clone()).map_err(|source| {
                    RecordError::Connect {
                        url: url.clone(),
                        source,
                    }
                })?;
                (rec, true)
            }
        };
        rec.set_log_time_enabled(false);
        // rerun keeps the time cursor per thread and recording id: a second recording of the
        // same scenario and seed in one process would otherwise inherit the first one's times.
        rec.reset_time();
        rec.set_time_sequence(STEP_TIMELINE, 0);
        let recorder = Recorder {
            rec,
            hand: None,
            friction_coefficient: 0.0,
            up: [0.0, 0.0, 1.0],
            last_frame_ms: None,
            tick_interval_s: DEFAULT_TICK_INTERVAL_S,
            last_tick_s: None,
            network,
        };
        recorder.log_styles(scenario_name, seed)?;
        Ok(Some(recorder))
    }

    /// Log control ticks at most once per `interval_s` of simulated time (0 logs every tick;
    /// negative or non-finite values are taken as 0). The default is
    /// [`DEFAULT_TICK_INTERVAL_S`]: a tick costs a few hundred microseconds and about 1 kB.
    pub fn set_tick_interval_s(&mut self, interval_s: f64) {
        self.tick_interval_s = if interval_s.is_finite() {
            interval_s.max(0.0)
        } else {
            0.0
        };
    }

    /// Log one accepted manipulation step on the `step` timeline: Qc, the four joints (deg),
    /// grasp force, pad forces and barycenters, d, every quality measure, the gradient (online
    /// estimate and closed form, where there are) and the commanded distance.
    pub fn log_step(&mut self, step: &StepRecord) -> Result<(), RecordError> {
        self.rec.set_time_sequence(STEP_TIMELINE, i64::from(step.k));
        self.scalar(paths::STEP_QC, step.qc)?;
        for (path, value) in paths::STEP_JOINTS.iter().zip(step.joints_deg) {
            self.scalar(path, value)?;
        }
        for (path, value) in paths::STEP_TARGETS.iter().zip(step.targets_deg) {
            self.scalar(path, value)?;
        }
        self.scalar(paths::STEP_GRASP_FORCE, step.grasp_force_n)?;
        for (path, value) in paths::STEP_PAD_FORCE.iter().zip(step.pad_force_n) {
            self.scalar(path, value)?;
        }
        for (path, value) in paths::STEP_CGX.iter().zip(step.cgx_mm) {
            self.scalar(path, value)?;
        }
        self.scalar(paths::STEP_DISTANCE, step.distance_mm)?;
        self.scalar(paths::STEP_QUALITY, step.quality.value)?;
        for (path, value) in paths::STEP_MEASURES.iter().zip(step.quality.measures) {
            self.scalar(path, value)?;
        }
        let q = &step.quality;
        for (slots, g) in [
            (paths::STEP_GRADIENT_ESTIMATE, q.gradient_estimate),
            (paths::STEP_GRADIENT_TRUE, q.gradient_true),
        ] {
            if let Some(g) = g {
                self.scalar(slots[0], g[0])?;
                self.scalar(slots[1], g[1])?;
            }
        }
        self.scalar(paths::STEP_COMMANDED_DISTANCE, step.commanded_distance_mm)
    }

    /// Flush everything to the sink and close the recording.
    pub fn finish(self) -> Result<(), RecordError> {
        let timeout = if self.network {
            NETWORK_FLUSH_TIMEOUT
        } else {
            Duration::MAX
        };
        self.rec
            .flush_with_timeout(timeout)
            .map_err(|source| RecordError::Flush { source })
    }

    /// Log one archetype on the current time.
    pub(super) fn log(
        &self,
        entity: &str,
        archetype: &impl rerun::AsComponents,
    ) -> Result<(), RecordError> {
        self.rec
            .log(entity, archetype)
            .map_err(|source| RecordError::Log {
                entity: entity.to_string(),
                source,
            })
    }

    /// Log one archetype as static (timeless) data.
    pub(super) fn log_static(
        &self,
        entity: &str,
        archetype: &impl rerun::AsComponents,
    ) -> Result<(), RecordError> {
        self.rec
            .log_static(entity, archetype)
            .map_err(|source| RecordError::Log {
                entity: entity.to_string(),
                source,
            })
    }

    /// Log one scalar on the current time; a non-finite value is left out.
    pub(super) fn scalar(&self, entity: &str, value: f64) -> Result<(), RecordError> {
        if value.is_finite() {
            self.log(entity, &rerun::Scalars::single(value))
        } else {
            Ok(())
        }
    }

    /// Static series names and colours, and a short description of the run.
    fn log_styles(&self, scenario_name: &str, seed: u64) -> Result<(), RecordError> {
        for style in paths::series_styles() {
            let mut lines = rerun::SeriesLines::new().with_names([style.name]);
            if let Some([r, g, b]) = style.rgb {
                lines = lines.with_colors([rerun::Color::from_rgb(r, g, b)]);
            }
            self.log_static(&style.entity, &lines)?;
        }
        let text = format!(
            "# {scenario_name}\n\nseed {seed}. Timelines: `{STEP_TIMELINE}` (accepted \
             manipulation steps) and `{SIM_TIME_TIMELINE}` (control ticks). The 3D scene is the \
             paper's world frame (x toward f2, z along the stretched fingers), in metres."
        );
        self.log_static(paths::RUN_INFO, &rerun::TextDocument::from_markdown(text))
    }
}
