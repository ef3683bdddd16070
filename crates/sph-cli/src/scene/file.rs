/*!
The raw scene file: serde structs that mirror the TOML one to one (ripgrep's `LowArgs`).

Filling these in checks only the syntax, the key names and the value types. Every struct has
`#[serde(deny_unknown_fields)]`, so a misspelt key is an error rather than a silent default.
Ranges and relations between values are checked when a [`SceneFile`] becomes a
[`Scene`](super::Scene). The meaning, unit, default and range of every key are listed in
`scenes/README.md`.
*/

use serde::Deserialize;

/// A vector in a scene file: `[x, y, z]`.
pub type Vec3File = [f64; 3];

/// The whole scene file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Free text shown by `sph check` and `sph inspect`.
    pub description: Option<String>,
    /// Seed of every random choice (lattice jitter, split placement). Default 0.
    pub seed: Option<u64>,
    /// `[domain]`.
    pub domain: DomainFile,
    /// `[[material]]`: the fluids of a multi-fluid scene (issue #8). Absent: one fluid, set
    /// by `[fluid]`.
    #[serde(default, rename = "material")]
    pub materials: Vec<MaterialFile>,
    /// `[fluid]` with its `[[fluid.box]]` and `[[fluid.sphere]]` shapes.
    pub fluid: FluidFile,
    /// `[solid]` with its `[[solid.tank]]` and `[[solid.box]]` solids.
    #[serde(default)]
    pub solid: SolidFile,
    /// `[time]`.
    #[serde(default)]
    pub time: TimeFile,
    /// `[adaptivity]`: absent means no refinement pass is built.
    pub adaptivity: Option<AdaptivityFile>,
    /// `[surface_tension]`: absent means no surface-tension pass is built.
    pub surface_tension: Option<SurfaceTensionFile>,
    /// `[output]`.
    #[serde(default)]
    pub output: OutputFile,
    /// `[checks]`: the solver's run checks ([`sph_core::checks`]).
    #[serde(default)]
    pub checks: ChecksFile,
}

/// `[checks]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChecksFile {
    /// Largest allowed gain of kinetic + potential + elastic energy, a fraction of the free
    /// energy at the start; 0 turns the check off. Default 0.05, or off for scenes whose
    /// energy the check does not count (surface tension, adaptivity) or that are periodic
    /// along gravity.
    pub energy_gain: Option<f64>,
    /// What a particle leaving the domain does: `"remove"` (removed, counted and reported in
    /// the run summary; the default) or `"error"` (the run fails).
    pub leaving_domain: Option<LeavingName>,
    /// The deepest a fluid particle may go into a wall or obstacle before the run fails, a
    /// fraction of the spacing (default 0.5, where the first wall layer sits); 0 turns the
    /// check off.
    pub wall_penetration: Option<f64>,
}

/// `checks.leaving_domain` names ([`sph_core::LeavingDomain`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LeavingName {
    /// Removed and counted.
    Remove,
    /// The step fails.
    Error,
}

/// `[[material]]`: one fluid of a multi-fluid scene ([`sph_core::Material`]).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialFile {
    /// Name, as `material = "..."` of the fluid shapes refers to it. Required.
    pub name: String,
    /// Rest density (kg/m^3). Required.
    pub rest_density: f64,
    /// Dynamic viscosity (Pa s, default 0).
    pub viscosity: Option<f64>,
    /// Surface tension coefficient of this material's free surface (N/m, default:
    /// `[surface_tension] sigma`, or 0 without that table; > 0 needs the table).
    pub surface_tension: Option<f64>,
    /// Display colour `"#rrggbb"` (default: a fixed palette by index).
    pub colour: Option<String>,
}

/// `[domain]`: the simulation box.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainFile {
    /// Lower corner (m).
    pub min: Vec3File,
    /// Upper corner (m).
    pub max: Vec3File,
    /// Periodicity of x, y, z (default none).
    #[serde(default)]
    pub periodic: [bool; 3],
}

/// Kernel names of the scene file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelName {
    /// The paper's trio of Müller et al. 2003.
    Mueller2003,
    /// Cubic B-spline.
    CubicSpline,
    /// Wendland C2.
    WendlandC2,
}

/// Treatment of negative pressure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NegativePressureName {
    /// `p = max(p, 0)`.
    Clamp,
    /// Negative pressures are kept.
    Keep,
}

/// Two-scale form of the force sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FormName {
    /// Momentum-conserving form.
    Conservative,
    /// Eqs 14 and 15 as printed.
    Paper,
}

