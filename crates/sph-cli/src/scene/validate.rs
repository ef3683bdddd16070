//! [`SceneFile`] → [`Scene`]: every range and relation, checked once (ripgrep's `HiArgs`).
//!
//! Independent range checks are collected so that one `sph check` lists every bad value;
//! checks that need valid values (shapes inside the domain, particle counts, the stability
//! limit) run only once those pass.

use super::estimate::{self, human_bytes};
use super::file::*;
use super::{
    Adaptivity, FieldError, FluidRegion, FluidShape, InterfaceMode, Output, Provider, Scene,
    SceneError, SolidRegion, TaylorGreen,
};
use sph_core::refine::MergeWeighting;
use sph_core::shifting::ShiftingConfig;
use sph_core::{
    DensityMethod, Domain, KernelKind, Layer, Material, NegativePressure, Real, SimParams, Solid,
    TimeStepping, TwoScaleForm, Vec3,
};
use sph_core::{EnergyCheck, LeavingDomain, RunChecks};
use sph_core::{SurfaceTensionConfig, SurfaceTensionModel};
use sph_wavelet::criterion::{SurfaceDetector, WaveletForm};
use sph_wavelet::{AdaptivityConfig, EnergyThreshold, InterfaceThresholds};
use std::fmt::Display;

/// An allowed interval, printed the way the docs write it.
#[derive(Clone, Copy)]
struct Range {
    lo: Real,
    hi: Real,
    lo_open: bool,
    hi_open: bool,
}

impl Range {
    const POSITIVE: Range = Range::new(0.0, Real::INFINITY, true, true);
    const NON_NEGATIVE: Range = Range::new(0.0, Real::INFINITY, false, true);

    const fn new(lo: Real, hi: Real, lo_open: bool, hi_open: bool) -> Self {
        Self {
            lo,
            hi,
            lo_open,
            hi_open,
        }
    }

    const fn closed(lo: Real, hi: Real) -> Self {
        Self::new(lo, hi, false, false)
    }

    fn contains(&self, v: Real) -> bool {
        v.is_finite()
            && (if self.lo_open {
                v > self.lo
            } else {
                v >= self.lo
            })
            && (if self.hi_open {
                v < self.hi
            } else {
                v <= self.hi
            })
    }
}

impl Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let hi = if self.hi.is_infinite() {
            "inf".to_string()
        } else {
            self.hi.to_string()
        };
        write!(
            f,
            "must be a finite number in {}{}, {}{}",
            if self.lo_open { '(' } else { '[' },
            self.lo,
            hi,
            if self.hi_open { ')' } else { ']' }
        )
    }
}

/// Collects field errors.
#[derive(Default)]
struct Check {
    errors: Vec<FieldError>,
}

impl Check {
    fn fail(&mut self, field: impl Into<String>, value: impl Display, allowed: impl Into<String>) {
        self.errors.push(FieldError {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        });
    }

    /// `v` when it lies in `range`; records an error otherwise.
    fn range(&mut self, field: &str, v: Real, range: Range) -> Real {
        if !range.contains(v) {
            self.fail(field, v, range.to_string());
        }
        v
    }

    /// An optional value with a default.
    fn opt(&mut self, field: &str, v: Option<Real>, default: Real, range: Range) -> Real {
        v.map_or(default, |v| self.range(field, v, range))
    }

    fn vec(&mut self, field: &str, v: Vec3File) -> Vec3 {
        if v.iter().any(|c| !c.is_finite()) {
            self.fail(field, fmt_vec(v), "every component must be a finite number");
        }
        Vec3::from_array(v)
    }

    /// A box with finite corners and `max > min` on every axis.
    fn aabb(&mut self, field: &str, min: Vec3File, max: Vec3File) -> (Vec3, Vec3) {
        let (lo, hi) = (
            self.vec(&format!("{field}.min"), min),
            self.vec(&format!("{field}.max"), max),
        );
        if lo.is_finite() && hi.is_finite() {
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                if hi[k] <= lo[k] {
                    self.fail(
                        format!("{field}.max"),
                        fmt_vec(max),
                        format!(
                            "must exceed min = {} on every axis ({axis} does not)",
                            fmt_vec(min)
                        ),
                    );
                    break;
                }
            }
        }
        (lo, hi)
    }

    fn finish(&mut self) -> Result<(), SceneError> {
        if self.errors.is_empty() {
            Ok(())
        } else {
            Err(SceneError::Invalid(std::mem::take(&mut self.errors)))
        }
    }
}

fn fmt_vec(v: impl Into<[Real; 3]>) -> String {
    let v = v.into();
    format!("[{}, {}, {}]", v[0], v[1], v[2])
}

fn layer(l: LayerName) -> Layer {
    match l {
        LayerName::Large => Layer::Large,
        LayerName::Small => Layer::Small,
    }
}

fn inside(domain: &Domain, min: Vec3, max: Vec3) -> bool {
    (0..3).all(|k| min[k] >= domain.min[k] - 1e-12 && max[k] <= domain.max[k] + 1e-12)
}

