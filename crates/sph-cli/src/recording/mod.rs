/*!
MCAP recordings that Foxglove opens with no set-up.

- `/particles`: one `foxglove.PointCloud` (protobuf) per frame, log time = simulated time,
  float32 fields `x`, `y`, `z` and the scene's output fields ([`point_cloud`]).
- `/stats`: one JSON object per frame ([`FrameStats`]).
- Metadata record `scene`: the scene's TOML (`toml`), the program version (`version`) and the
  point fields (`fields`).

[`McapSink`] writes a recording chunk by chunk (one compressed chunk per frame, flushed to
disk, so memory stays bounded and a killed run keeps every finished frame) and must be
closed with [`McapSink::finish`]. [`Recording`] reads one back, also when it was never
finished.
*/

pub mod point_cloud;
mod reader;
mod writer;

pub use reader::{ChannelInfo, Frame, Recording};
pub use writer::{FrameStats, McapSink};

/// Topic of the particle frames.
pub const PARTICLES_TOPIC: &str = "/particles";
/// Topic of the per-frame statistics.
pub const STATS_TOPIC: &str = "/stats";
/// Name of the metadata record holding the scene.
pub const SCENE_METADATA: &str = "scene";

/// A recording that cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// A file could not be created, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP library failed.
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    /// An output field reads a particle column that no pass registered.
    #[error("output field `{0}` needs a particle column that no built pass provides")]
    MissingColumn(&'static str),
    /// A `/particles` message is not a valid point cloud.
    #[error(transparent)]
    Decode(#[from] point_cloud::DecodeError),
    /// A `/stats` message is not valid JSON.
    #[error("malformed /stats message: {0}")]
    Stats(#[from] serde_json::Error),
    /// The file is not an MCAP recording.
    #[error("not an MCAP recording: {0}")]
    NotMcap(String),
}