/// How density is obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DensityName {
    /// Summation over neighbours (eq 4).
    Summation,
    /// The continuity equation with delta-SPH diffusion.
    Continuity,
}

/// Particle layer names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LayerName {
    /// Coarse particles.
    #[default]
    Large,
    /// Fine particles.
    Small,
}

/// `[fluid]`: material, discretisation and the fluid shapes.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidFile {
    /// Lattice spacing of Large particles (m). Required.
    pub spacing: f64,
    /// Smoothing kernel (default `cubic_spline`).
    pub kernel: Option<KernelName>,
    /// Support radius over spacing (default 2).
    pub support_factor: Option<f64>,
    /// Verlet skin of the neighbour lists as a fraction of the support (default 0.1; 0 builds
    /// the lists every step, for the least memory; [`sph_core::SimParams::neighbor_skin`]).
    pub neighbor_skin: Option<f64>,
    /// Jacobi sweeps of the pressure-gradient correction at a Large/Small interface (default
    /// 0 = off; [`sph_core::SimParams::interface_sweeps`]).
    pub interface_sweeps: Option<u32>,
    /// Rest density (kg/m^3, default 1000). Set per `[[material]]` in a scene with materials.
    pub rest_density: Option<f64>,
    /// Dynamic viscosity (Pa s, default 0). Set per `[[material]]` in a scene with materials.
    pub viscosity: Option<f64>,
    /// Monaghan artificial viscosity alpha (default 0.02).
    pub artificial_viscosity: Option<f64>,
    /// Numerical speed of sound (m/s). Exclusive with `stiffness`.
    pub speed_of_sound: Option<f64>,
    /// Tait stiffness B (Pa). Exclusive with `speed_of_sound`.
    pub stiffness: Option<f64>,
    /// `clamp` (default) or `keep`.
    pub negative_pressure: Option<NegativePressureName>,
    /// `conservative` (default) or `paper`.
    pub form: Option<FormName>,
    /// `summation` (eq 4) or `continuity`; default `continuity` with `[adaptivity]`,
    /// `summation` without.
    pub density: Option<DensityName>,
    /// The delta of the continuity form's density diffusion (default 0.1).
    pub density_diffusion: Option<f64>,
    /// Random displacement of lattice points, as a fraction of the spacing (default 0).
    pub jitter: Option<f64>,
    /// Background pressure added to Tait's equation (Pa, default 0;
    /// [`sph_core::FluidParams::background_pressure`]).
    pub background_pressure: Option<f64>,
    /// Particle shifting coefficient `A` of Lind et al. 2012 ([`sph_core::shifting`]; absent:
    /// no shifting).
    pub shifting: Option<f64>,
    /// Divergence of position below which a particle counts as free surface and is not shifted
    /// (default 2.75; [`sph_core::shifting::ShiftingConfig::free_surface_divergence`]).
    pub shifting_surface: Option<f64>,
    /// Body acceleration (m/s^2, default `[0, 0, -9.81]`).
    pub gravity: Option<Vec3File>,
    /// `[[fluid.box]]`.
    #[serde(default, rename = "box")]
    pub boxes: Vec<FluidBoxFile>,
    /// `[[fluid.sphere]]`.
    #[serde(default, rename = "sphere")]
    pub spheres: Vec<FluidSphereFile>,
}

/// `[[fluid.box]]`: a box of fluid on a cubic lattice.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidBoxFile {
    /// Lower corner (m).
    pub min: Vec3File,
    /// Upper corner (m).
    pub max: Vec3File,
    /// Initial velocity (m/s, default zero).
    pub velocity: Option<Vec3File>,
    /// Layer of its particles (default `large`).
    #[serde(default)]
    pub layer: LayerName,
    /// Name of its `[[material]]` (required when the scene has more than one).
    pub material: Option<String>,
    /// An initial Taylor–Green vortex added to `velocity`.
    pub taylor_green: Option<TaylorGreenFile>,
    /// The Rayleigh–Taylor eigenmode of an interface, added to `velocity`.
    pub interface_mode: Option<InterfaceModeFile>,
}

/// `interface_mode = { amplitude, wavelength, height }`: the linear Rayleigh–Taylor mode of an
/// interface at `height` along x ([`sph_core::multifluid::rayleigh_taylor_mode`]).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InterfaceModeFile {
    /// Vertical speed at the interface crests, `w0` (m/s).
    pub amplitude: f64,
    /// Wavelength along x (m); usually the periodic domain's x edge.
    pub wavelength: f64,
    /// Height of the interface (m).
    pub height: f64,
}

