//! [`McapSink`]: streams frames into an MCAP file.

use super::point_cloud::{self, DESCRIPTOR_SET, SCHEMA_NAME};
use super::{PARTICLES_TOPIC, RecordingError, SCENE_METADATA, STATS_TOPIC};
use crate::scene::Field;
use mcap::records::{MessageHeader, Metadata};
use serde::{Deserialize, Serialize};
use sph_core::{ColumnId, Particles};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

/// One `/stats` message.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FrameStats {
    /// Steps taken so far.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// The last step size (s); 0 before the first step.
    pub dt: f64,
    /// Fluid particles in the Large layer.
    pub particles_large: u64,
    /// Fluid particles in the Small layer.
    pub particles_small: u64,
    /// Largest speed (m/s).
    pub max_speed: f64,
    /// Mean `|rho/rho0 - 1|` of the last step.
    pub mean_density_error: f64,
    /// Largest `rho/rho0 - 1` of the last step.
    pub max_compression: f64,
    /// Splits since the previous frame.
    pub splits: u64,
    /// Merges since the previous frame.
    pub merges: u64,
    /// Particles removed (left the domain) since the previous frame.
    pub removed: u64,
}

const STATS_SCHEMA: &str = r#"{"title":"sph.FrameStats","type":"object","properties":{"step":{"type":"integer"},"time":{"type":"number"},"dt":{"type":"number"},"particles_large":{"type":"integer"},"particles_small":{"type":"integer"},"max_speed":{"type":"number"},"mean_density_error":{"type":"number"},"max_compression":{"type":"number"},"splits":{"type":"integer"},"merges":{"type":"integer"},"removed":{"type":"integer"}}}"#;

/// One float32 value per point.
#[derive(Clone, Copy)]
enum Column {
    Axis(usize),
    Speed,
    Velocity(usize),
    Density,
    Pressure,
    Layer,
    Mass,
    Id,
    Material,
    Extra(&'static str),
}

impl Column {
    fn value(self, p: &Particles, extra: Option<&[f64]>, i: usize) -> f32 {
        (match self {
            Column::Axis(k) => p.x[i][k],
            Column::Speed => p.v[i].length(),
            Column::Velocity(k) => p.v[i][k],
            Column::Density => p.density[i],
            Column::Pressure => p.pressure[i],
            Column::Layer => p.layer[i].index() as f64,
            Column::Mass => p.mass[i],
            Column::Id => f64::from(p.id[i].0),
            Column::Material => f64::from(p.material[i]),
            Column::Extra(_) => extra.expect("extra column resolved")[i],
        }) as f32
    }
}

fn columns_of(fields: &[Field]) -> Vec<(&'static str, Column)> {
    let mut out = vec![
        ("x", Column::Axis(0)),
        ("y", Column::Axis(1)),
        ("z", Column::Axis(2)),
    ];
    for &f in fields {
        let names = f.columns();
        let cols: Vec<Column> = match f {
            Field::Speed => vec![Column::Speed],
            Field::Velocity => (0..3).map(Column::Velocity).collect(),
            Field::Density => vec![Column::Density],
            Field::Pressure => vec![Column::Pressure],
            Field::Layer => vec![Column::Layer],
            Field::Mass => vec![Column::Mass],
            Field::Id => vec![Column::Id],
            Field::Material => vec![Column::Material],
            _ => f.pass_columns().iter().map(|&c| Column::Extra(c)).collect(),
        };
        debug_assert_eq!(names.len(), cols.len(), "{f:?}");
        out.extend(names.iter().copied().zip(cols));
    }
    out
}

/// Writes a recording. Call [`McapSink::finish`] at the end: it writes the summary and
/// reports errors (dropping an unfinished sink leaves a file without summary, which
/// [`super::Recording`] still reads up to the last frame).
pub struct McapSink<W: Write + Seek> {
    writer: mcap::Writer<W>,
    particles_channel: u16,
    stats_channel: u16,
    columns: Vec<(&'static str, Column)>,
    buf: Vec<u8>,
    sequence: u32,
    frames: u64,
}

impl McapSink<BufWriter<File>> {
    /// Creates (or truncates) the file at `path`.
    pub fn create(path: &Path, scene_toml: &str, fields: &[Field]) -> Result<Self, RecordingError> {
        let file = File::create(path).map_err(|source| RecordingError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::new(BufWriter::new(file), scene_toml, fields)
    }
}

impl<W: Write + Seek> McapSink<W> {
    /// Starts a recording on `w`: header, schemas, channels and the `scene` metadata.
    pub fn new(w: W, scene_toml: &str, fields: &[Field]) -> Result<Self, RecordingError> {
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(crate::VERSION)
            .create(w)?;
        let pc_schema = writer.add_schema(SCHEMA_NAME, "protobuf", DESCRIPTOR_SET)?;
        let stats_schema =
            writer.add_schema("sph.FrameStats", "jsonschema", STATS_SCHEMA.as_bytes())?;
        let particles_channel =
            writer.add_channel(pc_schema, PARTICLES_TOPIC, "protobuf", &BTreeMap::new())?;
        let stats_channel =
            writer.add_channel(stats_schema, STATS_TOPIC, "json", &BTreeMap::new())?;
        let columns = columns_of(fields);
        let names: Vec<&str> = columns.iter().map(|c| c.0).collect();
        writer.write_metadata(&Metadata {
            name: SCENE_METADATA.to_string(),
            metadata: BTreeMap::from([
                ("toml".to_string(), scene_toml.to_string()),
                ("version".to_string(), crate::VERSION.to_string()),
                ("fields".to_string(), names.join(",")),
            ]),
        })?;
        Ok(Self {
            writer,
            particles_channel,
            stats_channel,
            columns,
            buf: Vec::new(),
            sequence: 0,
            frames: 0,
        })
    }

