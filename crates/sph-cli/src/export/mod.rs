/*!
Recordings → files that ParaView, Blender and Houdini open: one file per frame, every
recorded field as a point attribute.

- [`vtk`]: legacy VTK 4.2, binary, `UNSTRUCTURED_GRID` of `VTK_VERTEX` cells (ParaView,
  VisIt, meshio), plus a `.vtk.series` file that gives ParaView the simulated times;
- [`ply`]: binary little-endian PLY, one `vertex` element with a float property per field
  (Blender, Houdini, MeshLab);
- [`csv`]: a header line `x,y,z,field,...` and one row per particle.

```no_run
use sph_cli::export::{self, Format, FrameSelection};
use sph_cli::recording::Recording;
let rec = Recording::read("dam_break.mcap")?;
let sel: FrameSelection = "0:10".parse()?;
let files = export::export(&rec, Format::Vtk, "out".as_ref(), &sel.every(2))?;
# Ok::<(), Box<dyn std::error::Error>>(())
```
*/

pub mod csv;
pub mod ply;
pub mod vtk;

use crate::recording::{Frame, Recording};
use std::fmt;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// An output format of `sph export`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Legacy VTK (`.vtk`).
    Vtk,
    /// Binary PLY (`.ply`).
    Ply,
    /// Comma-separated values (`.csv`).
    Csv,
}

impl Format {
    /// Every format.
    pub const ALL: [Format; 3] = [Format::Vtk, Format::Ply, Format::Csv];

    /// The name on the command line, also the file extension.
    pub fn name(self) -> &'static str {
        match self {
            Format::Vtk => "vtk",
            Format::Ply => "ply",
            Format::Csv => "csv",
        }
    }

    /// Writes one frame.
    pub fn write(self, w: &mut dyn Write, frame: &PointFrame<'_>) -> std::io::Result<()> {
        match self {
            Format::Vtk => vtk::write(w, frame),
            Format::Ply => ply::write(w, frame),
            Format::Csv => csv::write(w, frame),
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| format!("unknown format `{s}`; allowed: vtk, ply, csv"))
    }
}

/// Which frames to process: the half-open index range `start..end` (as `A:B` on the command
/// line, either end may be left out), every `step`-th frame of it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameSelection {
    /// First frame index.
    pub start: usize,
    /// One past the last frame index (`None`: to the end).
    pub end: Option<usize>,
    /// Keep every this many frames (>= 1).
    pub step: usize,
}

impl Default for FrameSelection {
    fn default() -> Self {
        Self {
            start: 0,
            end: None,
            step: 1,
        }
    }
}

impl FromStr for FrameSelection {
    type Err = String;
    /// `A:B`, `A:`, `:B` or a single index `N`.
    fn from_str(s: &str) -> Result<Self, String> {
        let num = |t: &str| -> Result<Option<usize>, String> {
            let t = t.trim();
            if t.is_empty() {
                return Ok(None);
            }
            t.parse().map(Some).map_err(|_| {
                format!(
                    "`{s}`: `{t}` is not a frame index (an integer >= 0); write A:B, A:, :B or N"
                )
            })
        };
        let (start, end) = match s.split_once(':') {
            Some((a, b)) => (num(a)?.unwrap_or(0), num(b)?),
            None => {
                let n = num(s)?.ok_or_else(|| format!("`{s}`: empty frame selection"))?;
                (n, Some(n + 1))
            }
        };
        if end.is_some_and(|e| e <= start) {
            return Err(format!(
                "`{s}`: the range A:B is empty; B must exceed A (B is excluded)"
            ));
        }
        Ok(Self {
            start,
            end,
            step: 1,
        })
    }
}

impl FrameSelection {
    /// The same range, every `step`-th frame (`step` >= 1, else 1).
    pub fn every(self, step: usize) -> Self {
        Self {
            step: step.max(1),
            ..self
        }
    }

    /// The selected indices of a recording of `frames` frames; an error names the selection
    /// and the frames there are.
    pub fn indices(&self, frames: usize) -> Result<Vec<usize>, String> {
        let end = self.end.unwrap_or(frames).min(frames);
        if self.start >= frames {
            return Err(format!(
                "--frames starts at frame {} but the recording has {frames} frames (0..{})",
                self.start,
                frames.saturating_sub(1)
            ));
        }
        Ok((self.start..end).step_by(self.step).collect())
    }
}

/// One frame as positions and named scalar point attributes.
pub struct PointFrame<'a> {
    /// Simulated time (s).
    pub time: f64,
    /// `x`, `y`, `z` columns.
    pub xyz: [&'a [f32]; 3],
    /// Every other recorded field, in recording order.
    pub fields: Vec<(&'a str, &'a [f32])>,
}

