//! [`McapRecorder`]: a run as an MCAP file (profile `ros2`, `ros2msg` schemas, CDR messages),
//! stamped on the run's own clock.

use super::messages::{self, CloudPoint, FramePose, OBJECT_FRAME, Stamp};
use super::schemas;
use crate::controller::StepRecord;
use crate::model::HandModel;
use crate::record::TickSample;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Topics of the export, with their ROS 2 types (the schunk_sdh node's names first).
pub const TOPICS: [(&str, &str); 7] = [
    ("/sdh_controller/joint_states", "sensor_msgs/msg/JointState"),
    (
        "/sdh_controller/tactile_data",
        "schunk_sdh/msg/TactileSensor",
    ),
    (
        "/sdh_controller/pressure",
        "schunk_sdh/msg/PressureArrayList",
    ),
    ("/tf", "tf2_msgs/msg/TFMessage"),
    ("/sdh2/contacts", "sensor_msgs/msg/PointCloud2"),
    ("/sdh2/tick", "sdh2_testbed/msg/Tick"),
    ("/sdh2/step", "sdh2_testbed/msg/Step"),
];

/// Why an MCAP export failed.
#[derive(Debug, Error)]
pub enum McapExportError {
    /// The file could not be created.
    #[error("{path}: cannot create the MCAP file: {source}", path = path.display())]
    Create {
        /// The MCAP file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Writing to the file failed.
    #[error("{path}: cannot write the MCAP file: {source}", path = path.display())]
    Write {
        /// The MCAP file.
        path: PathBuf,
        /// The mcap crate's error.
        source: mcap::McapError,
    },
    /// The hand model for `/tf` could not be loaded.
    #[error("MCAP export: {0}")]
    Model(#[from] crate::model::ModelError),
}

/// Message counts of a finished export, by topic.
pub type TopicCounts = BTreeMap<String, u64>;

/// Writes one run as MCAP. Create it before the run (a bad path costs no run), feed it every
/// tick and step, then [`McapRecorder::finish`].
pub struct McapRecorder {
    path: PathBuf,
    /// `None` once a write failed (see [`McapRecorder::failed`]).
    writer: Option<mcap::Writer<BufWriter<File>>>,
    /// Channel id per entry of [`TOPICS`].
    channels: [u16; TOPICS.len()],
    sequence: u32,
    model: HandModel,
    /// Steps accepted on the tick being built: logged at that tick's time.
    pending_steps: Vec<StepRecord>,
    last_ns: u64,
}

fn ns_of(time_s: f64) -> u64 {
    if time_s.is_finite() && time_s > 0.0 {
        (time_s * 1e9).round() as u64
    } else {
        0
    }
}

/// One schema and one channel per entry of [`TOPICS`]; the channel ids.
fn add_channels<W: std::io::Write + std::io::Seek>(
    writer: &mut mcap::Writer<W>,
    texts: [&str; TOPICS.len()],
) -> Result<[u16; TOPICS.len()], mcap::McapError> {
    let mut channels = [0u16; TOPICS.len()];
    for (i, ((topic, ty), text)) in TOPICS.iter().zip(texts).enumerate() {
        let schema_id = writer.add_schema(ty, "ros2msg", schemas::schema(text).as_bytes())?;
        channels[i] = writer.add_channel(schema_id, topic, "cdr", &BTreeMap::new())?;
    }
    Ok(channels)
}

impl McapRecorder {
    /// Create `path` and write the header, schemas and channels; `urdf` is the hand model whose
    /// links `/tf` carries.
    pub fn create(path: &Path, urdf: &Path) -> Result<McapRecorder, McapExportError> {
        let model = HandModel::load(urdf)?;
        let file = File::create(path).map_err(|source| McapExportError::Create {
            path: path.to_path_buf(),
            source,
        })?;
        let write_err = |source| McapExportError::Write {
            path: path.to_path_buf(),
            source,
        };
        let mut writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("sdh2-testbed ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(write_err)?;
        let texts = [
            schemas::JOINT_STATE,
            schemas::TACTILE_SENSOR,
            schemas::PRESSURE_ARRAY_LIST,
            schemas::TF_MESSAGE,
            schemas::POINT_CLOUD2,
            schemas::TICK,
            schemas::STEP,
        ];
        let channels = match add_channels(&mut writer, texts) {
            Ok(c) => c,
            Err(e) => {
                // See `failed`: a failed mcap writer panics when dropped.
                std::mem::forget(writer);
                return Err(write_err(e));
            }
        };
        Ok(McapRecorder {
            path: path.to_path_buf(),
            writer: Some(writer),
            channels,
            sequence: 0,
            model,
            pending_steps: Vec::new(),
            last_ns: 0,
        })
    }

    /// The error of a failed write. The mcap 0.25 writer is left without its stream after a
    /// failed chunk write and then panics when dropped (its `Drop` finishes the file), so it is
    /// forgotten instead: the file stays as far as it was written.
    fn failed(&mut self, source: mcap::McapError) -> McapExportError {
        if let Some(w) = self.writer.take() {
            std::mem::forget(w);
        }
        McapExportError::Write {
            path: self.path.clone(),
            source,
        }
    }

    fn write(&mut self, topic: usize, ns: u64, data: &[u8]) -> Result<(), McapExportError> {
        self.sequence = self.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[topic],
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        let Some(w) = self.writer.as_mut() else {
            return Err(self.failed(mcap::McapError::Io(std::io::Error::other(
                "an earlier write failed",
            ))));
        };
        match w.write_to_known_channel(&header, data) {
            Ok(()) => Ok(()),
            Err(e) => Err(self.failed(e)),
        }
    }

    /// Log one control tick: joints, tactile frame and pressures, `/tf`, contacts, the
    /// extracted pad contacts, and the steps accepted on it.
    pub fn log_tick(&mut self, tick: &TickSample<'_>) -> Result<(), McapExportError> {
        let ns = ns_of(tick.sim_time_s).max(self.last_ns);
        self.last_ns = ns;
        let stamp = Stamp::from_ns(ns);
        self.write(0, ns, &messages::joint_state(stamp, &tick.joints))?;
        self.write(1, ns, &messages::tactile_sensor(stamp, tick.frame))?;
        self.write(2, ns, &messages::pressure_array_list(stamp, tick.frame))?;
        let links = self.model.world_from_links_mm(&tick.joints);
        let mut poses: Vec<FramePose<'_>> = self
            .model
            .links
            .iter()
            .zip(links)
            .map(|(link, mut world_from_child)| {
                world_from_child.translation.vector *= 1e-3;
                FramePose {
                    child: &link.name,
                    world_from_child,
                }
            })
            .collect();
        if let Some(o) = tick.object {
            let [x, y, z, w] = o.orientation_xyzw;
            poses.push(FramePose {
                child: OBJECT_FRAME,
                world_from_child: Isometry3::from_parts(
                    Translation3::from(o.position_mm.map(|c| c * 1e-3)),
                    UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
                ),
            });
        }
        let tf = messages::tf_message(stamp, &poses);
        drop(poses);
        self.write(3, ns, &tf)?;
        let points: Vec<CloudPoint> = tick
            .solver_contacts
            .iter()
            .map(|c| CloudPoint {
                position_m: c.point_mm.map(|v| (v * 1e-3) as f32),
                force_n: c.force_n as f32,
            })
            .collect();
        self.write(4, ns, &messages::point_cloud(stamp, &points))?;
        self.write(5, ns, &messages::tick(stamp, &tick.pads, &tick.targets))?;
        self.flush_steps(ns)
    }

    fn flush_steps(&mut self, ns: u64) -> Result<(), McapExportError> {
        let steps = std::mem::take(&mut self.pending_steps);
        for s in &steps {
            self.write(6, ns, &messages::step(Stamp::from_ns(ns), s))?;
        }
        Ok(())
    }

    /// Log one accepted step; it is written with the tick it was accepted on.
    pub fn log_step(&mut self, step: &StepRecord) {
        self.pending_steps.push(*step);
    }

    /// Write what is pending and the summary section, and close the file.
    pub fn finish(mut self) -> Result<TopicCounts, McapExportError> {
        self.flush_steps(self.last_ns)?;
        let Some(mut writer) = self.writer.take() else {
            return Err(self.failed(mcap::McapError::Io(std::io::Error::other(
                "an earlier write failed",
            ))));
        };
        let summary = match writer.finish() {
            Ok(s) => s,
            Err(e) => {
                self.writer = Some(writer);
                return Err(self.failed(e));
            }
        };
        let mut file = writer.into_inner();
        std::io::Write::flush(&mut file).map_err(|e| McapExportError::Write {
            path: self.path.clone(),
            source: mcap::McapError::Io(e),
        })?;
        let mut counts = TopicCounts::new();
        if let Some(stats) = &summary.stats {
            for (i, (topic, _)) in TOPICS.iter().enumerate() {
                let n = stats
                    .channel_message_counts
                    .get(&self.channels[i])
                    .copied()
                    .unwrap_or(0);
                counts.insert((*topic).to_string(), n);
            }
        }
        Ok(counts)
    }
}