fn overlap(a: &FluidShape, b: &FluidShape) -> bool {
    let closest = |min: Vec3, max: Vec3, c: Vec3| c.clamp(min, max);
    match (*a, *b) {
        (FluidShape::Box { min: a0, max: a1 }, FluidShape::Box { min: b0, max: b1 }) => {
            (0..3).all(|k| a0[k] < b1[k] && b0[k] < a1[k])
        }
        (
            FluidShape::Sphere {
                center: c,
                radius: r,
            },
            FluidShape::Box { min, max },
        )
        | (
            FluidShape::Box { min, max },
            FluidShape::Sphere {
                center: c,
                radius: r,
            },
        ) => (closest(min, max, c) - c).length() < r,
        (
            FluidShape::Sphere {
                center: c0,
                radius: r0,
            },
            FluidShape::Sphere {
                center: c1,
                radius: r1,
            },
        ) => (c0 - c1).length() < r0 + r1,
    }
}

/// Validates `file`.
pub(super) fn validate(file: SceneFile, toml: String) -> Result<Scene, SceneError> {
    let mut c = Check::default();

    // [domain]
    let (dmin, dmax) = c.aabb("domain", file.domain.min, file.domain.max);
    let domain = Domain::new(dmin, dmax).with_periodic(file.domain.periodic);

    // [fluid]
    let f = &file.fluid;
    let spacing = c.range("fluid.spacing", f.spacing, Range::POSITIVE);
    let support_factor = c.opt(
        "fluid.support_factor",
        f.support_factor,
        2.0,
        Range::closed(1.0, 5.0),
    );
    let neighbor_skin = c.opt(
        "fluid.neighbor_skin",
        f.neighbor_skin,
        SimParams::new(domain, spacing).neighbor_skin,
        Range::closed(0.0, 1.0),
    );
    let interface_sweeps = f.interface_sweeps.unwrap_or(0);
    if interface_sweeps > sph_core::params::MAX_INTERFACE_SWEEPS {
        c.fail(
            "fluid.interface_sweeps",
            interface_sweeps,
            format!(
                "an integer in [0, {}]",
                sph_core::params::MAX_INTERFACE_SWEEPS
            ),
        );
    }
    let rest_density = c.opt(
        "fluid.rest_density",
        f.rest_density,
        1000.0,
        Range::new(0.0, 1e6, true, false),
    );
    let viscosity = c.opt("fluid.viscosity", f.viscosity, 0.0, Range::NON_NEGATIVE);
    let alpha = c.opt(
        "fluid.artificial_viscosity",
        f.artificial_viscosity,
        0.02,
        Range::closed(0.0, 1.0),
    );
    let jitter = c.opt("fluid.jitter", f.jitter, 0.0, Range::closed(0.0, 0.5));
    let background_pressure = c.opt(
        "fluid.background_pressure",
        f.background_pressure,
        0.0,
        Range::NON_NEGATIVE,
    );
    let shifting_surface = c.opt(
        "fluid.shifting_surface",
        f.shifting_surface,
        ShiftingConfig::default().free_surface_divergence,
        Range::new(0.0, 3.0, false, true),
    );
    if let (None, Some(t)) = (f.shifting, f.shifting_surface) {
        c.fail(
            "fluid.shifting_surface",
            t,
            "is used only with particle shifting; set fluid.shifting too, or remove it",
        );
    }
    let shifting = f.shifting.map(|a| ShiftingConfig {
        coefficient: c.range("fluid.shifting", a, Range::new(0.0, 10.0, true, false)),
        free_surface_divergence: shifting_surface,
        ..ShiftingConfig::default()
    });
    let energy_gain = c.opt(
        "checks.energy_gain",
        file.checks.energy_gain,
        DEFAULT_ENERGY_GAIN,
        Range::closed(0.0, 10.0),
    );
    let wall_penetration = c.opt(
        "checks.wall_penetration",
        file.checks.wall_penetration,
        sph_core::checks::DEFAULT_WALL_PENETRATION,
        Range::closed(0.0, 100.0),
    );
    let gravity = c.vec("fluid.gravity", f.gravity.unwrap_or([0.0, 0.0, -9.81]));
    if let Some(v) = f.speed_of_sound {
        c.range("fluid.speed_of_sound", v, Range::POSITIVE);
    }
    if let Some(v) = f.stiffness {
        c.range("fluid.stiffness", v, Range::POSITIVE);
    }
    if let (Some(a), Some(b)) = (f.speed_of_sound, f.stiffness) {
        c.fail(
            "fluid.stiffness",
            b,
            format!("set either fluid.speed_of_sound (here {a}) or fluid.stiffness, not both"),
        );
    }
    if spacing.is_finite() && dmin.is_finite() && dmax.is_finite() {
        let smallest = (dmax - dmin).min_element();
        if spacing > smallest && smallest > 0.0 {
            c.fail(
                "fluid.spacing",
                spacing,
                format!("must be smaller than the domain's shortest edge, {smallest} m"),
            );
        }
    }
    let sigma = file
        .surface_tension
        .as_ref()
        .map(|st| st.sigma.unwrap_or(SurfaceTensionConfig::default().sigma));
    let materials = materials(&mut c, &file.materials, sigma);
    if let Some(v) = file.surface_tension.as_ref().and_then(|st| st.sigma)
        && !file.materials.is_empty()
        && file.materials.iter().all(|m| m.surface_tension.is_some())
    {
        c.fail(
            "surface_tension.sigma",
            v,
            "is only the default of [[material]] surface_tension in a scene with materials, and every material sets its own; remove it",
        );
    }
    if !materials.is_empty() {
        for (key, v) in [
            ("fluid.rest_density", f.rest_density),
            ("fluid.viscosity", f.viscosity),
        ] {
            if let Some(v) = v {
                c.fail(
                    key,
                    v,
                    "is set per [[material]] in a scene with materials; remove it from [fluid]",
                );
            }
        }
    }
    let mut fluid = Vec::new();
    for (i, b) in f.boxes.iter().enumerate() {
        let name = format!("fluid.box[{i}]");
        let (min, max) = c.aabb(&name, b.min, b.max);
        let velocity = c.vec(&format!("{name}.velocity"), b.velocity.unwrap_or_default());
        let taylor_green = b.taylor_green.as_ref().map(|tg| TaylorGreen {
            amplitude: c.range(
                &format!("{name}.taylor_green.amplitude"),
                tg.amplitude,
                Range::NON_NEGATIVE,
            ),
            length: c.range(
                &format!("{name}.taylor_green.length"),
                tg.length,
                Range::POSITIVE,
            ),
        });
        let interface_mode = b.interface_mode.as_ref().map(|m| InterfaceMode {
            amplitude: c.range(
                &format!("{name}.interface_mode.amplitude"),
                m.amplitude,
                Range::NON_NEGATIVE,
            ),
            wavelength: c.range(
                &format!("{name}.interface_mode.wavelength"),
                m.wavelength,
                Range::POSITIVE,
            ),
            height: c.range(
                &format!("{name}.interface_mode.height"),
                m.height,
                Range::new(Real::NEG_INFINITY, Real::INFINITY, true, true),
            ),
        });
        let material = material_index(&mut c, &name, b.material.as_deref(), &materials);
        fluid.push(FluidRegion {
            name,
            material,
            shape: FluidShape::Box { min, max },
            velocity,
            taylor_green,
            interface_mode,
            layer: layer(b.layer),
        });
    }
    for (i, s) in f.spheres.iter().enumerate() {
        let name = format!("fluid.sphere[{i}]");
        let center = c.vec(&format!("{name}.center"), s.center);
        let radius = c.range(&format!("{name}.radius"), s.radius, Range::POSITIVE);
        let velocity = c.vec(&format!("{name}.velocity"), s.velocity.unwrap_or_default());
        let material = material_index(&mut c, &name, s.material.as_deref(), &materials);
        fluid.push(FluidRegion {
            name,
            material,
            shape: FluidShape::Sphere { center, radius },
            velocity,
            taylor_green: None,
            interface_mode: None,
            layer: layer(s.layer),
        });
    }
    if fluid.is_empty() {
        c.fail(
            "fluid",
            "no shapes",
            "the scene has no fluid: add a [[fluid.box]] or a [[fluid.sphere]]",
        );
    }

    // [solid]
    let mut solids = Vec::new();
    for (i, t) in file.solid.tank.iter().enumerate() {
        let name = format!("solid.tank[{i}]");
        let (min, max) = c.aabb(&name, t.min, t.max);
        solids.push(SolidRegion {
            name,
            solid: Solid::Tank {
                min,
                max,
                open_top: t.open_top.unwrap_or(true),
            },
        });
    }
    for (i, b) in file.solid.boxes.iter().enumerate() {
        let name = format!("solid.box[{i}]");
        let (min, max) = c.aabb(&name, b.min, b.max);
        solids.push(SolidRegion {
            name,
            solid: Solid::Block { min, max },
        });
    }

    // [time]
    let t = &file.time;
    let cfl_limit = c.opt(
        "time.cfl_limit",
        t.cfl_limit,
        1.0,
        Range::new(0.0, 10.0, true, false),
    );
    let max_dt = c.opt("time.max_dt", t.max_dt, 1e-2, Range::POSITIVE);
    let end_time = c.opt("time.end_time", t.end_time, 1.0, Range::POSITIVE);
    let frame_rate = c.opt(
        "time.frame_rate",
        t.frame_rate,
        30.0,
        Range::new(0.0, 1e5, true, false),
    );
    let time_stepping = match (t.dt, t.cfl) {
        (Some(dt), None) => TimeStepping::Fixed(c.range("time.dt", dt, Range::POSITIVE)),
        (None, cfl) => TimeStepping::Adaptive {
            cfl: c.opt(
                "time.cfl",
                cfl,
                0.4,
                Range::new(0.0, cfl_limit.max(0.0), true, false),
            ),
            max_dt,
        },
        (Some(dt), Some(cfl)) => {
            c.fail("time.cfl", cfl, format!("set either time.dt (here {dt}, a fixed step) or time.cfl (adaptive steps), not both"));
            TimeStepping::Fixed(dt)
        }
    };
    if end_time.is_finite() && frame_rate.is_finite() && end_time * frame_rate > 1e6 {
        c.fail(
            "time.frame_rate",
            frame_rate,
            format!(
                "{} frames over {end_time} s is more than the 1,000,000 a recording may hold",
                end_time * frame_rate
            ),
        );
    }

    // [adaptivity] and [surface_tension]: the passes' own configs, checked by their own
    // `validate()`, whose field paths are already the scene's.
    let seed = file.seed.unwrap_or(0);
    let adaptivity = file.adaptivity.as_ref().map(|a| {
        let (config, split_count) = adaptivity_config(a, seed);
        if let Err(e) = config.validate() {
            // The config prints thresholds as Rust values; show them as the scene writes them.
            let scene_style = |text: String| {
                [config.energy_split, config.energy_merge]
                    .iter()
                    .fold(text, |t, th| {
                        t.replace(&format!("{th:?}"), &fmt_threshold(*th))
                    })
            };
            c.fail(e.field, scene_style(e.value), scene_style(e.allowed));
        }
        if let (Some(SurfaceDetectorName::Implicit), Some(t)) = (a.surface, a.surface_threshold) {
            c.fail(
                "adaptivity.surface_threshold",
                t,
                "is used only by surface = \"offset\"; remove it for surface = \"implicit\"",
            );
        }
        if !a.interface.unwrap_or(false) {
            for (key, v) in [
                ("adaptivity.interface_split", a.interface_split),
                ("adaptivity.interface_merge", a.interface_merge),
            ] {
                if let Some(v) = v {
                    c.fail(key, v, "is used only with adaptivity.interface = true");
                }
            }
        }
        if a.interface == Some(true) && file.materials.len() < 2 {
            c.fail(
                "adaptivity.interface",
                true,
                format!(
                    "needs at least two [[material]] tables (the scene has {}): a single fluid has no material interface",
                    file.materials.len()
                ),
            );
        }
        if !(2..=64).contains(&split_count) {
            c.fail(
                "adaptivity.split_count",
                split_count,
                "must be an integer in [2, 64]",
            );
        }
        Adaptivity {
            config,
            split_count,
        }
    });
    let surface_tension = file.surface_tension.as_ref().map(|s| {
        let config = surface_tension_config(s);
        if let Err(e) = config.validate() {
            c.fail(e.field, e.value, e.allowed);
        }
        config
    });

    // [output]
    let fields = file.output.fields.clone().unwrap_or_else(|| {
        let mut v = vec![
            FieldName::Speed,
            FieldName::Density,
            FieldName::Pressure,
            FieldName::Layer,
        ];
        // Foxglove colours a multi-fluid recording by material.
        if file.materials.len() > 1 {
            v.push(FieldName::Material);
        }
        v
    });
    for (i, f) in fields.iter().enumerate() {
        if fields[..i].contains(f) {
            c.fail(
                format!("output.fields[{i}]"),
                format!("\"{}\"", f.name()),
                "is listed twice",
            );
        }
        let (a, st) = (adaptivity.is_some(), surface_tension.is_some());
        let missing = match f.provider() {
            Provider::Core => None,
            Provider::Adaptivity => (!a).then_some("the [adaptivity] table"),
            Provider::SurfaceTension => (!st).then_some("the [surface_tension] table"),
        };
        if let Some(table) = missing {
            c.fail(
                format!("output.fields[{i}]"),
                format!("\"{}\"", f.name()),
                format!("needs {table} (no pass computes it otherwise)"),
            );
        }
    }
    if file
        .output
        .path
        .as_deref()
        .is_some_and(|p| p.trim().is_empty())
    {
        c.fail("output.path", "\"\"", "must not be empty");
    }
    let output = Output {
        path: file.output.path.as_ref().map(Into::into),
        fields,
    };
    c.finish()?;

    // Relations between valid values.
    for r in &fluid {
        let (min, max) = r.shape.bounds();
        if !inside(&domain, min, max) {
            c.fail(
                &r.name,
                format!("{} .. {}", fmt_vec(min), fmt_vec(max)),
                format!(
                    "must lie inside the domain {} .. {}",
                    fmt_vec(dmin),
                    fmt_vec(dmax)
                ),
            );
        }
    }
    for (i, a) in fluid.iter().enumerate() {
        if let Some(b) = fluid[..i].iter().find(|b| overlap(&a.shape, &b.shape)) {
            c.fail(
                &a.name,
                format!("{:?}", a.shape),
                format!("overlaps {}; fluid shapes must not overlap", b.name),
            );
        }
    }
    c.finish()?;

    let split_count = adaptivity.map_or(3, |a| a.split_count);
    let mut params = SimParams::new(domain, spacing);
    params.kernel = match f.kernel.unwrap_or(KernelName::CubicSpline) {
        KernelName::Mueller2003 => KernelKind::Mueller2003,
        KernelName::CubicSpline => KernelKind::CubicSpline,
        KernelName::WendlandC2 => KernelKind::WendlandC2,
    };
    params.support_factor = support_factor;
    params.neighbor_skin = neighbor_skin;
    params.interface_sweeps = interface_sweeps;
    params.split_count = split_count;
    params.gravity = gravity;
    params.time_stepping = time_stepping;
    params.cfl_limit = cfl_limit;
    params.fluid.rest_density = rest_density;
    params.fluid.viscosity = viscosity;
    // With materials, `fluid` holds the reference material (the densest, the first of equals):
    // rho_ref of the lattice masses; with one material, that material itself.
    if let Some(m) = materials.iter().reduce(|a, b| {
        if b.rest_density > a.rest_density {
            b
        } else {
            a
        }
    }) {
        params.fluid.rest_density = m.rest_density;
        params.fluid.viscosity = m.viscosity;
    }
    params.materials = materials;
    params.fluid.artificial_viscosity = alpha;
    params.fluid.background_pressure = background_pressure;
    params.fluid.negative_pressure = match f.negative_pressure {
        Some(NegativePressureName::Keep) => NegativePressure::Keep,
        _ => NegativePressure::Clamp,
    };
    params.form = match f.form {
        Some(FormName::Paper) => TwoScaleForm::Paper,
        _ => TwoScaleForm::Conservative,
    };
    // Splits and merges rearrange mass locally: with summation every event jolts the
    // pressure of its neighbours, so adaptive scenes evolve density by default.
    let continuity = match f.density {
        Some(DensityName::Continuity) => true,
        Some(DensityName::Summation) => false,
        // Several materials: continuity too (the summation's free-surface deficiency and
        // odd-even interface mode cost 4-8 % of each layer's hydrostatic pressure at 1:10,
        // continuity 1 %; crates/sph-core/tests/multifluid.rs).
        None => adaptivity.is_some() || file.materials.len() >= 2,
    };
    if let (false, Some(d)) = (continuity, f.density_diffusion) {
        return Err(SceneError::invalid(
            "fluid.density_diffusion",
            d,
            "applies to fluid.density = \"continuity\" only",
        ));
    }
    if continuity {
        params.density_method = DensityMethod::Continuity {
            diffusion: f.density_diffusion.unwrap_or(0.1),
        };
    }

    // Speed of sound: given, from the stiffness, or 10 x the expected top speed (SPEC §1).
    let motion = Motion::of(&fluid, gravity);
    let mut warnings = Vec::new();
    params.fluid.speed_of_sound = match (f.speed_of_sound, f.stiffness) {
        (Some(c0), _) => c0,
        (None, Some(b)) => (7.0 * b / rest_density).sqrt(),
        (None, None) if motion.top_speed > 0.0 => 10.0 * motion.top_speed,
        (None, None) => {
            return Err(SceneError::invalid(
                "fluid.speed_of_sound",
                "missing",
                "cannot be derived: the scene has no gravity and no initial velocity; set fluid.speed_of_sound (m/s) or fluid.stiffness (Pa)",
            ));
        }
    };
    let given = match (f.speed_of_sound, f.stiffness) {
        (Some(v), _) => Some(format!("fluid.speed_of_sound = {v} m/s")),
        (None, Some(b)) => Some(format!(
            "fluid.stiffness = {b} Pa (c0 = {:.4} m/s)",
            params.fluid.speed_of_sound
        )),
        _ => None,
    };
    if let Some(given) = given {
        warnings.extend(motion.compression_warning(&given, &params));
    }

    // The stability limit of a fixed step, at rest, at the smallest spacing that can occur.
    let layers = params.layers();
    let min_spacing = if adaptivity.is_some() || fluid.iter().any(|r| r.layer == Layer::Small) {
        layers.spacing[1]
    } else {
        layers.spacing[0]
    };
    if let TimeStepping::Fixed(dt) = time_stepping {
        let limit = params.stable_dt(cfl_limit, min_spacing, 0.0, gravity.length());
        if dt > limit {
            return Err(SceneError::invalid(
                "time.dt",
                dt,
                format!(
                    "exceeds the stability limit {limit:.3e} s (CFL: {cfl_limit} x spacing {min_spacing:.4} m / c0 {:.3} m/s; body force: 0.25 sqrt(s/|g|); viscous: 0.125 s^2 rho0/mu); allowed (0, {limit:.3e}]",
                    params.fluid.speed_of_sound
                ),
            ));
        }
    }

    params
        .validate()
        .map_err(|e| SceneError::invalid(core_field(e.field), e.value, e.allowed))?;
    let checks = run_checks(
        &file,
        &params,
        energy_gain,
        wall_penetration,
        adaptivity.is_some(),
    )?;

    // Memory, before anything is allocated.
    // Registered columns: surface, surface_distance, wavelet_energy, refine_birth; colour,
    // 3 gradient components, laplacian, curvature (and surface, shared).
    let extra = adaptivity.map_or(0, |_| 4) + surface_tension.map_or(0, |_| 6);
    let out_cols = 3 + output
        .fields
        .iter()
        .map(|f| f.columns().len() as u64)
        .sum::<u64>();
    let growth = adaptivity.map_or(1, |_| params.split_count as u64 + 1);
    let est = estimate::estimate(&params, &fluid, &solids, extra, out_cols, growth);
    for (r, n) in fluid.iter().zip(&est.per_region) {
        if *n == 0 {
            return Err(SceneError::invalid(
                &r.name,
                format!("{:?}", r.shape),
                format!(
                    "holds no particle at spacing {} m; make it larger than one spacing",
                    layers.spacing[r.layer.index()]
                ),
            ));
        }
    }
    let limit = estimate::system_memory();
    if est.bytes > limit || est.fluid() + est.boundary > u32::MAX as u64 {
        return Err(SceneError::invalid(
            "fluid.spacing",
            spacing,
            format!(
                "gives {} fluid and {} boundary particles, which need about {} bytes ({}); this machine has {} bytes ({}) and ids allow at most {} particles; use a larger spacing or smaller shapes",
                est.fluid(),
                est.boundary,
                est.bytes,
                human_bytes(est.bytes),
                limit,
                human_bytes(limit),
                u32::MAX
            ),
        ));
    }
    if est.grid_cells > sph_core::grid::MAX_CELLS {
        return Err(SceneError::invalid(
            "domain",
            format!("{} .. {}", fmt_vec(dmin), fmt_vec(dmax)),
            format!(
                "needs {} neighbour-grid cells at support {} m; at most {} are allowed: shrink the domain or enlarge fluid.spacing",
                est.grid_cells,
                layers.max_support(),
                sph_core::grid::MAX_CELLS
            ),
        ));
    }

    Ok(Scene {
        description: file.description,
        seed,
        params,
        fluid,
        solids,
        jitter,
        end_time,
        frame_rate,
        adaptivity,
        surface_tension,
        shifting,
        checks,
        output,
        estimate: est,
        warnings,
        toml,
    })
}

