//! Errors of the recorder.

use crate::model::ModelError;
use std::path::PathBuf;
use thiserror::Error;

/// Why a recording could not be made.
#[derive(Debug, Error)]
pub enum RecordError {
    /// The .rrd file could not be created.
    #[error("cannot save the rerun recording to {path}: {source}", path = path.display())]
    Save {
        /// The .rrd file.
        path: PathBuf,
        /// rerun's error.
        source: rerun::RecordingStreamError,
    },
    /// No viewer could be spawned.
    #[error("cannot spawn a rerun viewer (is the `rerun` binary on PATH?): {source}")]
    Spawn {
        /// rerun's error.
        source: rerun::RecordingStreamError,
    },
    /// No connection to the viewer.
    #[error("cannot connect to a rerun viewer at {url}: {source}")]
    Connect {
        /// The gRPC proxy URL.
        url: String,
        /// rerun's error.
        source: rerun::RecordingStreamError,
    },
    /// Logging one entity failed.
    #[error("cannot log {entity} to the rerun recording: {source}")]
    Log {
        /// The entity path.
        entity: String,
        /// rerun's error.
        source: rerun::RecordingStreamError,
    },
    /// The hand model could not be loaded.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// An object mesh triangle refers to a vertex that does not exist.
    #[error(
        "object mesh triangle {triangle} refers to vertex {index}, but there are {vertices} vertices"
    )]
    ObjectMeshIndex {
        /// 0-based triangle.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// Number of vertices.
        vertices: usize,
    },
    /// The object's hull points span no volume (or are not finite).
    #[error("the object's convex hull of {points} points is degenerate or not finite")]
    ObjectHull {
        /// Number of points given.
        points: usize,
    },
    /// The sink could not take all the data.
    #[error("the rerun recording was not fully written: {source}")]
    Flush {
        /// rerun's error.
        source: rerun::sink::SinkFlushError,
    },
}
