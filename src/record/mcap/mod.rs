//! MCAP export of a run with ROS 2 message types: the schunk_sdh node's topics (joint states,
//! tactile matrices, pressures), `/tf` for the links and the object, and the testbed's own
//! data under `/sdh2/`, readable by Foxglove, rosbag2 and the `mcap`/`rosbags` tools.

mod cdr;
mod messages;
mod schemas;
mod writer;

pub use cdr::CdrWriter;
pub use messages::{PASCAL_PER_COUNT, PRESSURE_SENSOR_NAMES, ROS_JOINTS, TACTILE_ORDER};
pub use writer::{McapExportError, McapRecorder, TOPICS, TopicCounts};
