//! Surface tension from the colour field and the paper's air resistance (§5, Algorithm 3;
//! SPEC §4).
//!
//! A scene with a `[surface_tension]` table maps it onto [`SurfaceTensionConfig`] and calls
//! [`SurfaceTensionConfig::install`], which builds:
//!
//! - the [`ColourFieldPass`] (`"colour field"`, Algorithm 2 line 1): colour field `c`, its
//!   gradient `n` and Laplacian, surface flags, and for the CSF model the curvature;
//! - when `sigma > 0`, the surface-tension force of the chosen [`SurfaceTensionModel`]
//!   (Algorithm 3 line 1);
//! - when `air_resistance > 0`, the [`AirResistancePass`] (Algorithm 2 line 7, Algorithm 3
//!   lines 2-4).
//!
//! A scene without the table calls nothing here, so none of these is built or run.
//!
//! **Materials (issue #8).** In a scene with [`crate::Material`]s (`SimParams::materials`
//! not empty) the force on particle `i` uses the coefficient `sigma_k` of its own material
//! `k` ([`Coefficient::PerMaterial`], `Material::surface_tension`), and
//! [`SurfaceTensionConfig::sigma`] is not read; a single-fluid scene keeps the one `sigma`
//! ([`Coefficient::Uniform`], the unchanged code path). Both force models are per-particle
//! (`f_i` depends on `i`'s own colour-field quantities, it is not a sum of pair terms), so
//! there is no pair coefficient to symmetrise: neither form is pair-antisymmetric, so neither
//! conserves momentum by construction with one `sigma` either, and a per-particle `sigma_i`
//! does not change that. A material with `sigma_k = 0` gets no force at all.
//!
//! Not modelled: the *interfacial* tension between two liquids. The colour field counts every
//! fluid particle alike, so where two materials touch `c` stays near 1, no particle is
//! flagged as surface and no force acts; only the liquid-air surface of each material is
//! under tension. A liquid-liquid interface would need a colour function that tells the
//! materials apart (the two-phase indicator of Brackbill et al. 1992) and a coefficient per
//! pair of materials `sigma_ab`; contact angles at walls are not modelled either.
//!
//! ```
//! use sph_core::{Domain, FluidBlock, Layer, SimParams, SimulationBuilder, Vec3};
//! use sph_core::{SurfaceTensionConfig, SurfaceTensionModel};
//! let mut params = SimParams::new(Domain::new(Vec3::splat(-0.1), Vec3::splat(0.1)), 0.01);
//! params.gravity = Vec3::ZERO;
//! let mut sim = SimulationBuilder::new(params)
//!     .fluid_block(FluidBlock { min: Vec3::splat(-0.03), max: Vec3::splat(0.03),
//!                               layer: Layer::Large, velocity: Vec3::ZERO, material: 0 })
//!     .build()?;
//! let st = SurfaceTensionConfig { sigma: 0.0728, air_resistance: 5.0, ..Default::default() };
//! st.install(&mut sim)?;
//! assert!(sim.pipeline().contains(&"colour field"));
//! sim.step()?;
//! assert!(sim.timings().ran("air resistance"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! [`AirResistancePass`]: crate::air_resistance::AirResistancePass

mod brackbill1992;
mod colour;
mod mueller2003;

pub use brackbill1992::Brackbill1992Tension;
pub use colour::{COLOUR_FIELD, ColourColumns, ColourFieldPass, ColourKernel};
pub use mueller2003::Mueller2003Tension;

use crate::air_resistance::AirResistancePass;
use crate::math::Real;
use crate::params::{ParamError, SimParams};
use crate::pass::Force;
use crate::simulation::Simulation;

/// Which surface-tension force acts on the surface particles.
///
/// The default is [`SurfaceTensionModel::Brackbill1992`], not the paper's MCG03 model: on
/// a free drop (`examples/droplet.rs`, R/s = 6, zero gravity) the MCG03 curvature
/// `-lap(c)/|n|` is dominated by the truncation of the colour field at the free surface (it
/// is large even on a flat surface), so the pressure inside a drop came out near
/// `10 sigma/R` instead of Laplace's `2 sigma/R` and the drop broke up within 3 s; the CSF
/// model gives the Laplace pressure and the Rayleigh period (see
/// `tests/surface_tension_droplet.rs`). `model = "mueller2003"` keeps the paper's model.
///
/// MCG03: Müller, Charypar, Gross 2003, SCA '03, eq 19.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SurfaceTensionModel {
    /// Müller, Charypar & Gross 2003, eq 19: `f = -sigma lap(c) n/|n|`. The paper's model
    /// (`model = "mueller2003"`); not usable on free drops (see above).
    Mueller2003,
    /// Continuum surface force, Brackbill, Kothe & Zemach 1992 / Morris 2000:
    /// `f = 2 sigma kappa n`, `kappa = -div(n/|n|)` (`model = "brackbill1992"`, the default).
    #[default]
    Brackbill1992,
}

impl SurfaceTensionModel {
    /// Every model.
    pub const ALL: [SurfaceTensionModel; 2] = [Self::Mueller2003, Self::Brackbill1992];

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Mueller2003 => "mueller2003",
            Self::Brackbill1992 => "brackbill1992",
        }
    }

    /// Parses a scene-file name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Name of the force in the pipeline and timing report.
    pub fn force_name(self) -> &'static str {
        match self {
            Self::Mueller2003 => mueller2003::NAME,
            Self::Brackbill1992 => brackbill1992::NAME,
        }
    }
}

