//! Continuum surface force (CSF) of Brackbill, Kothe & Zemach 1992 (J. Comput. Phys. 100,
//! pp. 335-354, eq 17), in the SPH form of Morris 2000 (Int. J. Numer. Meth. Fluids 33,
//! pp. 333-353): `f_i = sigma kappa_i n_i` with `kappa_i = -div(n_i / |n_i|)` computed by the
//! colour-field pass, `n_i = grad c`; a force density (N/m^3), the acceleration is
//! `f_i / rho_i`.
//!
//! **Free-surface factor.** In a two-phase CSF the smoothed colour step spreads `|grad c|`
//! over both sides of the interface and `int |grad c| dn = 1`, so the force integrates to the
//! Laplace jump `sigma kappa`. With only liquid particles the force is sampled on the liquid
//! half of that layer only: for a symmetric kernel `c = 1/2` exactly on a flat free surface,
//! so the liquid side holds `int |grad c| dn = 1/2` and the force is doubled
//! ([`FREE_SURFACE_FACTOR`], derived, not fitted).
//!
//! **Volume.** The force density is turned into an acceleration with the particle's own
//! volume `m_i / rho0`, i.e. `a_i = 2 sigma kappa_i n_i / rho0`, not with `m_i / rho_i`: the
//! summation density of a surface particle is deficient, `rho_i ~ rho0 c_i ~ rho0 / 2`, so
//! dividing by it weights the outermost layer twice and the integral across the layer becomes
//! `2 int |c'| / c dn = 2 ln 2` instead of 1. Measured on a relaxed drop
//! (`examples/droplet.rs`, cubic spline, support 2.5 s), pressure inside against `2 sigma/R`:
//!
//! | acceleration | R/s = 6 | R/s = 8 | R/s = 10 |
//! |---|---|---|---|
//! | `2 sigma kappa n / rho0` (this) | 1.27 | 1.00 | 1.21 |
//! | `2 sigma kappa n / rho_i` | 1.26 | 1.29 | - |
//! | `sigma kappa n / (c_i rho_i)` | 0.65 | - | - |
//!
//! (These pressures were measured before the curvature was moved to the free surface, see
//! `colour.rs`, `curvature_sums`; the inner pressure is dominated by the summation density
//! of the disordered interior, `dp = c0^2 drho`. The surface force itself, summed over the
//! surface particles of the relaxed drop, radial component per area `4 pi R^2`, is
//! 1.104 and 1.051 times `2 sigma/R` at `R/s` = 6 and 8 with the surface curvature.)
//!
//! **Materials.** Particle `i` of material `k` takes `sigma_k` and the volume `m_i / rho0_k`
//! of its own material: `a_i = 2 sigma_k kappa_i n_i / rho0_k` ([`super::Coefficient`]; a
//! single-fluid scene: the one `sigma` and `fluid.rest_density`, bit for bit as before).
//!
//! It differs from MCG03 only in the curvature estimate: MCG03 takes
//! `kappa = -lap(c) / |n|`, which near a free surface is dominated by the colour field's
//! truncation rather than by the geometry; the divergence of the unit normal is not.
//!
//! MCG03: Müller, Charypar, Gross 2003, SCA '03, eq 19.

use super::Coefficient;
use super::colour::ColourColumns;
use crate::math::{Real, Vec3};
use crate::particles::Particles;
use crate::pass::{Force, StepContext};
use rayon::prelude::*;

/// The factor on the single-phase CSF force (see the module docs).
pub const FREE_SURFACE_FACTOR: Real = 2.0;

/// Name in the pipeline and timing report.
pub const NAME: &str = "surface tension (brackbill1992)";

/// CSF on the particles the colour-field pass flagged as surface.
pub struct Brackbill1992Tension {
    sigma: Coefficient,
    cols: ColourColumns,
}

impl Brackbill1992Tension {
    /// Surface tension coefficient `sigma` (N/m), reading the colour field from `cols`.
    pub fn new(sigma: Coefficient, cols: ColourColumns) -> Self {
        Self { sigma, cols }
    }
}

impl Force for Brackbill1992Tension {
    fn name(&self) -> &'static str {
        NAME
    }

    fn apply(&mut self, ctx: &StepContext<'_>, p: &mut Particles, acc: &mut [Vec3]) {
        let (cols, p, params) = (self.cols, &*p, ctx.params);
        // Force density times the particle's own volume m / rho0_k, per unit mass, for each
        // material k.
        let scale: Vec<Real> = (self.sigma.table(params).into_iter().enumerate())
            .map(|(k, sigma)| {
                FREE_SURFACE_FACTOR * sigma / params.material_fluid(k as u16).rest_density
            })
            .collect();
        let kappa = p.column(cols.curvature);
        acc.par_iter_mut().enumerate().for_each(|(i, a)| {
            let scale = scale[p.material[i] as usize];
            if scale != 0.0 && cols.is_surface(p, i) {
                *a += cols.grad_of(p, i) * (scale * kappa[i]);
            }
        });
    }
}
