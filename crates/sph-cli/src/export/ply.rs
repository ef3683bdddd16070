//! Binary little-endian PLY: one `vertex` element, `float x, y, z` and a float property per
//! recorded field (Blender, Houdini, MeshLab, plyfile). Meshes ([`crate::mesh`]) add a
//! `face` element with [`write_mesh`].

use super::PointFrame;
use std::io::{self, Write};

fn header(w: &mut dyn Write, vertices: usize, properties: &[&str]) -> io::Result<()> {
    writeln!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment written by {}",
        crate::VERSION
    )?;
    writeln!(w, "element vertex {vertices}")?;
    for p in properties {
        writeln!(w, "property float {p}")?;
    }
    Ok(())
}

/// Writes one frame of points.
pub fn write(w: &mut dyn Write, f: &PointFrame<'_>) -> io::Result<()> {
    let names: Vec<&str> = ["x", "y", "z"]
        .into_iter()
        .chain(f.fields.iter().map(|(n, _)| *n))
        .collect();
    header(w, f.len(), &names)?;
    writeln!(w, "end_header")?;
    let columns: Vec<&[f32]> = f
        .xyz
        .into_iter()
        .chain(f.fields.iter().map(|(_, c)| *c))
        .collect();
    let mut bytes = Vec::with_capacity(4 * columns.len() * f.len());
    for i in 0..f.len() {
        for c in &columns {
            bytes.extend_from_slice(&c[i].to_le_bytes());
        }
    }
    w.write_all(&bytes)
}

/// Writes a triangle mesh: float vertices, `list uchar int vertex_indices` faces.
pub fn write_mesh(
    w: &mut dyn Write,
    vertices: &[[f32; 3]],
    triangles: &[[u32; 3]],
) -> io::Result<()> {
    header(w, vertices.len(), &["x", "y", "z"])?;
    writeln!(
        w,
        "element face {}\nproperty list uchar int vertex_indices\nend_header",
        triangles.len()
    )?;
    let mut bytes = Vec::with_capacity(12 * vertices.len() + 13 * triangles.len());
    for v in vertices {
        v.iter()
            .for_each(|c| bytes.extend_from_slice(&c.to_le_bytes()));
    }
    for t in triangles {
        bytes.push(3);
        t.iter()
            .for_each(|&i| bytes.extend_from_slice(&(i as i32).to_le_bytes()));
    }
    w.write_all(&bytes)
}