impl std::fmt::Display for SurfaceTensionModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Where a surface-tension force takes its coefficient `sigma` (N/m) from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Coefficient {
    /// One `sigma` for every particle (a single-fluid scene).
    Uniform(Real),
    /// Each particle the `surface_tension` of its own material
    /// ([`crate::Material::surface_tension`], read from `SimParams::materials` at every step);
    /// 0 in a scene without materials.
    PerMaterial,
}

impl Coefficient {
    /// `sigma_k` for every material index `k < params.material_count()`.
    pub fn table(self, params: &SimParams) -> Vec<Real> {
        match self {
            Self::Uniform(sigma) => vec![sigma; params.material_count()],
            Self::PerMaterial if params.materials.is_empty() => vec![0.0],
            Self::PerMaterial => params.materials.iter().map(|m| m.surface_tension).collect(),
        }
    }
}

/// The `[surface_tension]` table of a scene (after the CLI has merged and parsed it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceTensionConfig {
    /// Surface tension coefficient `sigma` (N/m; water at 20 °C: 0.0728) of a single-fluid
    /// scene. `0` builds no force. Default 0.0728. Not read in a scene with materials: each
    /// particle then takes its material's `surface_tension` (module docs).
    pub sigma: Real,
    /// Surface threshold, dimensionless: a particle is a surface particle when
    /// `|n_i| h_i > threshold`, `n_i = grad c` (1/m) and `h_i` its support radius (m).
    /// Interior particles of a regular lattice have `|n| h` near 0, particles on a flat free
    /// surface about 1.5-2. Default 0.5. Allowed: (0, 100].
    pub threshold: Real,
    /// Air-resistance coefficient `c_air` (1/s) of Algorithm 3: surface particles moving out
    /// of the fluid get the acceleration `-c_air (d . v) d`. `0` builds no pass. Default 0.
    pub air_resistance: Real,
    /// The force model. Default [`SurfaceTensionModel::Brackbill1992`].
    pub model: SurfaceTensionModel,
}

impl Default for SurfaceTensionConfig {
    fn default() -> Self {
        Self {
            sigma: 0.0728,
            threshold: 0.5,
            air_resistance: 0.0,
            model: SurfaceTensionModel::default(),
        }
    }
}

impl SurfaceTensionConfig {
    /// Checks ranges; errors name the field (`surface_tension.sigma`), value and range.
    pub fn validate(&self) -> Result<(), ParamError> {
        let finite_nonneg = |field, v: Real| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(ParamError::new(field, v, "must be a finite number >= 0"))
            }
        };
        finite_nonneg("surface_tension.sigma", self.sigma)?;
        finite_nonneg("surface_tension.air_resistance", self.air_resistance)?;
        if !(self.threshold.is_finite() && self.threshold > 0.0 && self.threshold <= 100.0) {
            return Err(ParamError::new(
                "surface_tension.threshold",
                self.threshold,
                "must be in (0, 100] (dimensionless |grad c| h)",
            ));
        }
        Ok(())
    }

    /// The coefficient the force of a simulation with `params` uses: the materials' own in a
    /// scene with materials, else `sigma`.
    pub fn coefficient(&self, params: &SimParams) -> Coefficient {
        if params.materials.is_empty() {
            Coefficient::Uniform(self.sigma)
        } else {
            Coefficient::PerMaterial
        }
    }

    /// Validates, registers the colour-field columns and adds the colour-field pass, the
    /// surface-tension force (if some particle's `sigma` is `> 0`, see
    /// [`SurfaceTensionConfig::coefficient`]) and the air-resistance pass (if
    /// `air_resistance > 0`) to `sim`. Call it once, after the other forces and passes of
    /// the scene (air resistance comes after split/merge in Algorithm 2).
    pub fn install(&self, sim: &mut Simulation) -> Result<(), ParamError> {
        self.validate()?;
        let sigma = self.coefficient(sim.params());
        let any_tension = sigma.table(sim.params()).iter().any(|&s| s > 0.0);
        let cols = ColourColumns::register(sim.particles_mut());
        let csf = self.model == SurfaceTensionModel::Brackbill1992;
        sim.add_pass(Box::new(ColourFieldPass::new(cols, self.threshold, csf)));
        if any_tension {
            let force: Box<dyn Force> = match self.model {
                SurfaceTensionModel::Mueller2003 => Box::new(Mueller2003Tension::new(sigma, cols)),
                SurfaceTensionModel::Brackbill1992 => {
                    Box::new(Brackbill1992Tension::new(sigma, cols))
                }
            };
            sim.add_force(force);
        }
        if self.air_resistance > 0.0 {
            sim.add_pass(Box::new(AirResistancePass::new(self.air_resistance, cols)));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_field_and_value() {
        SurfaceTensionConfig::default().validate().unwrap();
        let e = SurfaceTensionConfig {
            sigma: -1.0,
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "surface_tension.sigma");
        assert!(e.to_string().contains("-1"), "{e}");
        let e = SurfaceTensionConfig {
            threshold: 0.0,
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "surface_tension.threshold");
        let e = SurfaceTensionConfig {
            air_resistance: Real::NAN,
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "surface_tension.air_resistance");
    }

    #[test]
    fn model_names_round_trip() {
        for m in SurfaceTensionModel::ALL {
            assert_eq!(SurfaceTensionModel::from_name(m.name()), Some(m));
        }
        assert_eq!(SurfaceTensionModel::from_name("akinci"), None);
    }
}
