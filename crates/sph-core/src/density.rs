//! Density by summation (eq 4) with the two-scale symmetrised kernel
//! `W_ij = (W(x_ij, h_i) + W(x_ij, h_j)) / 2`, plus the Akinci boundary term, and the pressure
//! from Tait's equation (eq 13). In a multi-fluid scene the sum is the rest-volume number
//! density of [`crate::multifluid`] (Solenthaler & Pajarola 2008), through [`Summation`].

use crate::boundary::Boundary;
use crate::domain::Domain;
use crate::grid::Neighbors;
use crate::kernel::{Kernel, Neighbours4, pair_pass, signed_by_layer};
use crate::lanes::{LANES, live_or, separations};
use crate::math::Real;
use crate::math::Vec3;
use crate::multifluid::{MaterialTable, Summation};
use crate::params::SimParams;
use crate::particles::{Layer, Particles};
use crate::simd::{Lanes4, ParticleMap, Simd, par_map};
use rayon::prelude::*;

/// Computes `density` and `pressure` of every particle; `theta` is scratch for the rest
/// volumes of a multi-fluid scene, `signed` for the weights with the layers
/// ([`signed_by_layer`]) of a scene of two layers.
#[allow(clippy::too_many_arguments)]
pub(crate) fn density_and_pressure<K: Kernel>(
    k: &[K; 2],
    params: &SimParams,
    table: &MaterialTable,
    (theta, signed): (&mut Vec<Real>, &mut Vec<Real>),
    nb: &Neighbors,
    boundary: &Boundary,
    bnb: &Neighbors,
    p: &mut Particles,
) {
    // Static dispatch on periodicity and on "one layer, one mass" (the weights of a
    // multi-fluid scene are rest volumes: never this case), so the pair loop has neither test
    // and loads no neighbour mass; the arithmetic (and so every bit of the result) is the
    // general form's.
    let single = !table.multi && p.one_layer_one_mass();
    pair_pass!(
        params.domain.is_periodic(),
        single,
        pass::<K>(k, params, table, (theta, signed), nb, boundary, bnb, p)
    );
}

#[allow(clippy::too_many_arguments)]
fn pass<K: Kernel, const PERIODIC: bool, const SINGLE: bool>(
    k: &[K; 2],
    params: &SimParams,
    table: &MaterialTable,
    (theta, signed): (&mut Vec<Real>, &mut Vec<Real>),
    nb: &Neighbors,
    boundary: &Boundary,
    bnb: &Neighbors,
    p: &mut Particles,
) {
    let (x, layer, material) = (&p.x, &p.layer, &p.material);
    // Eq 4 weighs by mass; the multi-fluid form by rest volume (`crate::multifluid`).
    let s = Summation::new(table, &p.mass, material, theta);
    if !SINGLE {
        signed_by_layer(s.weight, layer, signed);
    }
    let map = DensityPass::<K, PERIODIC, SINGLE> {
        signed,
        k,
        domain: &params.domain,
        table,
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
        *pr = table.eos[table.index(material, i)].pressure(rho[i]);
    });
}

/// The density sum: everything one particle's density reads.
struct DensityPass<'a, K, const PERIODIC: bool, const SINGLE: bool> {
    /// The weights with the layers in their signs ([`signed_by_layer`]; empty in `SINGLE`).
    signed: &'a [Real],
    k: &'a [K; 2],
    domain: &'a Domain,
    table: &'a MaterialTable,
    nb: &'a Neighbors,
    boundary: &'a Boundary,
    bnb: &'a Neighbors,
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
    fn at<S: Simd>(&self, s: S, i: usize) -> Real {
        let (k, x, domain) = (self.k, self.x, self.domain);
        // Every column cut to the positions' length: one bounds check per neighbour.
        let mass = &self.s.weight[..x.len()];
        let signed = &self.signed[..if SINGLE { 0 } else { x.len() }];
        let own = self.layer[i].index();
        let ki = &k[own];
        let xi = x[i];
        // The pair terms four lanes at a time (`crate::simd`); a padding lane has zero mass
        // (or volume), so it adds exactly 0.
        let mut sum = s.splat(0.0);
        crate::for_each_chunk!(self.nb.of(i).chunks::<LANES>(), |chunk| {
            let [dx, dy, dz] = separations::<S, PERIODIC>(s, domain, xi, x, &chunk);
            let mut sw = [0.0; LANES];
            if !SINGLE {
                crate::for_each_lane!(chunk, |l, j| {
                    sw[l] = signed[j];
                });
            }
            let nbr = Neighbours4::new(s.load(sw), chunk.len(), own);
            // One mass: `m_i` on the live lanes, 0 on padding ones (lane `l` is live when
            // `l < len`), a select instead of four loads.
            let mj = if SINGLE {
                live_or(s, &chunk, s.splat(mass[i]), 0.0)
            } else {
                nbr.weight
            };
            let r = (dx * dx + dy * dy + dz * dz).sqrt();
            // Neighbours of the particle's layer only: `W(h_j) = W(h_i)`, and `(1 / 2) (w + w)`
            // is `w` exactly (scaling by 2 is exact).
            let w = if SINGLE || !nbr.mixed {
                ki.w_lanes(s, r)
            } else {
                nbr.two_scale_mean(s, [k[0].w_lanes(s, r), k[1].w_lanes(s, r)], own)
            };
            sum = sum + mj * w;
        });
        let sum = mass[i] * ki.w_zero() + sum.total();
        let mut wall = s.splat(0.0);
        crate::for_each_chunk!(self.bnb.of(i).chunks::<LANES>(), |chunk| {
            let ([dx, dy, dz], vb) = self.boundary.gather::<S, PERIODIC>(s, domain, xi, &chunk);
            let r = (dx * dx + dy * dy + dz * dz).sqrt();
            wall = wall + vb * ki.w_lanes(s, r);
        });
        let wall = wall.total();
        // Eq 4: `1 sum + rho0 wall` (the scale 1 is exact); multi-fluid: `rho0_k (sum + wall)`.
        let m = self.table.index(self.material, i);
        self.s.sum_scale[m] * sum + self.s.wall_scale[m] * wall
    }
}
