/*!
Scene files: TOML text → raw [`SceneFile`] → validated [`Scene`] → [`Simulation`](sph_core::Simulation).

This is the two-level scheme of ripgrep's `LowArgs`/`HiArgs`: [`file`](mod@file) only mirrors the TOML
(unknown keys and wrong types are errors there), and [`Scene::from_file`] checks every range
and relation once, so a [`Scene`] is always runnable. The format is documented key by key in
`scenes/README.md`.

```
use sph_cli::scene::Scene;
let scene = Scene::from_toml_str(r#"
    [domain]
    min = [-0.05, -0.05, -0.05]
    max = [0.45, 0.25, 0.45]
    [fluid]
    spacing = 0.02
    [[fluid.box]]
    min = [0.0, 0.0, 0.0]
    max = [0.1, 0.2, 0.2]
    [[solid.tank]]
    min = [0.0, 0.0, 0.0]
    max = [0.4, 0.2, 0.4]
    [time]
    end_time = 0.01
"#)?;
let mut sim = scene.build()?;
sim.step()?;
assert_eq!(sim.particles().len(), 5 * 10 * 10);
# Ok::<(), Box<dyn std::error::Error>>(())
```
*/

mod build;
pub use build::build_optional_passes;
mod error;
mod estimate;
pub mod file;
pub mod overrides;
mod validate;

pub use error::{FieldError, SceneError};
pub use estimate::{Estimate, human_bytes, system_memory};
pub use file::{FieldName as Field, SceneFile};

use sph_core::shifting::ShiftingConfig;
use sph_core::{Layer, Real, RunChecks, SimParams, Solid, SurfaceTensionConfig, Vec3};
use sph_wavelet::AdaptivityConfig;
use std::path::{Path, PathBuf};

/// The shape of one fluid region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FluidShape {
    /// An axis-aligned box.
    Box {
        /// Lower corner (m).
        min: Vec3,
        /// Upper corner (m).
        max: Vec3,
    },
    /// A ball: the lattice points of its bounding box that lie inside it.
    Sphere {
        /// Centre (m).
        center: Vec3,
        /// Radius (m).
        radius: Real,
    },
}

impl FluidShape {
    /// Bounding box `(min, max)`.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        match *self {
            FluidShape::Box { min, max } => (min, max),
            FluidShape::Sphere { center, radius } => {
                (center - Vec3::splat(radius), center + Vec3::splat(radius))
            }
        }
    }

    /// Whether a lattice point belongs to the shape.
    pub fn contains(&self, x: Vec3) -> bool {
        match *self {
            FluidShape::Box { .. } => true,
            FluidShape::Sphere { center, radius } => (x - center).length() <= radius,
        }
    }
}

/// An initial Taylor–Green vortex: `u = U sin(kx) cos(ky)`, `v = -U cos(kx) sin(ky)`,
/// `k = 2 pi / length`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaylorGreen {
    /// Peak speed (m/s).
    pub amplitude: Real,
    /// Wavelength (m).
    pub length: Real,
}

impl TaylorGreen {
    /// Velocity at `x`.
    pub fn velocity(&self, x: Vec3) -> Vec3 {
        sph_core::cases::taylor_green::velocity(x, self.amplitude, self.length)
    }
}

/// The Rayleigh–Taylor eigenmode of an interface
/// ([`sph_core::multifluid::rayleigh_taylor_mode`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterfaceMode {
    /// `w0` (m/s).
    pub amplitude: Real,
    /// Wavelength along x (m).
    pub wavelength: Real,
    /// Height of the interface (m).
    pub height: Real,
}

impl InterfaceMode {
    /// Velocity at `x`.
    pub fn velocity(&self, x: Vec3) -> Vec3 {
        sph_core::multifluid::rayleigh_taylor_mode(x, self.amplitude, self.wavelength, self.height)
    }
}

/// One fluid region of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct FluidRegion {
    /// Its key path (`fluid.box[0]`), used in messages.
    pub name: String,
    /// Geometry.
    pub shape: FluidShape,
    /// Initial velocity (m/s).
    pub velocity: Vec3,
    /// Initial vortex added to `velocity`.
    pub taylor_green: Option<TaylorGreen>,
    /// Initial Rayleigh–Taylor mode added to `velocity`.
    pub interface_mode: Option<InterfaceMode>,
    /// Layer of its particles.
    pub layer: Layer,
    /// Material index into [`SimParams::materials`] (0 without materials).
    pub material: u16,
}

/// One solid of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SolidRegion {
    /// Its key path (`solid.tank[0]`).
    pub name: String,
    /// The solver's solid.
    pub solid: Solid,
}

/// Validated `[adaptivity]`: the refinement passes' configuration and the solver's `n`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptivity {
    /// What [`sph_wavelet::install`] builds (already validated).
    pub config: AdaptivityConfig,
    /// Children per split, the paper's n (also in [`SimParams::split_count`]).
    pub split_count: u32,
}