/// `checks.energy_gain` by default: 5 % of the free energy at the start. Stable runs of the
/// stress suite's dam break gain at most 0.01 % (tests/stability/cfl_sweep.rs); the failures
/// it catches gain 2 % (an inviscid impact, in its first over-bound step) to 124 % (a jittered
/// start on summation density, in step 1).
const DEFAULT_ENERGY_GAIN: Real = 0.05;

/// `[checks]` onto [`RunChecks`]. The energy check is on by default except where it does not
/// count every energy (surface tension's surface energy, the energy of splits and merges) or
/// has no potential energy (a domain periodic along gravity); there an explicit
/// `energy_gain > 0` is refused with the reason, and 0 turns it off anywhere.
fn run_checks(
    file: &SceneFile,
    params: &SimParams,
    energy_gain: Real,
    wall_penetration: Real,
    adaptive: bool,
) -> Result<RunChecks, SceneError> {
    let not_counted = if file.surface_tension.is_some() {
        Some(
            "the [surface_tension] table: the check does not count surface energy, which a surface-tension flow turns into kinetic energy",
        )
    } else if adaptive {
        Some(
            "the [adaptivity] table: the check does not count the energy a split or merge adds or removes",
        )
    } else if (0..3).any(|k| params.domain.periodic[k] && params.gravity[k] != 0.0) {
        Some("a domain periodic along gravity, where the potential energy is not defined")
    } else {
        None
    };
    let energy = match (file.checks.energy_gain, not_counted) {
        (Some(g), Some(why)) if g > 0.0 => {
            return Err(SceneError::invalid(
                "checks.energy_gain",
                g,
                format!("must be 0 (off) in a scene with {why}"),
            ));
        }
        (_, Some(_)) => None,
        _ if energy_gain == 0.0 => None,
        _ => Some(EnergyCheck::of_free_energy(energy_gain)),
    };
    let checks = RunChecks {
        energy,
        leaving_domain: match file.checks.leaving_domain {
            Some(LeavingName::Error) => LeavingDomain::Fail,
            Some(LeavingName::Remove) | None => LeavingDomain::Remove,
        },
        wall_penetration: (wall_penetration > 0.0).then_some(wall_penetration),
    };
    checks
        .validate(params)
        .map_err(|e| SceneError::invalid(e.field, e.value, e.allowed))?;
    Ok(checks)
}