/// `taylor_green = { amplitude, length }`: `u = U sin(kx) cos(ky)`, `v = -U cos(kx) sin(ky)`,
/// `k = 2 pi / length`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaylorGreenFile {
    /// Peak speed U (m/s).
    pub amplitude: f64,
    /// Wavelength (m); usually the periodic domain's edge.
    pub length: f64,
}

/// `[[fluid.sphere]]`: a ball of fluid.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSphereFile {
    /// Centre (m).
    pub center: Vec3File,
    /// Radius (m).
    pub radius: f64,
    /// Initial velocity (m/s, default zero).
    pub velocity: Option<Vec3File>,
    /// Layer of its particles (default `large`).
    #[serde(default)]
    pub layer: LayerName,
    /// Name of its `[[material]]` (required when the scene has more than one).
    pub material: Option<String>,
}

/// `[solid]`: boundaries sampled with boundary particles.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolidFile {
    /// `[[solid.tank]]`.
    #[serde(default)]
    pub tank: Vec<TankFile>,
    /// `[[solid.box]]`.
    #[serde(default, rename = "box")]
    pub boxes: Vec<SolidBoxFile>,
}

/// `[[solid.tank]]`: walls around a box.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TankFile {
    /// Inner lower corner (m).
    pub min: Vec3File,
    /// Inner upper corner (m).
    pub max: Vec3File,
    /// Leave the +z face open (default true).
    pub open_top: Option<bool>,
}

/// `[[solid.box]]`: a solid box obstacle.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolidBoxFile {
    /// Lower corner (m).
    pub min: Vec3File,
    /// Upper corner (m).
    pub max: Vec3File,
}

/// `[time]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeFile {
    /// A fixed step (s). Exclusive with `cfl`.
    pub dt: Option<f64>,
    /// CFL number of adaptive stepping (default 0.4 when `dt` is absent).
    pub cfl: Option<f64>,
    /// Largest adaptive step (s, default 0.01).
    pub max_dt: Option<f64>,
    /// A step whose CFL number exceeds this fails (default 1).
    pub cfl_limit: Option<f64>,
    /// Simulated time to run (s, default 1).
    pub end_time: Option<f64>,
    /// Frames written per simulated second (default 30).
    pub frame_rate: Option<f64>,
}

/// Refinement criterion names ([`sph_wavelet::criterion::WaveletForm`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CriterionName {
    /// Eqs 9-11 as printed.
    Paper,
    /// Galilean-invariant wavelet energy, relative velocities (the default; `"galilean"` is
    /// accepted as another name).
    #[serde(alias = "galilean")]
    Relative,
}

/// An energy threshold: a number (absolute, J/m) or `{ percentile = P, floor = F }`
/// ([`sph_wavelet::EnergyThreshold`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ThresholdFile {
    /// An absolute wavelet energy (J/m).
    Absolute(f64),
    /// A percentile of the step's energies, at least `floor`.
    Percentile(PercentileFile),
}

impl<'de> Deserialize<'de> for ThresholdFile {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = ThresholdFile;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number (J/m) or a table { percentile = P, floor = F }")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
                Ok(ThresholdFile::Absolute(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
                Ok(ThresholdFile::Absolute(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
                Ok(ThresholdFile::Absolute(v as f64))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<Self::Value, A::Error> {
                PercentileFile::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(ThresholdFile::Percentile)
            }
        }
        d.deserialize_any(V)
    }
}

/// `{ percentile = P, floor = F }`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PercentileFile {
    /// Percentile of the energies of the step, in [0, 100].
    pub percentile: f64,
    /// Lower bound of the threshold (J/m, default 0).
    pub floor: Option<f64>,
}

/// Surface detector names ([`sph_wavelet::criterion::SurfaceDetector`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceDetectorName {
    /// Volume-weighted neighbour centroid offset (the default).
    Offset,
    /// The implicit function of eq 12, probed in 26 directions.
    Implicit,
}

/// Placement of merged particles ([`sph_core::refine::MergeWeighting`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MergeWeightingName {
    /// Volume-weighted centre (the paper's, the default).
    Volume,
    /// Centre of mass.
    Mass,
}

