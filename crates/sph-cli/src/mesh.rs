/*!
Free-surface meshes of recorded frames, reconstructed by [`splashsurf_lib`] (marching cubes
over an SPH density map; we write none of our own), written as OBJ or binary PLY.

**Two particle sizes.** `splashsurf_lib` 0.14 takes one particle radius for every particle:
each one carries the mass `rest_density (2 r)^3`, and there is no per-particle mass or
radius in its API. A two-scale recording is reconstructed with the **Small** radius
`r_S = spacing_S / 2` (so the fine regions keep their detail), and every **Large** particle is
passed as `n` coincident copies (`n = split_count`): `n` Small masses at one point are
exactly the Large mass `m_L = n m_S`, so the density map, and with it the surface, is the
one of the real two-scale mass distribution. The cost is `n` times as many points for the
Large particles. What stays approximate is the kernel: one compact support radius serves
both layers; it is [`MeshSettings::support`] Large spacings (default 2), enough to connect
Large neighbours, so fine regions come out a little smoother than their particles allow.
Which particle is which comes from the recording's `layer` field; the spacings and `n` come
from the scene stored in the recording.
*/

use crate::export::{self, ExportError, FrameSelection, PointFrame};
use crate::recording::Recording;
use crate::scene::Scene;
use splashsurf_lib::nalgebra::Vector3;
use std::collections::HashMap;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// The file format of `sph mesh`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ (text).
    Obj,
    /// Binary little-endian PLY.
    Ply,
}

impl MeshFormat {
    /// The name on the command line, also the file extension.
    pub fn name(self) -> &'static str {
        match self {
            MeshFormat::Obj => "obj",
            MeshFormat::Ply => "ply",
        }
    }
}

impl FromStr for MeshFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "obj" => Ok(MeshFormat::Obj),
            "ply" => Ok(MeshFormat::Ply),
            _ => Err(format!("unknown mesh format `{s}`; allowed: obj, ply")),
        }
    }
}

/// Reconstruction settings, relative to the particle sizes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshSettings {
    /// Marching-cubes cell edge, in particle radii (default 0.75).
    pub cube_size: f32,
    /// Iso value of the density map, relative to the rest density (default 0.6).
    pub iso: f32,
    /// Kernel compact support, in Large spacings (default 2).
    pub support: f32,
}

impl Default for MeshSettings {
    fn default() -> Self {
        Self {
            cube_size: 0.75,
            iso: 0.6,
            support: 2.0,
        }
    }
}

impl MeshSettings {
    /// Checks ranges; the error names the option.
    pub fn validate(&self) -> Result<(), String> {
        let check = |name: &str, v: f32, lo: f32, hi: f32| {
            if v.is_finite() && v > lo && v <= hi {
                Ok(())
            } else {
                Err(format!("{name} {v}: must be in ({lo}, {hi}]"))
            }
        };
        check("--cube-size", self.cube_size, 0.05, 4.0)?;
        check("--iso", self.iso, 0.0, 1.0)?;
        check("--support", self.support, 0.5, 5.0)
    }
}

/// The particle sizes of a scene: Large spacing and the split count `n` (`1` for a scene
/// with one layer only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleSizes {
    /// Lattice spacing of Large particles (m).
    pub large_spacing: f32,
    /// Large particles per Small one in mass; 1 when the scene has a single layer.
    pub n: u32,
}

impl ParticleSizes {
    /// From a scene: two layers when it refines or starts with Small particles.
    pub fn of(scene: &Scene) -> Self {
        let small = scene
            .fluid()
            .iter()
            .any(|r| r.layer == sph_core::Layer::Small);
        let two = scene.adaptivity().is_some() || small;
        Self {
            large_spacing: scene.params().spacing as f32,
            n: if two { scene.params().split_count } else { 1 },
        }
    }

    /// The radius passed to splashsurf: half the Small spacing (half the Large one for a
    /// single layer), so that `(2 r)^3` is the Small particle volume.
    pub fn radius(&self) -> f32 {
        0.5 * self.large_spacing / (self.n as f32).cbrt()
    }
}

/// A triangle mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceMesh {
    /// Vertex positions (m).
    pub vertices: Vec<[f32; 3]>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl SurfaceMesh {
    /// Enclosed volume (m^3), by the divergence theorem (exact for a closed mesh).
    pub fn volume(&self) -> f64 {
        let v = |i: u32| self.vertices[i as usize].map(f64::from);
        self.triangles
            .iter()
            .map(|t| {
                let (a, b, c) = (v(t[0]), v(t[1]), v(t[2]));
                let cross = [
                    b[1] * c[2] - b[2] * c[1],
                    b[2] * c[0] - b[0] * c[2],
                    b[0] * c[1] - b[1] * c[0],
                ];
                (a[0] * cross[0] + a[1] * cross[1] + a[2] * cross[2]) / 6.0
            })
            .sum()
    }

    /// Edges used by other than exactly two triangles (0 for a closed, edge-manifold mesh).
    pub fn open_edges(&self) -> usize {
        let mut count: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        count.values().filter(|&&c| c != 2).count()
    }

    /// Writes Wavefront OBJ.
    pub fn write_obj(&self, w: &mut dyn Write) -> io::Result<()> {
        writeln!(w, "# free surface, written by {}", crate::VERSION)?;
        for v in &self.vertices {
            writeln!(w, "v {} {} {}", v[0], v[1], v[2])?;
        }
        for t in &self.triangles {
            writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
        }
        Ok(())
    }

    /// Writes binary PLY.
    pub fn write_ply(&self, w: &mut dyn Write) -> io::Result<()> {
        export::ply::write_mesh(w, &self.vertices, &self.triangles)
    }
}

