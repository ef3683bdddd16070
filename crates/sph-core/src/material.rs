//! Fluid materials of a multi-fluid scene (issue #8).
//!
//! A scene has either no material table, and then one fluid described by
//! [`crate::FluidParams`] (the single-fluid code path, unchanged), or a list of
//! [`Material`]s indexed by the particles' `material` column. With two or more materials the
//! density and pressure passes use the multi-fluid form of [`crate::multifluid`]; with one they
//! keep the single-fluid form, and that material must agree with `fluid`.
//!
//! Every material shares the Tait stiffness of the reference material `fluid`,
//! `B = rho_ref c0^2 / 7` (eq 13), the artificial viscosity and the treatment of negative
//! pressure; each is at rest at its own rest density, and its speed of sound is
//! `c_k = c0 sqrt(rho_ref / rho0_k)` (the reference is the densest, so `c_k >= c0`; the
//! time step follows the largest, [`crate::SimParams::max_speed_of_sound`]).
//!
//! **Why one stiffness** (measured, `crates/sph-core/tests/multifluid.rs`): the pressure is
//! continuous across an interface, so with `B_k = rho0_k c0^2 / 7` the light fluid would be
//! compressed `rho_h / rho_l` times more than the heavy one at the interface, and the kernel
//! sum of the number density mixes the two compressions, an error of order
//! `p (rho_h / rho_l - 1) / 2` in the heavy fluid's pressure there, whatever `c0`. In a still
//! 1:10 tank the water rows settled into an odd-even pressure pattern of +-7 % of the floor
//! pressure (RMS 4.6 % of the layer's own `rho g H`); with one stiffness both fluids compress
//! alike at equal pressure.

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
    /// Surface tension coefficient `sigma_k` (N/m) of the free surface. The surface-tension
    /// force has one coefficient per scene, so a scene's materials must agree on it.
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

    /// `fluid` (the reference material) with this material's rest density, viscosity and the
    /// speed of sound `c0 sqrt(rho_ref / rho0_k)` of the shared stiffness (artificial viscosity
    /// and negative-pressure treatment kept): its Tait equation and time-step limits.
    pub fn fluid(&self, fluid: &FluidParams) -> FluidParams {
        FluidParams {
            rest_density: self.rest_density,
            viscosity: self.viscosity,
            speed_of_sound: fluid.speed_of_sound * (fluid.rest_density / self.rest_density).sqrt(),
            ..*fluid
        }
    }
}