/// `[adaptivity]` (SPEC §2-§3): the fields of [`sph_wavelet::AdaptivityConfig`], plus the
/// solver's `split_count`. Absent keys take the config's defaults.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptivityFile {
    /// Wavelet criterion (default `relative`).
    pub criterion: Option<CriterionName>,
    /// Split when the wavelet energy exceeds this (default `{ percentile = 90, floor = 1e-6 }`).
    pub energy_split: Option<ThresholdFile>,
    /// Merge when the wavelet energy is below this (default `{ percentile = 50 }`).
    pub energy_merge: Option<ThresholdFile>,
    /// Split when closer to the surface than this (m, default 0.05).
    pub dist_split: Option<f64>,
    /// Merge when farther from the surface than this (m, default 0.1).
    pub dist_merge: Option<f64>,
    /// Surface detector (default `offset`).
    pub surface: Option<SurfaceDetectorName>,
    /// Threshold of the `offset` detector, a fraction of the support radius (default 0.2).
    pub surface_threshold: Option<f64>,
    /// Children sit at this fraction of the parent's radius (default 0.8).
    pub split_radius: Option<f64>,
    /// Placement of merged particles (default `volume`).
    pub merge_weighting: Option<MergeWeightingName>,
    /// Steps a new particle waits before another event (default 20).
    pub min_age: Option<u32>,
    /// Refine every this many steps (default 1).
    pub interval: Option<u32>,
    /// Steps over which an event hands its mass over (default 20; 1 = instantaneous).
    pub blend_steps: Option<u32>,
    /// Merge only when every Small neighbour may merge too (default true).
    pub merge_whole_neighborhood: Option<bool>,
    /// Split and merge also particles whose support reaches a wall (default false).
    pub near_wall_events: Option<bool>,
    /// Children per split (default 3).
    pub split_count: Option<u32>,
    /// Refine at material interfaces: the wavelet transform of the material indicator
    /// (default false; [`sph_wavelet::criterion::interface`]).
    pub interface: Option<bool>,
    /// With `interface`: split when the indicator `chi` exceeds this (default 0).
    pub interface_split: Option<f64>,
    /// With `interface`: merge only when `chi` is at most this (default 0).
    pub interface_merge: Option<f64>,
}

/// Surface-tension force models ([`sph_core::SurfaceTensionModel`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceTensionModelName {
    /// Müller et al. 2003, the paper's (default).
    Mueller2003,
    /// Continuum surface force, Brackbill et al. 1992.
    Brackbill1992,
}

/// `[surface_tension]` (SPEC §4): the fields of [`sph_core::SurfaceTensionConfig`]. Absent
/// keys take the config's defaults.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceTensionFile {
    /// Surface tension coefficient sigma (N/m, default 0.0728).
    pub sigma: Option<f64>,
    /// Surface particles have `|grad c| h` above this (dimensionless, default 0.5).
    pub threshold: Option<f64>,
    /// Air resistance coefficient c_air (1/s, default 0).
    pub air_resistance: Option<f64>,
    /// Force model (default `brackbill1992`, `SurfaceTensionModel::default`).
    pub model: Option<SurfaceTensionModelName>,
}

/// Per-particle fields a recording can hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FieldName {
    /// `|v|` (m/s).
    Speed,
    /// `vx`, `vy`, `vz` (m/s).
    Velocity,
    /// Density (kg/m^3).
    Density,
    /// Pressure (Pa).
    Pressure,
    /// 0 for Large, 1 for Small.
    Layer,
    /// Mass (kg).
    Mass,
    /// Particle id (exact below 2^24).
    Id,
    /// Material index.
    Material,
    /// Wavelet energy (J), from the adaptivity pass.
    WaveletEnergy,
    /// Distance to the surface (m), from the adaptivity pass.
    SurfaceDistance,
    /// Surface flag (1 on the surface) of the adaptivity pass's detector (eq 12).
    Surface,
    /// Material-interface indicator `chi`, from the adaptivity pass with `interface = true`.
    MaterialInterface,
    /// Surface flag (1 where `|grad c| h` is above the threshold) of the colour field.
    ColourSurface,
    /// Colour field `c`, from the surface-tension pass.
    Colour,
    /// Colour-field gradient `grad c` (`colour_grad_x`, `_y`, `_z`, 1/m).
    ColourGradient,
    /// Colour-field Laplacian (1/m^2).
    ColourLaplacian,
    /// Curvature (1/m) of the `brackbill1992` model.
    Curvature,
}

/// `[output]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputFile {
    /// Recording path (default: the scene file's name with `.mcap`, in the current folder).
    pub path: Option<String>,
    /// Per-particle fields besides x, y, z (default speed, density, pressure, layer).
    pub fields: Option<Vec<FieldName>>,
}