/// Default display colours of materials without `colour`, by index (repeating).
const PALETTE: [[u8; 3]; 6] = [
    [0x1f, 0x77, 0xb4],
    [0xff, 0x7f, 0x0e],
    [0x2c, 0xa0, 0x2c],
    [0xd6, 0x27, 0x28],
    [0x94, 0x67, 0xbd],
    [0x8c, 0x56, 0x4b],
];

/// `[[material]]` tables onto [`Material`]s. `sigma` is `[surface_tension] sigma` when that
/// table is present: the default of a material's `surface_tension` (each particle's force
/// takes its own material's, `sph_core::surface_tension::Coefficient::PerMaterial`). Without
/// the table a material with `surface_tension > 0` is an error, not silently without force.
fn materials(c: &mut Check, files: &[MaterialFile], sigma: Option<Real>) -> Vec<Material> {
    let mut out: Vec<Material> = Vec::new();
    if files.len() > u16::MAX as usize + 1 {
        c.fail(
            "material",
            files.len(),
            format!("at most {} materials", u16::MAX as usize + 1),
        );
        return out;
    }
    for (k, m) in files.iter().enumerate() {
        let key = |f: &str| format!("material[{k}].{f}");
        if m.name.trim().is_empty() {
            c.fail(key("name"), format!("\"{}\"", m.name), "must not be empty");
        } else if let Some(j) = out.iter().position(|o| o.name == m.name) {
            c.fail(
                key("name"),
                format!("\"{}\"", m.name),
                format!("must be unique; material[{j}] has the same name"),
            );
        }
        let rest_density = c.range(
            &key("rest_density"),
            m.rest_density,
            Range::new(0.0, 1e6, true, false),
        );
        let viscosity = c.opt(&key("viscosity"), m.viscosity, 0.0, Range::NON_NEGATIVE);
        let surface_tension = c.opt(
            &key("surface_tension"),
            m.surface_tension,
            sigma.unwrap_or(0.0),
            Range::NON_NEGATIVE,
        );
        if let (None, Some(v)) = (sigma, m.surface_tension)
            && v > 0.0
        {
            c.fail(
                key("surface_tension"),
                v,
                "needs the [surface_tension] table (it builds the colour field and the force; without it no material gets surface tension); add the table or set 0",
            );
        }
        let colour = match &m.colour {
            None => PALETTE[k % PALETTE.len()],
            Some(text) => parse_colour(text).unwrap_or_else(|| {
                c.fail(
                    key("colour"),
                    format!("\"{text}\""),
                    "must be \"#rrggbb\" with six hexadecimal digits",
                );
                [0, 0, 0]
            }),
        };
        out.push(Material {
            name: m.name.clone(),
            rest_density,
            viscosity,
            surface_tension,
            colour,
        });
    }
    out
}

