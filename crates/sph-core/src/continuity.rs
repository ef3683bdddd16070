//! Density by the continuity equation ([`DensityMethod::Continuity`]):
//!
//! ```text
//! drho_i/dt = rho_i sum_j V_j (v_i - v_j) . gradW_ij                      (Monaghan 1992)
//!           + delta h_i c0 sum_j V_j 2 (rho_j - rho_i - rho^H_ji) (x_ji . gradW_ij) / |x_ij|^2
//! ```
//!
//! with `V_j = m_j / rho_j`, the two-scale symmetrised gradient of eq 14
//! `gradW_ij = (gradW(x_ij, h_i) + gradW(x_ij, h_j)) / 2`, the density diffusion of Molteni &
//! Colagrossi 2009 (eq 13; `h` the smoothing length, half the support of the kernels here) and
//! the linear hydrostatic density difference `rho^H_ji = rho0 g . x_ji / c0^2` of Fourtakas et
//! al. 2019 (eq 14), so that diffusion does not erode the hydrostatic compression. Walls (at
//! rest, density `rho0`) add `rho_i sum_b V_b v_i . gradW_ib` to the first sum. One explicit
//! Euler step `rho += dt drho/dt`, then the pressure by Tait's equation (eq 13).
//!
//! **Several materials** (issue #8). The divergence term reads volumes `V_j = m_j / rho_j`, not
//! masses, so it holds across a density jump as it stands (the heavy neighbours of a light
//! particle do not add their mass to its density; this is the continuity form of Solenthaler &
//! Pajarola's number density, [`crate::multifluid`]). The diffusion term does not: `rho_j -
//! rho_i` across an interface is the jump of the rest densities, which diffusion would smear
//! out. It is summed over pairs of one material only, as in the multi-phase delta-SPH of
//! Fourtakas & Rogers 2016 ("Modelling multi-phase liquid-sediment scour and resuspension
//! induced by rapid flows using SPH on GPUs", Adv. Water Resour. 92, §2.3), with `rho0` of the
//! particle's own material in `rho^H`; each particle then takes its material's Tait equation.
//! A single-fluid scene runs exactly the one-material arithmetic.

use crate::boundary::Boundary;
use crate::grid::Neighbors;
use crate::kernel::{Kernel, Neighbours4, pair_pass, signed_by_layer};
use crate::lanes::{LANES, differences, separations};
use crate::math::{Real, Vec3};
use crate::multifluid::MaterialTable;
use crate::params::SimParams;
use crate::particles::Particles;
use crate::simd::{Lanes4, ParticleMap, Simd, par_map};
use rayon::prelude::*;

/// Advances `density` by `dt` and recomputes `pressure` of every particle.
///
/// `rate` is scratch space for `drho/dt` (the new densities may only be written once every
/// particle's rate has been read from the old ones), `signed` for the masses with the layers
/// ([`signed_by_layer`]) of a scene of two layers.
#[allow(clippy::too_many_arguments)]
pub(crate) fn advance_density<K: Kernel>(
    k: &[K; 2],
    params: &SimParams,
    table: &MaterialTable,
    diffusion: Real,
    gravity: Vec3,
    dt: Real,
    nb: &Neighbors,
    boundary: &Boundary,
    bnb: &Neighbors,
    p: &mut Particles,
    (rate, signed): (&mut Vec<Real>, &mut Vec<Real>),
) {
    let single = p.count_per_layer().contains(&0);
    if !single {
        signed_by_layer(&p.mass, &p.layer, signed);
    }
    let args = Args {
        params,
        table,
        diffusion,
        gravity,
        nb,
        boundary,
        bnb,
    };
    rate.clear();
    rate.resize(p.len(), 0.0);
    pair_pass!(
        params.domain.is_periodic(),
        single,
        density_rate::<K>(k, &args, p, signed, rate)
    );
    p.density
        .par_iter_mut()
        .zip(p.pressure.par_iter_mut())
        .zip(rate.par_iter())
        .enumerate()
        .for_each(|(i, ((rho, pr), r))| {
            *rho += dt * r;
            *pr = table.eos[table.index(&p.material, i)].pressure(*rho);
        });
}

struct Args<'a> {
    params: &'a SimParams,
    table: &'a MaterialTable,
    diffusion: Real,
    gravity: Vec3,
    nb: &'a Neighbors,
    boundary: &'a Boundary,
    bnb: &'a Neighbors,
}

fn density_rate<K: Kernel, const PERIODIC: bool, const SINGLE: bool>(
    k: &[K; 2],
    a: &Args,
    p: &Particles,
    signed: &[Real],
    rate: &mut [Real],
) {
    let map = RatePass::<K, PERIODIC, SINGLE> { k, a, p, signed };
    par_map(&map, rate);
}

/// `drho/dt` of one particle (module docs), its pairs four lanes at a time (`crate::simd`).
struct RatePass<'a, K, const PERIODIC: bool, const SINGLE: bool> {
    k: &'a [K; 2],
    a: &'a Args<'a>,
    p: &'a Particles,
    /// The masses with the layers in their signs ([`signed_by_layer`]; empty in `SINGLE`).
    signed: &'a [Real],
}

