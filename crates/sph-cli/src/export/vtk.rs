//! Legacy VTK 4.2, binary (big-endian, as the format requires): an `UNSTRUCTURED_GRID` of
//! one `VTK_VERTEX` cell per particle, every field a `SCALARS ... float` point attribute.
//! ParaView, VisIt and meshio read it.

use super::PointFrame;
use std::io::{self, Write};

/// `VTK_VERTEX`.
const VERTEX: i32 = 1;

fn put_f32s(w: &mut dyn Write, values: impl Iterator<Item = f32>) -> io::Result<()> {
    let bytes: Vec<u8> = values.flat_map(f32::to_be_bytes).collect();
    w.write_all(&bytes)
}

fn put_i32s(w: &mut dyn Write, values: impl Iterator<Item = i32>) -> io::Result<()> {
    let bytes: Vec<u8> = values.flat_map(i32::to_be_bytes).collect();
    w.write_all(&bytes)
}

/// Writes one frame.
pub fn write(w: &mut dyn Write, f: &PointFrame<'_>) -> io::Result<()> {
    let n = f.len();
    writeln!(w, "# vtk DataFile Version 4.2")?;
    writeln!(w, "sph particles at t = {} s", f.time)?;
    writeln!(w, "BINARY\nDATASET UNSTRUCTURED_GRID")?;
    writeln!(w, "POINTS {n} float")?;
    put_f32s(w, (0..n).flat_map(|i| f.position(i)))?;
    writeln!(w, "\nCELLS {n} {}", 2 * n)?;
    put_i32s(w, (0..n as i32).flat_map(|i| [1, i]))?;
    writeln!(w, "\nCELL_TYPES {n}")?;
    put_i32s(w, std::iter::repeat_n(VERTEX, n))?;
    if !f.fields.is_empty() {
        writeln!(w, "\nPOINT_DATA {n}")?;
        for (name, values) in &f.fields {
            writeln!(w, "SCALARS {name} float 1\nLOOKUP_TABLE default")?;
            put_f32s(w, values.iter().copied())?;
            writeln!(w)?;
        }
    }
    Ok(())
}

/// Writes a ParaView `.vtk.series` file: `(file name, time)` per frame.
pub fn write_series(w: &mut dyn Write, entries: &[(String, f64)]) -> io::Result<()> {
    let files: Vec<serde_json::Value> = entries
        .iter()
        .map(|(name, time)| serde_json::json!({ "name": name, "time": time }))
        .collect();
    let v = serde_json::json!({ "file-series-version": "1.0", "files": files });
    writeln!(w, "{}", serde_json::to_string_pretty(&v).expect("JSON"))
}
