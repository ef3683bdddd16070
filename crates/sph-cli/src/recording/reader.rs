//! [`Recording`]: reads a recording back into frames.

use super::point_cloud::PointCloud;
use super::writer::FrameStats;
use super::{PARTICLES_TOPIC, RecordingError, SCENE_METADATA, STATS_TOPIC};
use mcap::read::{ChunkFlattener, Options};
use mcap::records::Record;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// A channel and how many messages it has.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ChannelInfo {
    /// Topic.
    pub topic: String,
    /// Schema name (empty without schema).
    pub schema: String,
    /// Message encoding.
    pub encoding: String,
    /// Messages read.
    pub messages: u64,
}

/// One `/particles` message.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Log time (ns of simulated time).
    pub log_time: u64,
    /// The point cloud's timestamp (s).
    pub time: f64,
    /// Number of points.
    pub points: usize,
    /// Field names, in point order.
    pub fields: Vec<String>,
    /// Values per field (empty when read with `decode_points = false`).
    pub columns: Vec<Vec<f32>>,
}

impl Frame {
    /// Values of field `name`.
    pub fn column(&self, name: &str) -> Option<&[f32]> {
        let i = self.fields.iter().position(|f| f == name)?;
        self.columns.get(i).map(Vec::as_slice)
    }
}

/// A recording read back.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    /// Channels in order of appearance.
    pub channels: Vec<ChannelInfo>,
    /// `/particles` frames in file order.
    pub frames: Vec<Frame>,
    /// `/stats` messages in file order.
    pub stats: Vec<FrameStats>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Why reading stopped before a finished end (a truncated chunk, a missing footer), if
    /// it did. Every frame of every complete chunk before that point is still in `frames`.
    pub incomplete: Option<String>,
}

impl Recording {
    /// Reads the file at `path`, decoding every point.
    pub fn read(path: impl AsRef<Path>) -> Result<Self, RecordingError> {
        Self::read_with(path, true)
    }

    /// Reads the file at `path`; with `decode_points = false` frames keep only their size,
    /// time and field names.
    pub fn read_with(path: impl AsRef<Path>, decode_points: bool) -> Result<Self, RecordingError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| RecordingError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(&bytes, decode_points)
    }

    /// Reads a recording held in memory.
    pub fn from_bytes(bytes: &[u8], decode_points: bool) -> Result<Self, RecordingError> {
        if !bytes.starts_with(mcap::MAGIC) {
            return Err(RecordingError::NotMcap(
                "the file does not start with the MCAP magic bytes".into(),
            ));
        }
        let mut rec = Recording::default();
        // channel id -> index into rec.channels
        let mut channels: HashMap<u16, usize> = HashMap::new();
        let mut schemas: HashMap<u16, String> = HashMap::new();
        let mut finished = false;
        let reader = ChunkFlattener::new_with_options(bytes, Options::IgnoreEndMagic.into())?;
        for record in reader {
            let record = match record {
                Ok(r) => r,
                Err(e) => {
                    rec.incomplete = Some(format!(
                        "reading stopped at a damaged or truncated record: {e}"
                    ));
                    break;
                }
            };
            match record {
                Record::Schema { header, .. } => {
                    schemas.insert(header.id, header.name);
                }
                Record::Channel(c) => {
                    channels.entry(c.id).or_insert_with(|| {
                        rec.channels.push(ChannelInfo {
                            topic: c.topic.clone(),
                            schema: schemas.get(&c.schema_id).cloned().unwrap_or_default(),
                            encoding: c.message_encoding.clone(),
                            messages: 0,
                        });
                        rec.channels.len() - 1
                    });
                }
                Record::Message { header, data } => {
                    let Some(&ci) = channels.get(&header.channel_id) else {
                        continue;
                    };
                    rec.channels[ci].messages += 1;
                    match rec.channels[ci].topic.as_str() {
                        PARTICLES_TOPIC => {
                            rec.frames
                                .push(frame(header.log_time, &data, decode_points)?)
                        }
                        STATS_TOPIC => rec.stats.push(serde_json::from_slice(&data)?),
                        _ => {}
                    }
                }
                Record::Metadata(m) => {
                    rec.metadata.insert(m.name, m.metadata);
                }
                Record::DataEnd(_) | Record::Footer(_) => finished = true,
                _ => {}
            }
        }
        if !finished && rec.incomplete.is_none() {
            rec.incomplete =
                Some("the recording has no data-end record: the writer did not finish it".into());
        }
        Ok(rec)
    }

    /// The scene TOML stored in the recording.
    pub fn scene_toml(&self) -> Option<&str> {
        self.metadata
            .get(SCENE_METADATA)?
            .get("toml")
            .map(String::as_str)
    }

    /// The program version that wrote the recording.
    pub fn version(&self) -> Option<&str> {
        self.metadata
            .get(SCENE_METADATA)?
            .get("version")
            .map(String::as_str)
    }
}

fn frame(log_time: u64, data: &[u8], decode_points: bool) -> Result<Frame, RecordingError> {
    let pc = PointCloud::decode(data)?;
    let fields: Vec<String> = pc.fields.iter().map(|f| f.0.clone()).collect();
    let columns = if decode_points {
        fields
            .iter()
            .map(|f| pc.column(f).unwrap_or_default())
            .collect()
    } else {
        Vec::new()
    };
    Ok(Frame {
        log_time,
        time: pc.time,
        points: pc.len(),
        fields,
        columns,
    })
}