impl<'a> PointFrame<'a> {
    /// Splits a decoded frame into positions and fields; `None` without `x`, `y`, `z`.
    pub fn of(frame: &'a Frame) -> Option<Self> {
        let xyz = [frame.column("x")?, frame.column("y")?, frame.column("z")?];
        let fields = frame
            .fields
            .iter()
            .zip(&frame.columns)
            .filter(|(n, _)| !matches!(n.as_str(), "x" | "y" | "z"))
            .map(|(n, c)| (n.as_str(), c.as_slice()))
            .collect();
        Some(Self {
            time: frame.time,
            xyz,
            fields,
        })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.xyz[0].len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Position of point `i`.
    pub fn position(&self, i: usize) -> [f32; 3] {
        [self.xyz[0][i], self.xyz[1][i], self.xyz[2][i]]
    }
}

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// Bad frame selection or a recording without what is needed.
    #[error("{0}")]
    Invalid(String),
    /// A file could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

/// Creates `path` and runs `write` on a buffered writer of it, flushing at the end.
pub(crate) fn write_file(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), ExportError> {
    let io = |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut w = BufWriter::new(File::create(path).map_err(io)?);
    write(&mut w).map_err(io)?;
    w.flush().map_err(io)
}

/// Creates `dir` (and its parents) if needed.
pub(crate) fn create_dir(dir: &Path) -> Result<(), ExportError> {
    std::fs::create_dir_all(dir).map_err(|source| ExportError::Io {
        path: dir.to_path_buf(),
        source,
    })
}

/// `frame_00042.ext`: sorts in time order and ParaView groups it as a series.
pub fn frame_file_name(index: usize, ext: &str) -> String {
    format!("frame_{index:05}.{ext}")
}

/// The selected frames of `rec`, decoded, with their indices.
pub fn selected_frames<'a>(
    rec: &'a Recording,
    sel: &FrameSelection,
) -> Result<Vec<(usize, PointFrame<'a>)>, ExportError> {
    sel.indices(rec.frames.len())
        .map_err(ExportError::Invalid)?
        .into_iter()
        .map(|i| {
            PointFrame::of(&rec.frames[i])
                .map(|f| (i, f))
                .ok_or_else(|| {
                    ExportError::Invalid(format!(
                        "frame {i} has no x, y, z fields (points decoded?)"
                    ))
                })
        })
        .collect()
}

/// Writes the selected frames of `rec` into `dir` as `frame_NNNNN.EXT` and returns the
/// files written (for VTK also `frames.vtk.series`, the times for ParaView).
pub fn export(
    rec: &Recording,
    format: Format,
    dir: &Path,
    sel: &FrameSelection,
) -> Result<Vec<PathBuf>, ExportError> {
    let frames = selected_frames(rec, sel)?;
    create_dir(dir)?;
    let mut written = Vec::with_capacity(frames.len() + 1);
    for (i, frame) in &frames {
        let path = dir.join(frame_file_name(*i, format.name()));
        write_file(&path, |w| format.write(w, frame))?;
        written.push(path);
    }
    if format == Format::Vtk {
        let path = dir.join("frames.vtk.series");
        let entries: Vec<(String, f64)> = frames
            .iter()
            .map(|(i, f)| (frame_file_name(*i, "vtk"), f.time))
            .collect();
        write_file(&path, |w| vtk::write_series(w, &entries))?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_selections_parse_and_select() {
        let s: FrameSelection = "2:5".parse().unwrap();
        assert_eq!(s.indices(10).unwrap(), [2, 3, 4]);
        assert_eq!(s.indices(4).unwrap(), [2, 3]);
        let s: FrameSelection = ":".parse().unwrap();
        assert_eq!(s.every(3).indices(7).unwrap(), [0, 3, 6]);
        assert_eq!(
            "4".parse::<FrameSelection>().unwrap().indices(9).unwrap(),
            [4]
        );
        assert_eq!(
            "3:".parse::<FrameSelection>().unwrap().indices(5).unwrap(),
            [3, 4]
        );
        assert!(
            "5:5"
                .parse::<FrameSelection>()
                .unwrap_err()
                .contains("B must exceed A")
        );
        assert!(
            "a:3"
                .parse::<FrameSelection>()
                .unwrap_err()
                .contains("`a` is not a frame index")
        );
        assert!(
            "7".parse::<FrameSelection>()
                .unwrap()
                .indices(3)
                .unwrap_err()
                .contains("has 3 frames")
        );
        assert!(
            "stl"
                .parse::<Format>()
                .unwrap_err()
                .contains("vtk, ply, csv")
        );
    }
}