    /// Names of the point fields, x, y, z first.
    pub fn field_names(&self) -> Vec<&'static str> {
        self.columns.iter().map(|c| c.0).collect()
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Writes one frame of `particles` at simulated time `time` (s) and its stats, then
    /// closes the chunk and flushes it to the file.
    pub fn write_frame(
        &mut self,
        time: f64,
        particles: &Particles,
        stats: &FrameStats,
    ) -> Result<(), RecordingError> {
        let extras: Vec<Option<&[f64]>> = self
            .columns
            .iter()
            .map(|&(_, c)| match c {
                Column::Extra(name) => particles
                    .find_column(name)
                    .map(|id: ColumnId| Some(particles.column(id)))
                    .ok_or(RecordingError::MissingColumn(name)),
                _ => Ok(None),
            })
            .collect::<Result<_, _>>()?;
        let names = self.field_names();
        let columns = &self.columns;
        point_cloud::encode(&mut self.buf, time, &names, particles.len(), |b| {
            for i in 0..particles.len() {
                for (&(_, c), extra) in columns.iter().zip(&extras) {
                    b.extend_from_slice(&c.value(particles, *extra, i).to_le_bytes());
                }
            }
        });
        let log_time = (time.max(0.0) * 1e9).round() as u64;
        let header = |channel_id, sequence| MessageHeader {
            channel_id,
            sequence,
            log_time,
            publish_time: log_time,
        };
        self.writer
            .write_to_known_channel(&header(self.particles_channel, self.sequence), &self.buf)?;
        let json = serde_json::to_vec(stats)?;
        self.writer
            .write_to_known_channel(&header(self.stats_channel, self.sequence), &json)?;
        self.writer.flush()?;
        self.sequence += 1;
        self.frames += 1;
        Ok(())
    }

    /// Writes the summary and the footer, and returns the underlying writer.
    pub fn finish(mut self) -> Result<W, RecordingError> {
        self.writer.finish()?;
        let mut w = self.writer.into_inner();
        w.flush().map_err(mcap::McapError::from)?;
        Ok(w)
    }
}
