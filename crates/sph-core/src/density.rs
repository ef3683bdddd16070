//! Density by summation (eq 4) with the two-scale symmetrised kernel
//! `W_ij = (W(x_ij, h_i) + W(x_ij, h_j)) / 2`, plus the Akinci boundary term, and the pressure
//! from Tait's equation (eq 13). In a multi-fluid scene the sum is the rest-volume number
//! density of [`crate::multifluid`] (Solenthaler & Pajarola 2008), through [`Summation`].

// Lane loops index several arrays by the lane number (`crate::lanes`).
#![allow(clippy::needless_range_loop)]

use crate::boundary::Boundary;
use crate::domain::Domain;
use crate::grid::NeighborLists;
use crate::kernel::{Kernel, pair_pass};
use crate::lanes::{LANES, LaneSum, keep, norm2, put3};
use crate::math::{Real, Vec3};
use crate::multifluid::{MaterialTable, Summation};
use crate::params::SimParams;
use crate::particles::Layer;
use crate::particles::Particles;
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
    // Eq 4 weighs by mass; the multi-fluid form by rest volume (`crate::multifluid`).
    let s = Summation::new(table, &p.mass, &p.material, theta);
    let map = DensityPass::<K, PERIODIC, SINGLE> {
        k,
        domain: &params.domain,
        multi: table.multi,
        nb,
        boundary,
        bnb,
        x: &p.x,
        layer: &p.layer,
        material: &p.material,
        s: &s,
    };
    par_map(&map, &mut p.density);
    let (rho, material) = (&p.density, &p.material);
    p.pressure.par_iter_mut().enumerate().for_each(|(i, pr)| {
        let m = if table.multi { material[i] as usize } else { 0 };
        *pr = table.eos[m].pressure(rho[i]);
    });
}

/// The density pass: everything one particle's density reads.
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
        let (k, x, weight) = (self.k, self.x, self.s.weight);
        let ki = &k[self.layer[i].index()];
        let xi = x[i];
        let hi = ki.support();
        let hi2 = hi * hi;
        // Pairs LANES at a time (`crate::lanes`); each lane loop is straight-line code.
        let mut fluid = LaneSum::default();
        for chunk in self.nb.of(i).chunks(LANES) {
            let mut xij = [[0.0; LANES]; 3];
            let (mut mj, mut small) = ([0.0; LANES], [false; LANES]);
            for (l, &j) in chunk.iter().enumerate() {
                let j = j as usize;
                put3(&mut xij, l, self.domain.separation_as::<PERIODIC>(xi, x[j]));
                mj[l] = weight[j];
                small[l] = !SINGLE && self.layer[j] == Layer::Small;
            }
            let mut t = [0.0; LANES];
            for l in 0..LANES {
                let d2 = norm2(&xij, l);
                let r = d2.sqrt();
                let wi = ki.w(r);
                t[l] = if SINGLE {
                    // Superset lists with a Verlet skin hold pairs out of range.
                    keep(d2 < hi2, mj[l] * wi)
                } else {
                    // Both layers' kernels, then the neighbour's: a select, not a branch.
                    let (w0, w1) = (k[0].w(r), k[1].w(r));
                    let (h0, h1) = (k[0].support(), k[1].support());
                    let h = hi.max(if small[l] { h1 } else { h0 });
                    let wj = if small[l] { w1 } else { w0 };
                    keep(d2 < h * h, mj[l] * 0.5 * (wi + wj))
                };
            }
            fluid.add(&t);
        }
        let mut wall = LaneSum::default();
        for chunk in self.bnb.of(i).chunks(LANES) {
            let mut xib = [[0.0; LANES]; 3];
            let mut vol = [0.0; LANES];
            for (l, &b) in chunk.iter().enumerate() {
                let b = b as usize;
                put3(
                    &mut xib,
                    l,
                    self.domain
                        .separation_as::<PERIODIC>(xi, self.boundary.x[b]),
                );
                vol[l] = self.boundary.volume[b];
            }
            let mut t = [0.0; LANES];
            for l in 0..LANES {
                let d2 = norm2(&xib, l);
                t[l] = keep(d2 < hi2, vol[l] * ki.w(d2.sqrt()));
            }
            wall.add(&t);
        }
        let sum = weight[i] * ki.w_zero() + fluid.total();
        // Eq 4: `1 sum + rho0 wall` (the scale 1 is exact); multi-fluid: `rho0_k (sum + wall)`.
        let m = if self.multi {
            self.material[i] as usize
        } else {
            0
        };
        self.s.sum_scale[m] * sum + self.s.wall_scale[m] * wall.total()
    }
}
