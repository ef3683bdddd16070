//! Internal forces: pressure (eq 14), viscosity (eq 15), artificial viscosity and gravity, in
//! one pass over the neighbour lists. The pair terms live in their own modules.

mod pressure;
pub mod surface_tension;
mod viscosity;

use crate::boundary::Boundary;
use crate::domain::Domain;
use crate::grid::NeighborLists;
use crate::kernel::Kernel;
use crate::math::{Real, Vec3};
use crate::params::{BoundaryModel, SimParams, TwoScaleForm};
use crate::particles::Particles;
use rayon::prelude::*;

/// Writes `a_i` = gravity + pressure + viscosity (+ boundary terms) for every particle.
///
/// `p_over_rho2` is scratch space for `p_i / rho_i^2`, computed once per particle instead of
/// once per pair (the same division, so the same bits).
#[allow(clippy::too_many_arguments)]
pub(crate) fn internal_forces<K: Kernel>(
    k: &[K; 2],
    params: &SimParams,
    gravity: Vec3,
    nb: &NeighborLists,
    boundary: &Boundary,
    bnb: &NeighborLists,
    p: &mut Particles,
    p_over_rho2: &mut Vec<Real>,
) {
    p_over_rho2.clear();
    p_over_rho2.par_extend(
        p.pressure
            .par_iter()
            .zip(p.density.par_iter())
            .map(|(&pr, &rho)| pr / (rho * rho)),
    );
    let q: &[Real] = p_over_rho2;
    // Static dispatch on periodicity and on "one layer only" (see `density`).
    let single = p.count_per_layer().contains(&0);
    match (params.domain.is_periodic(), single) {
        (false, true) => pass::<K, false, true>(k, params, gravity, nb, boundary, bnb, p, q),
        (false, false) => pass::<K, false, false>(k, params, gravity, nb, boundary, bnb, p, q),
        (true, true) => pass::<K, true, true>(k, params, gravity, nb, boundary, bnb, p, q),
        (true, false) => pass::<K, true, false>(k, params, gravity, nb, boundary, bnb, p, q),
    }
}

#[allow(clippy::too_many_arguments)]
fn pass<K: Kernel, const PERIODIC: bool, const SINGLE: bool>(
    k: &[K; 2],
    params: &SimParams,
    gravity: Vec3,
    nb: &NeighborLists,
    boundary: &Boundary,
    bnb: &NeighborLists,
    p: &mut Particles,
    q: &[Real],
) {
    let domain: &Domain = &params.domain;
    let paper = params.form == TwoScaleForm::Paper;
    let adami = params.boundary_model == BoundaryModel::Adami2012;
    let inv_rho0_2 = 1.0 / (params.fluid.rest_density * params.fluid.rest_density);
    let f = &params.fluid;
    let (mu, alpha, c0, rho0, g) = (
        f.viscosity,
        f.artificial_viscosity,
        f.speed_of_sound,
        f.rest_density,
        gravity,
    );
    let (x, v, mass, rho, layer) = (&p.x, &p.v, &p.mass, &p.density, &p.layer);
    p.a.par_iter_mut().enumerate().for_each(|(i, a)| {
        let ki = &k[layer[i].index()];
        let (xi, vi, mi, rho_i) = (x[i], v[i], mass[i], rho[i]);
        let pi = q[i];
        let hi = ki.support();
        let hi2 = hi * hi;
        let mut acc_p = Vec3::ZERO;
        let mut lap_v = Vec3::ZERO;
        for &j in nb.of(i) {
            let j = j as usize;
            // One layer: both kernels are the same instance, so kernel values are shared.
            let kj = if SINGLE { ki } else { &k[layer[j].index()] };
            let xij = domain.separation_as::<PERIODIC>(xi, x[j]);
            let d2 = xij.length_squared();
            // Out of range (superset lists with a skin): every term is exactly zero.
            let lim = if SINGLE {
                hi2
            } else {
                let h = hi.max(kj.support());
                h * h
            };
            if d2 >= lim {
                continue;
            }
            let r = d2.sqrt();
            if r <= 0.0 {
                continue;
            }
            let dwi = ki.dw_dr(r);
            let dwj = if SINGLE { dwi } else { kj.dw_dr(r) };
            // One layer: `0.5 (d + d)` is `d` exactly (doubling and halving are exact).
            let dw = if SINGLE { dwi } else { 0.5 * (dwi + dwj) };
            let grad = xij * (dw / r);
            let m_pair = if paper { 0.5 * (mi + mass[j]) } else { mass[j] };
            let pj = q[j];
            acc_p += pressure::pair(m_pair, pi, pj, grad);
            if alpha > 0.0 {
                let h = 0.25 * (hi + kj.support());
                acc_p += viscosity::monaghan_pair(
                    alpha,
                    c0,
                    h,
                    mass[j],
                    0.5 * (rho_i + rho[j]),
                    vi - v[j],
                    xij,
                    r,
                    grad,
                );
            }
            if mu > 0.0 {
                let vol = if paper {
                    0.5 * (mi / rho_i + mass[j] / rho[j])
                } else {
                    mass[j] / rho[j]
                };
                let li = ki.lap(r);
                let lj = if SINGLE { li } else { kj.lap(r) };
                let lap = if SINGLE { li } else { 0.5 * (li + lj) };
                lap_v += viscosity::laplacian_pair(vol, v[j] - vi, lap);
            }
        }
        for &b in bnb.of(i) {
            let b = b as usize;
            let xib = domain.separation_as::<PERIODIC>(xi, boundary.x[b]);
            let d2 = xib.length_squared();
            if d2 >= hi2 {
                continue;
            }
            let r = d2.sqrt();
            if r <= 0.0 {
                continue;
            }
            let grad = ki.grad(xib, r);
            let psi = rho0 * boundary.volume[b];
            // Adami: eq 14 with the extrapolated wall pressure (wall density rho0).
            // Akinci eq 10: `-Psi_b p_i/rho_i^2 gradW`, the gradient of the internal energy with
            // the wall term in the density. (Pressure mirroring, `p_b = p_i` in eq 14, is
            // neither: it grew round-off into a blow-up in a closed box, measured.)
            let pb = if adami {
                boundary.pressure[b] * inv_rho0_2
            } else {
                0.0
            };
            acc_p += pressure::pair(psi, pi, pb, grad);
            if alpha > 0.0 {
                acc_p +=
                    viscosity::monaghan_pair(alpha, c0, 0.5 * hi, psi, rho_i, vi, xib, r, grad);
            }
        }
        *a = g + acc_p + lap_v * (mu / rho_i);
    });
}

/// Largest `|a|` (m/s^2), for the body-force time-step limit.
pub(crate) fn max_acceleration(a: &[Vec3]) -> Real {
    crate::reduce::max_idx(a.len(), |i| a[i].length())
}
