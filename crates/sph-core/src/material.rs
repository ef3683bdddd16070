//! Fluid materials of a multi-fluid scene (issue #8).
//!
//! A scene has either no material table, and then one fluid described by
//! [`crate::FluidParams`] (the single-fluid code path, unchanged), or a list of
//! [`Material`]s indexed by the particles' `material` column. With two or more materials the
//! density and pressure passes use the multi-fluid form of [`crate::multifluid`]; with one they
//! keep the single-fluid form, and that material must agree with `fluid`.
//!
//! Every material shares the numerical speed of sound `c0`, the artificial viscosity and the
//! treatment of negative pressure of `fluid`; its Tait stiffness is its own,
//! `B_k = rho0_k c0^2 / 7` (eq 13), so each fluid is at rest at its own rest density (as
//! Solenthaler & Pajarola 2008, whose stiffness multiplies `rho - rho0_k`).
//!
//! One stiffness `B = rho_ref c0^2 / 7` for every material (the light fluid then has the
//! sound speed `c0 sqrt(rho_ref / rho0_k)`, and 3.2 times the steps at 1:10) was tried and
//! measured no better in the still two-layer tanks of `crates/sph-core/tests/multifluid.rs`
//! (1:10: water RMS 4.7 % of its own `rho g H` against 4.6 %, oil 8.6 % against 7.9 %;
//! 1:1.25: water 1.9 % against 1.1 %), so `c0` is shared instead.

use crate::math::Real;
use crate::params::FluidParams;

/// One fluid: what a `[[material]]` table of a scene sets.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name, as fluid blocks refer to it.
    pub name: String,
    /// Rest density `rho0_k` (kg/m^3).
    pub rest_density: Real,
    /// Dynamic viscosity `mu_k` (Pa s) of eq 15.
    pub viscosity: Real,
    /// Surface tension coefficient `sigma_k` (N/m) of this material's free surface: the
    /// surface-tension force on its particles uses it (`0`: none), see
    /// [`crate::surface_tension::Coefficient`].
    pub surface_tension: Real,
    /// Display colour, sRGB.
    pub colour: [u8; 3],
}

impl Material {
    /// A material with the density and viscosity of `fluid`, grey, without surface tension.
    pub fn from_fluid(name: impl Into<String>, fluid: &FluidParams) -> Self {
        Self {
            name: name.into(),
            rest_density: fluid.rest_density,
            viscosity: fluid.viscosity,
            surface_tension: 0.0,
            colour: [128, 128, 128],
        }
    }

    /// `fluid` with this material's rest density and viscosity (the shared `c0`, artificial
    /// viscosity and negative-pressure treatment kept): its Tait equation and time-step limits.
    pub fn fluid(&self, fluid: &FluidParams) -> FluidParams {
        FluidParams {
            rest_density: self.rest_density,
            viscosity: self.viscosity,
            ..*fluid
        }
    }
}