/// Reconstructs the surface of particles at `positions`; `large[i]` says whether particle
/// `i` is Large (it is then passed as `sizes.n` copies; see the module docs).
pub fn reconstruct(
    positions: &[[f32; 3]],
    large: &[bool],
    sizes: ParticleSizes,
    settings: &MeshSettings,
) -> Result<SurfaceMesh, String> {
    settings.validate()?;
    if positions.is_empty() {
        return Ok(SurfaceMesh::default());
    }
    let copies = |i: usize| if large[i] { sizes.n as usize } else { 1 };
    let points: Vec<Vector3<f32>> = positions
        .iter()
        .enumerate()
        .flat_map(|(i, p)| std::iter::repeat_n(Vector3::new(p[0], p[1], p[2]), copies(i)))
        .collect();
    let r = sizes.radius();
    let mut params = splashsurf_lib::Parameters::new(
        r,
        settings.support * sizes.large_spacing,
        settings.cube_size * r,
    );
    params.iso_surface_threshold = settings.iso;
    let rec = splashsurf_lib::reconstruct_surface::<i64, f32>(&points, &params)
        .map_err(|e| format!("surface reconstruction failed: {e:#}"))?;
    Ok(SurfaceMesh {
        vertices: rec.mesh.vertices.iter().map(|v| [v.x, v.y, v.z]).collect(),
        triangles: rec
            .mesh
            .triangles
            .iter()
            .map(|t| t.map(|i| i as u32))
            .collect(),
    })
}

/// Reconstructs one recorded frame: Large/Small from its `layer` field, which a two-layer
/// scene must have recorded.
pub fn reconstruct_frame(
    frame: &PointFrame<'_>,
    sizes: ParticleSizes,
    settings: &MeshSettings,
) -> Result<SurfaceMesh, String> {
    let positions: Vec<[f32; 3]> = (0..frame.len()).map(|i| frame.position(i)).collect();
    let layer = frame
        .fields
        .iter()
        .find(|(n, _)| *n == "layer")
        .map(|c| c.1);
    let large: Vec<bool> = match (layer, sizes.n) {
        (Some(l), _) => l.iter().map(|&v| v < 0.5).collect(),
        (None, 1) => vec![true; positions.len()],
        (None, _) => {
            return Err(
                "the scene has two particle sizes but the recording has no `layer` field, so Large and Small particles cannot be told apart; record it (output.fields = [..., \"layer\"])".into(),
            );
        }
    };
    reconstruct(&positions, &large, sizes, settings)
}

/// The scene stored in a recording, for its particle sizes and solids.
pub fn recorded_scene(rec: &Recording) -> Result<Scene, ExportError> {
    let toml = rec.scene_toml().ok_or_else(|| {
        ExportError::Invalid("the recording holds no scene (metadata record `scene`)".into())
    })?;
    Scene::from_toml_str(toml)
        .map_err(|e| ExportError::Invalid(format!("the scene stored in the recording: {e}")))
}

/// Meshes the selected frames of `rec` into `dir` as `frame_NNNNN.{obj,ply}`; returns the
/// files and their meshes' triangle counts.
pub fn mesh_recording(
    rec: &Recording,
    sel: &FrameSelection,
    dir: &Path,
    format: MeshFormat,
    settings: &MeshSettings,
) -> Result<Vec<(PathBuf, usize)>, ExportError> {
    settings.validate().map_err(ExportError::Invalid)?;
    let sizes = ParticleSizes::of(&recorded_scene(rec)?);
    let frames = export::selected_frames(rec, sel)?;
    export::create_dir(dir)?;
    let mut out = Vec::with_capacity(frames.len());
    for (i, frame) in &frames {
        let mesh = reconstruct_frame(frame, sizes, settings)
            .map_err(|e| ExportError::Invalid(format!("frame {i}: {e}")))?;
        let path = dir.join(export::frame_file_name(*i, format.name()));
        export::write_file(&path, |w| match format {
            MeshFormat::Obj => mesh.write_obj(w),
            MeshFormat::Ply => mesh.write_ply(w),
        })?;
        out.push((path, mesh.triangles.len()));
    }
    Ok(out)
}
