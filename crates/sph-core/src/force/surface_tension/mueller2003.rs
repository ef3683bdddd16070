//! Surface tension of Müller, Charypar & Gross 2003 (MCG03 §4.4, eq 19), the model the paper
//! applies to its surface particles (§5, Algorithm 3 line 1).
//!
//! `f_i = -sigma lap(c_i) n_i / |n_i|` (a force density, N/m^3) on surface particles, so the
//! acceleration is `f_i / rho_i`.
//!
//! Not the default ([`super::SurfaceTensionModel`]): with only liquid particles `lap(c)` at a
//! free surface measures the truncation of `c` (it is of order `1/h^2` even where the surface
//! is flat), not the curvature, so a free drop of `R/s = 6` gets about five times the Laplace
//! pressure and breaks up (measured with `examples/droplet.rs model=mueller2003`).
//!
//! Not a sign or factor slip: on the relaxed drop (CSF-relaxed, cubic spline, support
//! 2.5 s) the mean of `-lap(c)/|n|` over the surface particles is 19.1 at `R/s = 6` and 28.1
//! at `R/s = 8` against `2/R = 2`, and the radial surface force per area is 9.84 and 14.08
//! against `2 sigma/R = 1.99`: it grows like `R/s`, i.e. like `sigma/h`. With only the liquid
//! side of the interface, `int lap(c) dn` across the surface layer is `|grad c|` at the
//! outermost particles (of order `1/h`), where a two-phase interface gives zero on a flat
//! surface. Dividing by `rho_i` instead of `rho0` changes it by under 1 % (9.84 vs 9.92).
//!
//! Materials: particle `i` of material `k` takes `sigma_k` ([`super::Coefficient`]).
//!
//! MCG03: Müller, Charypar, Gross 2003, "Particle-based fluid simulation for interactive
//! applications", SCA '03.

use super::Coefficient;
use super::colour::ColourColumns;
use crate::math::Vec3;
use crate::particles::Particles;
use crate::pass::{Force, StepContext};
use rayon::prelude::*;

/// Name in the pipeline and timing report.
pub const NAME: &str = "surface tension (mueller2003)";

/// MCG03 eq 19 on the particles the colour-field pass flagged as surface.
pub struct Mueller2003Tension {
    sigma: Coefficient,
    cols: ColourColumns,
}

impl Mueller2003Tension {
    /// Surface tension coefficient `sigma` (N/m), reading the colour field from `cols`.
    pub fn new(sigma: Coefficient, cols: ColourColumns) -> Self {
        Self { sigma, cols }
    }
}

impl Force for Mueller2003Tension {
    fn name(&self) -> &'static str {
        NAME
    }

    fn apply(&mut self, ctx: &StepContext<'_>, p: &mut Particles, acc: &mut [Vec3]) {
        let (cols, p) = (self.cols, &*p);
        let sigma_k = self.sigma.table(ctx.params);
        let lap = p.column(cols.laplacian);
        acc.par_iter_mut().enumerate().for_each(|(i, a)| {
            let sigma = sigma_k[p.material[i] as usize];
            if sigma != 0.0 && cols.is_surface(p, i) {
                let n = cols.grad_of(p, i);
                *a += n * (-sigma * lap[i] / (n.length() * p.density[i]));
            }
        });
    }
}
