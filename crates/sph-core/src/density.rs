//! Density by summation (eq 4) with the two-scale symmetrised kernel
//! `W_ij = (W(x_ij, h_i) + W(x_ij, h_j)) / 2`, plus the Akinci boundary term, and the pressure
//! from Tait's equation (eq 13). In a multi-fluid scene the sum is the rest-volume number
//! density of [`crate::multifluid`] (Solenthaler & Pajarola 2008), through [`Summation`].

use crate::boundary::Boundary;
use crate::domain::Domain;
use crate::grid::NeighborLists;
use crate::kernel::{Kernel, pair_pass};
use crate::math::Real;
use crate::math::Vec3;
use crate::multifluid::{MaterialTable, Summation};
use crate::params::SimParams;
use crate::particles::{Layer, Particles};
use crate::simd::{ParticleMap, par_map};
use rayon::prelude::*;

/// Computes `density` and `pressure` of every particle; `theta` is scratch for the rest
/// volumes of a multi-fluid scene.
#[allow(clippy::too_many_arguments)]
pub(crate) fn density_and_pressure<K: Kernel>(
    k: &[K; 2],
    params: &SimParams,
    table: &MaterialTable,
    theta: &mut Vec<Real>,
    nb: &NeighborLists,
    boundary: &Boundary,
    bnb: &NeighborLists,
    p: &mut Particles,
) {
    // Static dispatch on periodicity and on "one layer only", so the pair loop has neither
    // test; the arithmetic (and so every bit of the result) is the general form's.
    let single = p.count_per_layer().contains(&0);
    pair_pass!(
        params.domain.is_periodic(),
        single,
        pass::<K>(k, params, table, theta, nb, boundary, bnb, p)
    );
}

#[allow(clippy::too_many_arguments)]
fn pass<K: Kernel, const PERIODIC: bool, const SINGLE: bool>(
    k: &[K; 2],
    params: &SimParams,
    table: &MaterialTable,
    theta: &mut Vec<Real>,
    nb: &NeighborLists,
    boundary: &Boundary,
    bnb: &NeighborLists,
    p: &mut Particles,
) {
    let (x, layer, material) = (&p.x, &p.layer, &p.material);
    // Eq 4 weighs by mass; the multi-fluid form by rest volume (`crate::multifluid`).
    let s = Summation::new(table, &p.mass, material, theta);
    let map = DensityPass::<K, PERIODIC, SINGLE> {
        k,
        domain: &params.domain,
        multi: table.multi,
        nb,
        boundary,
        bnb,
        x,
        layer,
        material,
        s: &s,
    };
    par_map(&map, &mut p.density);
    let (rho, material) = (&p.density, &p.material);
    p.pressure.par_iter_mut().enumerate().for_each(|(i, pr)| {
        let m = if table.multi { material[i] as usize } else { 0 };
        *pr = table.eos[m].pressure(rho[i]);
    });
}

/// The density sum: everything one particle's density reads.
struct DensityPass<'a, K, const PERIODIC: bool, const SINGLE: bool> {
    k: &'a [K; 2],
    domain: &'a Domain,
    multi: bool,
    nb: &'a NeighborLists,
    boundary: &'a Boundary,
    bnb: &'a NeighborLists,
    x: &'a [Vec3],
    layer: &'a [Layer],
    material: &'a [u16],
    s: &'a Summation<'a>,
}

impl<K: Kernel, const PERIODIC: bool, const SINGLE: bool> ParticleMap
    for DensityPass<'_, K, PERIODIC, SINGLE>
{
    type Out = Real;

    #[inline(always)]
    fn at(&self, i: usize) -> Real {
        let (k, x, layer, domain) = (self.k, self.x, self.layer, self.domain);
        let mass = self.s.weight;
        let ki = &k[layer[i].index()];
        let xi = x[i];
        let mut sum = mass[i] * ki.w_zero();
        for &j in self.nb.of(i) {
            let j = j as usize;
            let d2 = domain.separation_as::<PERIODIC>(xi, x[j]).length_squared();
            let r = d2.sqrt();
            let wi = ki.w(r);
            // One layer: both kernels are the same instance, so `W(h_j) = W(h_i)`.
            let wj = if SINGLE { wi } else { k[layer[j].index()].w(r) };
            // One layer: `(m / 2) (w + w)` is `m w` exactly (scaling by 2 is exact).
            sum += if SINGLE {
                mass[j] * wi
            } else {
                mass[j] * 0.5 * (wi + wj)
            };
        }
        let mut wall = 0.0;
        for &b in self.bnb.of(i) {
            let b = b as usize;
            let d2 = domain
                .separation_as::<PERIODIC>(xi, self.boundary.x[b])
                .length_squared();
            wall += self.boundary.volume[b] * ki.w(d2.sqrt());
        }
        // Eq 4: `1 sum + rho0 wall` (the scale 1 is exact); multi-fluid: `rho0_k (sum + wall)`.
        let m = if self.multi {
            self.material[i] as usize
        } else {
            0
        };
        self.s.sum_scale[m] * sum + self.s.wall_scale[m] * wall
    }
}
