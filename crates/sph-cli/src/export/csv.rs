//! CSV: a header `x,y,z,FIELD,...` and one row per particle, values in the shortest form
//! that reads back to the same float32.

use super::PointFrame;
use std::io::{self, Write};

/// Writes one frame.
pub fn write(w: &mut dyn Write, f: &PointFrame<'_>) -> io::Result<()> {
    let columns: Vec<&[f32]> = f
        .xyz
        .into_iter()
        .chain(f.fields.iter().map(|(_, c)| *c))
        .collect();
    let names: Vec<&str> = ["x", "y", "z"]
        .into_iter()
        .chain(f.fields.iter().map(|(n, _)| *n))
        .collect();
    writeln!(w, "{}", names.join(","))?;
    let mut line = String::new();
    for i in 0..f.len() {
        line.clear();
        for (k, c) in columns.iter().enumerate() {
            if k > 0 {
                line.push(',');
            }
            line.push_str(&c[i].to_string());
        }
        writeln!(w, "{line}")?;
    }
    Ok(())
}
