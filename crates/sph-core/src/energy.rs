//! The energy of the fluid: kinetic, gravitational potential and the elastic energy stored by
//! Tait's equation (eq 13). In a closed system with walls at rest, viscosity (eq 15) and the
//! artificial viscosity only dissipate, so their sum can only fall; a gain is a numerical error
//! ([`crate::checks`] turns it into a [`crate::StepError`]).
//!
//! Per unit mass the elastic energy is the work of the pressure against the compression,
//! `e(rho) = int_rho0^rho p(rho') / rho'^2 drho'`, which for eq 13 is
//!
//! `e(rho) = (B / rho0) (x^6 / 6 + 1 / x - 7 / 6)`, `x = rho / rho0`,
//!
//! non-negative with its minimum 0 at `x = 1`. With clamped negative pressure an expanded
//! particle stores none; a background pressure `p_b` ([`crate::FluidParams::background_pressure`])
//! adds `p_b (1 / rho0 - 1 / rho)`.

use crate::math::{Real, Vec3};
use crate::params::{FluidParams, NegativePressure, SimParams};
use crate::particles::Particles;
use crate::reduce;

/// The parts of the fluid's energy (J).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// `sum m |v|^2 / 2`.
    pub kinetic: Real,
    /// `-sum m g . x` (relative to the origin).
    pub potential: Real,
    /// `sum m e(rho)` (see the module docs).
    pub elastic: Real,
}

impl Energy {
    /// Kinetic, potential and elastic energy together.
    pub fn total(&self) -> Real {
        self.kinetic + self.potential + self.elastic
    }
}

/// Tait's elastic energy per unit mass of one fluid.
#[derive(Clone, Copy, Debug)]
struct Elastic {
    b_over_rho0: Real,
    inv_rho0: Real,
    keep_negative: bool,
    background: Real,
}

impl Elastic {
    fn new(f: &FluidParams) -> Self {
        Self {
            b_over_rho0: f.stiffness() / f.rest_density,
            inv_rho0: 1.0 / f.rest_density,
            keep_negative: f.negative_pressure == NegativePressure::Keep,
            background: f.background_pressure,
        }
    }

    /// `e(rho)` (J/kg).
    fn per_mass(&self, rho: Real) -> Real {
        let x = rho * self.inv_rho0;
        let tait = if x < 1.0 && !self.keep_negative {
            0.0
        } else {
            self.b_over_rho0 * (x.powi(6) / 6.0 + 1.0 / x - 7.0 / 6.0)
        };
        tait + self.background * (self.inv_rho0 - 1.0 / rho)
    }
}

/// Measures the energy of the particles for which `include(i)` holds, with gravity `g`.
/// The sums are fixed-chunk reductions ([`reduce`]): the same bits for any thread count.
pub fn measure_where(
    params: &SimParams,
    g: Vec3,
    p: &Particles,
    include: impl Fn(usize) -> bool + Sync,
) -> Energy {
    let eos: Vec<Elastic> = (0..params.material_count())
        .map(|k| Elastic::new(&params.material_fluid(k as u16)))
        .collect();
    let multi = params.multi_fluid();
    // One pass; each component is summed in the same fixed order as a sum of its own.
    let sums = reduce::sum_vec(p.len(), |i| {
        if !include(i) {
            return Vec3::ZERO;
        }
        let k = if multi { p.material[i] as usize } else { 0 };
        let e = Vec3::new(
            0.5 * p.v[i].length_squared(),
            -g.dot(p.x[i]),
            eos[k].per_mass(p.density[i]),
        );
        e * p.mass[i]
    });
    Energy {
        kinetic: sums.x,
        potential: sums.y,
        elastic: sums.z,
    }
}

/// The energy of every particle.
pub fn measure(params: &SimParams, g: Vec3, p: &Particles) -> Energy {
    measure_where(params, g, p, |_| true)
}

/// The energy the fluid can turn into motion: kinetic plus elastic plus the potential energy
/// above its lowest particle, `sum m |g| (z_i - z_min)` with `z` the height along `-g` (J).
/// Unlike [`Energy::total`] it does not depend on the origin; [`crate::checks`] states its
/// tolerance as a fraction of it.
pub fn free_energy(e: &Energy, g: Vec3, p: &Particles) -> Real {
    use rayon::prelude::*;
    // The lowest particle has the largest g . x (a max is exact: no order dependence;
    // `reduce::max_idx` starts from 0, which would measure from the origin instead).
    let lowest = (p.x.par_iter())
        .map(|x| g.dot(*x))
        .reduce(|| Real::NEG_INFINITY, Real::max);
    let mass = p.total_mass();
    // -g.x_i - min_i(-g.x) = -g.x_i + max_i(g.x).
    let above = if p.is_empty() {
        0.0
    } else {
        e.potential + mass * lowest
    };
    e.kinetic + e.elastic + above
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elastic_energy_is_the_integral_of_p_over_rho_squared() {
        let mut f = FluidParams::water();
        f.negative_pressure = NegativePressure::Keep;
        f.background_pressure = 300.0;
        let e = Elastic::new(&f);
        let tait = crate::eos::Tait::new(&f);
        // Trapezoidal integral of p / rho^2 from rho0 to 1.02 rho0.
        let (a, b, n) = (1000.0, 1020.0, 20_000);
        let h = (b - a) / n as Real;
        let integral: Real = (0..n)
            .map(|k| {
                let (r0, r1) = (a + k as Real * h, a + (k + 1) as Real * h);
                0.5 * h * (tait.pressure(r0) / (r0 * r0) + tait.pressure(r1) / (r1 * r1))
            })
            .sum();
        assert!((e.per_mass(b) - integral).abs() < 1e-6 * integral);
        assert_eq!(e.per_mass(1000.0), 0.0);
    }

    /// The free energy of a resting column is its potential energy above the lowest
    /// particle, wherever the origin is: two unit masses 1 m apart above z = 5 m hold `g` J.
    #[test]
    fn free_energy_is_measured_from_the_lowest_particle() {
        let mut p = Particles::new();
        for z in [5.0, 6.0] {
            p.push(crate::NewParticle {
                x: Vec3::new(0.0, 0.0, z),
                v: Vec3::ZERO,
                mass: 1.0,
                layer: crate::Layer::Large,
                material: 0,
                density: 1000.0,
            });
        }
        let params = SimParams::new(crate::Domain::new(Vec3::ZERO, Vec3::splat(10.0)), 0.1);
        let e = measure(&params, params.gravity, &p);
        let free = free_energy(&e, params.gravity, &p);
        assert!((free - 9.81).abs() < 1e-12, "{free} J, {e:?}");
    }
}