impl<K: Kernel, const PERIODIC: bool, const SINGLE: bool> ParticleMap
    for RatePass<'_, K, PERIODIC, SINGLE>
{
    type Out = Real;

    #[inline(always)]
    fn at<S: Simd>(&self, s: S, i: usize) -> Real {
        let (k, a, p) = (self.k, self.a, self.p);
        let domain = &a.params.domain;
        let f = &a.params.fluid;
        let c0 = f.speed_of_sound;
        let multi = a.table.multi;
        // Every column cut to the positions' length: one bounds check per neighbour.
        let (x, n) = (&p.x, p.x.len());
        let (v, mass, rho) = (&p.v[..n], &p.mass[..n], &p.density[..n]);
        let material = &p.material[..n];
        let signed = &self.signed[..if SINGLE { 0 } else { n }];
        let own = p.layer[i].index();
        let ki = &k[own];
        let rho0 = a.table.rest_density[a.table.index(material, i)];
        // rho^H_ji = rho0 g . x_ji / c0^2 = -(rho0 / c0^2) g . x_ij.
        let hydro = a.gravity * (-rho0 / (c0 * c0));
        let (xi, vi, rho_i) = (x[i], v[i], rho[i]);
        let hi = ki.support();
        // delta h c0 times the Molteni factor 2, with h the smoothing length (half the support).
        let dcoef = a.diffusion * hi * c0;
        let eps = s.splat(1e-4 * hi * hi);
        // A coincident pair (r = 0) adds 0 to both sums (its x_ij is 0) once `1 / r` is kept
        // finite (`r >= 1e-9 h`, far below any real separation); so does a padding lane
        // (x_ij = 0, m_j = 0, rho_j = 1).
        let tiny = s.splat(1e-9 * hi);
        let one = s.splat(1.0);
        let (mut div, mut diff) = (s.splat(0.0), s.splat(0.0));
        crate::for_each_chunk!(a.nb.of(i).chunks::<LANES>(), |chunk| {
            let [dx, dy, dz] = separations::<S, PERIODIC>(s, domain, xi, x, &chunk);
            let vij = differences(s, vi, v, &chunk);
            let (mut mj, mut rhoj, mut same) = ([0.0; LANES], [1.0; LANES], [0.0; LANES]);
            crate::for_each_lane!(chunk, |l, j| {
                // Two layers: the mass with the layer in its sign.
                mj[l] = if SINGLE { mass[j] } else { signed[j] };
                rhoj[l] = rho[j];
                // Diffusion within one material only (module docs).
                same[l] = if !multi || material[j] == material[i] {
                    1.0
                } else {
                    0.0
                };
            });
            let d2 = dx * dx + dy * dy + dz * dz;
            let r = d2.sqrt();
            let nbr = Neighbours4::new(s.load(mj), chunk.len(), own);
            let dw = if SINGLE || !nbr.mixed {
                ki.dw_dr_lanes(s, r)
            } else {
                nbr.two_scale_mean(s, [k[0].dw_dr_lanes(s, r), k[1].dw_dr_lanes(s, r)], own)
            };
            let mjv = if SINGLE { s.load(mj) } else { nbr.weight };
            // gradW_ij = x_ij dW/r; x_ji . gradW_ij = -r dW. Both terms over the one
            // reciprocal `1 / (r (r^2 + eps) rho_j)` (divisions bound the pair loop):
            // `V_j dW/r = m_j dW (r^2 + eps) inv`, `V_j (-r dW) / (r^2 + eps) = -m_j r^2 dW inv`.
            let de = d2 + eps;
            let inv = one / (r.max(tiny) * de * s.load(rhoj));
            let m_dw = mjv * dw * inv;
            let vx = vij[0] * dx + vij[1] * dy + vij[2] * dz;
            div = div + vx * (m_dw * de);
            if dcoef > 0.0 {
                let hx = s.splat(hydro.x) * dx + s.splat(hydro.y) * dy + s.splat(hydro.z) * dz;
                let drho = s.load(rhoj) - s.splat(rho_i) - hx;
                diff = diff + s.load(same) * drho * (-(d2 * m_dw));
            }
        });
        let mut wall = s.splat(0.0);
        crate::for_each_chunk!(a.bnb.of(i).chunks::<LANES>(), |chunk| {
            let ([dx, dy, dz], vb) = a.boundary.gather::<S, PERIODIC>(s, domain, xi, &chunk);
            let r = (dx * dx + dy * dy + dz * dz).sqrt();
            let vx = s.splat(vi.x) * dx + s.splat(vi.y) * dy + s.splat(vi.z) * dz;
            wall = wall + vb * vx * (ki.dw_dr_lanes(s, r) / r.max(tiny));
        });
        rho_i * (div.total() + wall.total()) + dcoef * diff.total()
    }
}