/// Validated `[output]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// Path from the scene file, if any.
    pub path: Option<PathBuf>,
    /// Per-particle fields besides x, y, z, in order.
    pub fields: Vec<Field>,
}

/// Which optional table provides the particle columns of an output field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Provider {
    /// The solver itself: always there.
    Core,
    /// `[adaptivity]` (sph-wavelet's criteria passes).
    Adaptivity,
    /// `[surface_tension]` (the colour-field pass).
    SurfaceTension,
}

impl Field {
    /// The point-cloud fields this output field writes. For the fields of optional passes
    /// these are also the names of the particle columns the passes register
    /// ([`sph_wavelet::criterion::ENERGY_COLUMN`], [`sph_core::surface_tension::ColourColumns`], ...).
    pub fn columns(self) -> &'static [&'static str] {
        use sph_wavelet::criterion::{
            DISTANCE_COLUMN, ENERGY_COLUMN, INTERFACE_COLUMN, SURFACE_COLUMN,
        };
        match self {
            Field::Speed => &["speed"],
            Field::Velocity => &["vx", "vy", "vz"],
            Field::Density => &["density"],
            Field::Pressure => &["pressure"],
            Field::Layer => &["layer"],
            Field::Mass => &["mass"],
            Field::Id => &["id"],
            Field::Material => &["material"],
            Field::WaveletEnergy => &[ENERGY_COLUMN],
            Field::SurfaceDistance => &[DISTANCE_COLUMN],
            Field::Surface => &[SURFACE_COLUMN],
            Field::MaterialInterface => &[INTERFACE_COLUMN],
            Field::ColourSurface => &["colour_surface"],
            Field::Colour => &["colour"],
            Field::ColourGradient => &["colour_grad_x", "colour_grad_y", "colour_grad_z"],
            Field::ColourLaplacian => &["colour_laplacian"],
            Field::Curvature => &["curvature"],
        }
    }

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        match self {
            Field::Velocity => "velocity",
            Field::ColourGradient => "colour_gradient",
            other => other.columns()[0],
        }
    }

    /// Which table's passes compute this field.
    pub fn provider(self) -> Provider {
        match self {
            Field::WaveletEnergy
            | Field::SurfaceDistance
            | Field::Surface
            | Field::MaterialInterface => Provider::Adaptivity,
            Field::Colour
            | Field::ColourSurface
            | Field::ColourGradient
            | Field::ColourLaplacian
            | Field::Curvature => Provider::SurfaceTension,
            _ => Provider::Core,
        }
    }

    /// The extra particle columns (registered by a pass) this field reads, in
    /// [`Field::columns`] order; empty for the solver's own fields.
    pub fn pass_columns(self) -> &'static [&'static str] {
        if self.provider() == Provider::Core {
            &[]
        } else {
            self.columns()
        }
    }
}

/// A validated scene, ready to build.
#[derive(Clone, Debug)]
pub struct Scene {
    pub(crate) description: Option<String>,
    pub(crate) seed: u64,
    pub(crate) params: SimParams,
    pub(crate) fluid: Vec<FluidRegion>,
    pub(crate) solids: Vec<SolidRegion>,
    pub(crate) jitter: Real,
    pub(crate) end_time: Real,
    pub(crate) frame_rate: Real,
    pub(crate) adaptivity: Option<Adaptivity>,
    pub(crate) surface_tension: Option<SurfaceTensionConfig>,
    pub(crate) shifting: Option<ShiftingConfig>,
    pub(crate) checks: RunChecks,
    pub(crate) output: Output,
    pub(crate) estimate: Estimate,
    pub(crate) warnings: Vec<String>,
    pub(crate) toml: String,
}