/// `"#rrggbb"` to sRGB bytes.
fn parse_colour(text: &str) -> Option<[u8; 3]> {
    let hex = text.strip_prefix('#')?;
    if hex.len() != 6 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
    Some([byte(0)?, byte(2)?, byte(4)?])
}

/// The material index of fluid shape `name` from its `material` key.
fn material_index(c: &mut Check, name: &str, key: Option<&str>, materials: &[Material]) -> u16 {
    let names = || {
        materials
            .iter()
            .map(|m| format!("\"{}\"", m.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match key {
        None if materials.len() <= 1 => 0,
        None => {
            c.fail(
                format!("{name}.material"),
                "missing",
                format!("the scene has several materials: name one of {}", names()),
            );
            0
        }
        Some(k) if materials.is_empty() => {
            c.fail(
                format!("{name}.material"),
                format!("\"{k}\""),
                "no [[material]] table defines it; add one or remove the key",
            );
            0
        }
        Some(k) => match materials.iter().position(|m| m.name == k) {
            Some(i) => i as u16,
            None => {
                c.fail(
                    format!("{name}.material"),
                    format!("\"{k}\""),
                    format!("must name a [[material]]: one of {}", names()),
                );
                0
            }
        },
    }
}

/// `[adaptivity]` onto [`AdaptivityConfig`] (absent keys: the config's defaults) and `n`.
fn adaptivity_config(a: &AdaptivityFile, seed: u64) -> (AdaptivityConfig, u32) {
    let d = AdaptivityConfig::default();
    let threshold = |t: Option<ThresholdFile>, default| match t {
        None => default,
        Some(ThresholdFile::Absolute(v)) => EnergyThreshold::Absolute(v),
        Some(ThresholdFile::Percentile(p)) => EnergyThreshold::Percentile {
            percentile: p.percentile,
            floor: p.floor.unwrap_or(0.0),
        },
    };
    let surface = match (a.surface, a.surface_threshold) {
        (Some(SurfaceDetectorName::Implicit), _) => SurfaceDetector::Implicit,
        (_, Some(threshold)) => SurfaceDetector::Offset { threshold },
        _ => d.surface,
    };
    let config = AdaptivityConfig {
        criterion: match a.criterion {
            Some(CriterionName::Paper) => WaveletForm::Paper,
            Some(CriterionName::Relative) => WaveletForm::Relative,
            None => d.criterion,
        },
        energy_split: threshold(a.energy_split, d.energy_split),
        energy_merge: threshold(a.energy_merge, d.energy_merge),
        dist_split: a.dist_split.unwrap_or(d.dist_split),
        dist_merge: a.dist_merge.unwrap_or(d.dist_merge),
        surface,
        split_radius: a.split_radius.unwrap_or(d.split_radius),
        merge_weighting: match a.merge_weighting {
            Some(MergeWeightingName::Volume) => MergeWeighting::Volume,
            Some(MergeWeightingName::Mass) => MergeWeighting::Mass,
            None => d.merge_weighting,
        },
        min_age: a.min_age.unwrap_or(d.min_age),
        interval: a.interval.unwrap_or(d.interval),
        blend_steps: a.blend_steps.unwrap_or(d.blend_steps),
        merge_whole_neighborhood: a
            .merge_whole_neighborhood
            .unwrap_or(d.merge_whole_neighborhood),
        near_wall_events: a.near_wall_events.unwrap_or(d.near_wall_events),
        seed,
        interface: a.interface.unwrap_or(false).then(|| {
            let t = InterfaceThresholds::default();
            InterfaceThresholds {
                split: a.interface_split.unwrap_or(t.split),
                merge: a.interface_merge.unwrap_or(t.merge),
            }
        }),
    };
    (config, a.split_count.unwrap_or(3))
}

/// A threshold as the scene file writes it: `2` or `{ percentile = 90, floor = 0 }`.
fn fmt_threshold(t: EnergyThreshold) -> String {
    match t {
        EnergyThreshold::Absolute(v) => v.to_string(),
        EnergyThreshold::Percentile { percentile, floor } => {
            format!("{{ percentile = {percentile}, floor = {floor} }}")
        }
    }
}

/// `[surface_tension]` onto [`SurfaceTensionConfig`] (absent keys: the config's defaults).
fn surface_tension_config(s: &SurfaceTensionFile) -> SurfaceTensionConfig {
    let d = SurfaceTensionConfig::default();
    SurfaceTensionConfig {
        sigma: s.sigma.unwrap_or(d.sigma),
        threshold: s.threshold.unwrap_or(d.threshold),
        air_resistance: s.air_resistance.unwrap_or(d.air_resistance),
        model: match s.model {
            Some(SurfaceTensionModelName::Mueller2003) => SurfaceTensionModel::Mueller2003,
            Some(SurfaceTensionModelName::Brackbill1992) => SurfaceTensionModel::Brackbill1992,
            None => d.model,
        },
    }
}

/// Scene-file path of a field that `SimParams::validate` names.
fn core_field(field: &str) -> String {
    match field {
        "spacing" | "support_factor" | "gravity" => format!("fluid.{field}"),
        "split_count" => "adaptivity.split_count".into(),
        other => other.into(),
    }
}

/// How fast and how deep the fluid is, for the default speed of sound and its warnings.
struct Motion {
    /// Height of the fluid along gravity (m).
    height: Real,
    /// `|g|` (m/s^2).
    g: Real,
    /// `max(sqrt(2 g H), initial speeds)` (m/s).
    top_speed: Real,
}

impl Motion {
    fn of(fluid: &[FluidRegion], gravity: Vec3) -> Self {
        let g = gravity.length();
        let up = if g > 0.0 { -gravity / g } else { Vec3::Z };
        let (mut lo, mut hi) = (Real::INFINITY, Real::NEG_INFINITY);
        let mut speed: Real = 0.0;
        for r in fluid {
            let (min, max) = r.shape.bounds();
            let corners = (0..8).map(|m| {
                Vec3::new(
                    if m & 1 == 0 { min.x } else { max.x },
                    if m & 2 == 0 { min.y } else { max.y },
                    if m & 4 == 0 { min.z } else { max.z },
                )
            });
            for x in corners {
                lo = lo.min(x.dot(up));
                hi = hi.max(x.dot(up));
            }
            speed = speed.max(
                r.velocity.length()
                    + r.taylor_green.map_or(0.0, |t| t.amplitude)
                    + r.interface_mode.map_or(0.0, |m| m.amplitude),
            );
        }
        let height = if hi > lo { hi - lo } else { 0.0 };
        Self {
            height,
            g,
            top_speed: (2.0 * g * height).sqrt().max(speed),
        }
    }

    /// A warning when the given speed of sound lets the fluid compress by more than 3 % (or
    /// outrun sound), with the value to use instead.
    fn compression_warning(&self, given: &str, p: &SimParams) -> Option<String> {
        let c0 = p.fluid.speed_of_sound;
        let b = p.fluid.stiffness();
        let rho0 = p.fluid.rest_density;
        let hydro = (1.0 + rho0 * self.g * self.height / b).powf(1.0 / 7.0) - 1.0;
        let dynamic = (self.top_speed / c0).powi(2);
        let expected = hydro.max(dynamic);
        if expected <= 0.03 {
            return None;
        }
        let want = 10.0 * self.top_speed;
        let advice = format!(
            "use fluid.speed_of_sound >= {want:.3} m/s (fluid.stiffness >= {:.4e} Pa), 10 x the expected top speed, for about 1 % density error",
            rho0 * want * want / 7.0
        );
        Some(if c0 < self.top_speed {
            format!(
                "{given} is below the expected top speed {:.3} m/s (sqrt(2 g H) for a {:.3} m column under |g| = {} m/s^2): the fluid will compress by about {:.0} % at rest and the run will stop as unstable once particles outrun sound; {advice}",
                self.top_speed,
                self.height,
                self.g,
                100.0 * hydro
            )
        } else {
            format!(
                "{given}: expected compression about {:.1} % (hydrostatic {:.1} % over a {:.3} m column, dynamic {:.1} % at {:.3} m/s); {advice}",
                100.0 * expected,
                100.0 * hydro,
                self.height,
                100.0 * dynamic,
                self.top_speed
            )
        })
    }
}
