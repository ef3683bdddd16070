//! Internal forces: pressure (eq 14), viscosity (eq 15), artificial viscosity and gravity, in
//! one pass over the neighbour lists. The pair terms live in their own modules. A multi-fluid
//! scene takes the pressure and viscosity of [`crate::multifluid`] (`MULTI`).

mod pressure;
pub mod surface_tension;
mod viscosity;

use crate::boundary::Boundary;
use crate::domain::Domain;
use crate::grid::NeighborLists;
use crate::kernel::{Kernel, outside_pair_support, pair_pass};
use crate::math::{Real, Vec3};
use crate::multifluid::{MaterialTable, pressure_factor};
use crate::params::{BoundaryModel, SimParams, TwoScaleForm};
use crate::particles::Particles;
use rayon::prelude::*;

/// Writes `a_i` = gravity + pressure + viscosity (+ boundary terms) for every particle.
///
/// `p_over_rho2` is scratch space for `p_i / rho_i^2` (multi-fluid: `p_i V_i^2`), computed
/// once per particle instead of once per pair (the same division, so the same bits).
#[allow(clippy::too_many_arguments)]
pub(crate) fn internal_forces<K: Kernel>(
    k: &[K; 2],
    params: &SimParams,
    table: &MaterialTable,
    gravity: Vec3,
    nb: &NeighborLists,
    boundary: &Boundary,
    bnb: &NeighborLists,
    p: &mut Particles,
    p_over_rho2: &mut Vec<Real>,
) {
    pressure_factor(table, p, p_over_rho2);
    let q: &[Real] = p_over_rho2;
    let f = Forces {
        k,
        params,
        table,
        gravity,
        nb,
        boundary,
        bnb,
    };
    if table.multi {
        f.dispatch::<true>(p, q);
    } else {
        f.dispatch::<false>(p, q);
    }
}

/// The inputs of the force pass.
struct Forces<'a, K> {
    k: &'a [K; 2],
    params: &'a SimParams,
    table: &'a MaterialTable,
    gravity: Vec3,
    nb: &'a NeighborLists,
    boundary: &'a Boundary,
    bnb: &'a NeighborLists,
}

impl<K: Kernel> Forces<'_, K> {
    /// Static dispatch on periodicity and on "one layer only" (see `density`).
    fn dispatch<const MULTI: bool>(&self, p: &mut Particles, q: &[Real]) {
        let single = p.count_per_layer().contains(&0);
        pair_pass!(
            self.params.domain.is_periodic(),
            single,
            pass::<K, MULTI>(self, p, q)
        );
    }
}

fn pass<K: Kernel, const PERIODIC: bool, const SINGLE: bool, const MULTI: bool>(
    f: &Forces<'_, K>,
    p: &mut Particles,
    q: &[Real],
) {
    let (k, params, table, gravity) = (f.k, f.params, f.table, f.gravity);
    let (nb, boundary, bnb) = (f.nb, f.boundary, f.bnb);
    let domain: &Domain = &params.domain;
    let paper = params.form == TwoScaleForm::Paper;
    let adami = params.boundary_model == BoundaryModel::Adami2012;
    let inv_rho0_2 = 1.0 / (params.fluid.rest_density * params.fluid.rest_density);
    let f = &params.fluid;
    let (mut mu, alpha, c0, rho0, g) = (
        f.viscosity,
        f.artificial_viscosity,
        f.speed_of_sound,
        f.rest_density,
        gravity,
    );
    if MULTI {
        // Only a switch here: the pair viscosity is per material pair.
        mu = if table.any_viscous() { 1.0 } else { 0.0 };
    }
    let (x, v, mass, rho, layer) = (&p.x, &p.v, &p.mass, &p.density, &p.layer);
    let (material, pressure) = (&p.material, &p.pressure);
    p.a.par_iter_mut().enumerate().for_each(|(i, a)| {
        let ki = &k[layer[i].index()];
        let (xi, vi, mi, rho_i) = (x[i], v[i], mass[i], rho[i]);
        let pi = q[i];
        // Multi-fluid: `1/m_i` of `-(1/m_i) (p_i V_i^2 + p_j V_j^2) gradW`, and the particle's
        // own rest density for the walls.
        let inv_mi = if MULTI { 1.0 / mi } else { 0.0 };
        let rho0_i = if MULTI { table.rho0(material, i) } else { rho0 };
        let rho0_i2 = rho0_i * rho0_i;
        let hi = ki.support();
        let hi2 = hi * hi;
        // The wall term takes `p_i / rho_i^2` also in a multi-fluid scene.
        let pi_wall = if MULTI {
            pressure[i] / (rho_i * rho_i)
        } else {
            pi
        };
        let mut acc_p = Vec3::ZERO;
        let mut lap_v = Vec3::ZERO;
        for &j in nb.of(i) {
            let j = j as usize;
            // One layer: both kernels are the same instance, so kernel values are shared.
            let kj = if SINGLE { ki } else { &k[layer[j].index()] };
            let xij = domain.separation_as::<PERIODIC>(xi, x[j]);
            let d2 = xij.length_squared();
            // Out of range (superset lists with a skin): every term is exactly zero.
            if outside_pair_support::<K, SINGLE>(ki, kj, hi2, d2) {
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
            let m_pair = if MULTI {
                inv_mi
            } else if paper {
                0.5 * (mi + mass[j])
            } else {
                mass[j]
            };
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
                let vol = if MULTI {
                    vol * table.pair_viscosity(material[i], material[j])
                } else {
                    vol
                };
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
            let psi = rho0_i * boundary.volume[b];
            // Adami: eq 14 with the extrapolated wall pressure (wall density rho0).
            // Akinci eq 10: `-Psi_b p_i/rho_i^2 gradW`, the gradient of the internal energy with
            // the wall term in the density. (Pressure mirroring, `p_b = p_i` in eq 14, is
            // neither: it grew round-off into a blow-up in a closed box, measured.)
            let pb = match (adami, MULTI) {
                (true, false) => boundary.pressure[b] * inv_rho0_2,
                (true, true) => boundary.pressure[b] / rho0_i2,
                (false, _) => 0.0,
            };
            acc_p += pressure::pair(psi, pi_wall, pb, grad);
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