impl Scene {
    /// Parses and validates a scene from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Self, SceneError> {
        Self::from_toml_with_overrides::<&str>(text, &[])
    }

    /// Parses a scene, applies `--set key.path=value` overrides, and validates the result.
    pub fn from_toml_with_overrides<S: AsRef<str>>(
        text: &str,
        overrides: &[S],
    ) -> Result<Self, SceneError> {
        let table: toml::Table =
            toml::from_str(text).map_err(|e| SceneError::Syntax(e.to_string()))?;
        let (file, effective) = if overrides.is_empty() {
            let de =
                toml::Deserializer::parse(text).map_err(|e| SceneError::Syntax(e.to_string()))?;
            let file = serde_path_to_error::deserialize(de).map_err(|e| de_error(e, Some(text)))?;
            (file, text.to_string())
        } else {
            let mut root = toml::Value::Table(table);
            for o in overrides {
                overrides::apply(&mut root, o.as_ref())?;
            }
            let toml::Value::Table(table) = root else {
                unreachable!("the root stays a table")
            };
            let effective = format!(
                "# scene with overrides: {}\n{}",
                overrides
                    .iter()
                    .map(|o| format!("--set {}", o.as_ref()))
                    .collect::<Vec<_>>()
                    .join(" "),
                toml::to_string(&table).unwrap_or_default()
            );
            let file = serde_path_to_error::deserialize(table).map_err(|e| de_error(e, None))?;
            (file, effective)
        };
        Self::from_file(file, effective)
    }

    /// Reads, parses and validates a scene file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, SceneError> {
        Self::load_with_overrides::<&str>(path, &[])
    }

    /// [`Scene::load`] with `--set` overrides.
    pub fn load_with_overrides<S: AsRef<str>>(
        path: impl AsRef<Path>,
        overrides: &[S],
    ) -> Result<Self, SceneError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_with_overrides(&text, overrides)
    }

    /// Validates a raw scene; `toml` is the text it came from (stored in recordings).
    pub fn from_file(file: SceneFile, toml: String) -> Result<Self, SceneError> {
        validate::validate(file, toml)
    }

    /// The effective TOML text (the file, or the file with its overrides applied).
    pub fn toml(&self) -> &str {
        &self.toml
    }

    /// The free-text description.
    pub fn description(&self) -> Option<&str> {
        self.description.as_deref()
    }

    /// Seed of every random choice.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The solver parameters.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Fluid regions, in file order (boxes, then spheres).
    pub fn fluid(&self) -> &[FluidRegion] {
        &self.fluid
    }

    /// Solids, in file order (tanks, then boxes).
    pub fn solids(&self) -> &[SolidRegion] {
        &self.solids
    }

    /// Simulated time to run (s).
    pub fn end_time(&self) -> Real {
        self.end_time
    }

    /// Frames per simulated second.
    pub fn frame_rate(&self) -> Real {
        self.frame_rate
    }

    /// `[adaptivity]`, if present.
    pub fn adaptivity(&self) -> Option<&Adaptivity> {
        self.adaptivity.as_ref()
    }

    /// `[surface_tension]`, if present.
    pub fn surface_tension(&self) -> Option<&SurfaceTensionConfig> {
        self.surface_tension.as_ref()
    }

    /// `fluid.shifting`, if set.
    pub fn shifting(&self) -> Option<&ShiftingConfig> {
        self.shifting.as_ref()
    }

    /// `[checks]`, defaults filled in.
    pub fn checks(&self) -> RunChecks {
        self.checks
    }

    /// `[output]`.
    pub fn output(&self) -> &Output {
        &self.output
    }

    /// Particle counts and memory, estimated without building.
    pub fn estimate(&self) -> &Estimate {
        &self.estimate
    }

    /// Things that are allowed but probably not meant (a fluid that will compress a lot, ...).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Number of frames a full run writes (the initial state, one per `1/frame_rate`, and the
    /// final state when it falls between frames).
    pub fn frame_count(&self) -> u64 {
        let n = self.end_time * self.frame_rate;
        let whole = (n + 1e-9).floor();
        whole as u64 + 1 + u64::from(n - whole > 1e-9)
    }
}

/// Turns a deserialisation error into a [`SceneError`] naming the key and its table.
fn de_error(e: serde_path_to_error::Error<toml::de::Error>, text: Option<&str>) -> SceneError {
    let path = e.path().to_string();
    let inner = e.into_inner();
    let location = match (text, inner.span()) {
        (Some(t), Some(span)) => {
            let (line, col) = line_col(t, span.start);
            format!(" (line {line}, column {col})")
        }
        _ => String::new(),
    };
    let message = inner.message().trim().to_string();
    if let Some(rest) = message.strip_prefix("unknown field `")
        && let Some((key, tail)) = rest.split_once('`')
    {
        let expected = tail
            .trim_start_matches(", ")
            .trim_start_matches("expected one of ")
            .trim_start_matches("expected ")
            .to_string();
        // The path ends with the unknown key itself; its table is the rest.
        let parent = path
            .strip_suffix(key)
            .map(|p| p.trim_end_matches('.'))
            .unwrap_or(&path);
        return SceneError::UnknownKey {
            key: key.to_string(),
            table: table_name(parent),
            expected,
            location,
        };
    }
    SceneError::Type {
        path: if path == "." { "scene".into() } else { path },
        message: format!("{message}{location}"),
    }
}

/// `fluid.box[1]` → `[[fluid.box]] #2`, `fluid` → `[fluid]`, `.` → `the top level`.
fn table_name(path: &str) -> String {
    if path == "." || path.is_empty() {
        return "the top level".to_string();
    }
    match path.strip_suffix(']').and_then(|p| p.rsplit_once('[')) {
        Some((array, idx)) => match idx.parse::<usize>() {
            Ok(i) => format!("[[{array}]] #{} ({path})", i + 1),
            Err(_) => format!("[{path}]"),
        },
        None => format!("[{path}]"),
    }
}

/// 1-based line and column of byte `offset`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_names() {
        assert_eq!(table_name("."), "the top level");
        assert_eq!(table_name("fluid"), "[fluid]");
        assert_eq!(
            table_name("fluid.box[1]"),
            "[[fluid.box]] #2 (fluid.box[1])"
        );
    }

    #[test]
    fn line_and_column() {
        assert_eq!(line_col("ab\ncd\nef", 4), (2, 2));
        assert_eq!(line_col("x", 0), (1, 1));
    }
}
