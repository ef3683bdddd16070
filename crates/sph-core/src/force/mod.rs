//! Internal forces: pressure (eq 14), viscosity (eq 15), artificial viscosity and gravity, in
//! one pass over the neighbour lists. The pair terms live in their own modules. A multi-fluid
//! scene takes the pressure and viscosity of [`crate::multifluid`] (`MULTI`).

// Lane loops index several arrays by the lane number (`crate::lanes`).
#![allow(clippy::needless_range_loop)]

mod pressure;
pub mod surface_tension;
mod viscosity;

use crate::boundary::Boundary;
use crate::domain::Domain;
use crate::grid::NeighborLists;
use crate::kernel::{Kernel, pair_pass};
use crate::lanes::{LANES, LaneSum3, dot, keep, norm2, put3};
use crate::math::{Real, Vec3};
use crate::multifluid::{MaterialTable, pressure_factor};
use crate::params::{BoundaryModel, SimParams, TwoScaleForm};
use crate::particles::{Layer, Particles};
use crate::simd::{ParticleMap, par_map};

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
    let params = f.params;
    let fl = &params.fluid;
    let mut mu = fl.viscosity;
    if MULTI {
        // Only a switch here: the pair viscosity is per material pair.
        mu = if f.table.any_viscous() { 1.0 } else { 0.0 };
    }
    let map = ForcePass::<K, PERIODIC, SINGLE, MULTI> {
        k: f.k,
        table: f.table,
        domain: &params.domain,
        paper: params.form == TwoScaleForm::Paper,
        adami: params.boundary_model == BoundaryModel::Adami2012,
        inv_rho0_2: 1.0 / (fl.rest_density * fl.rest_density),
        mu,
        alpha: fl.artificial_viscosity,
        c0: fl.speed_of_sound,
        rho0: fl.rest_density,
        g: f.gravity,
        nb: f.nb,
        boundary: f.boundary,
        bnb: f.bnb,
        x: &p.x,
        v: &p.v,
        mass: &p.mass,
        rho: &p.density,
        pressure: &p.pressure,
        layer: &p.layer,
        material: &p.material,
        q,
    };
    par_map(&map, &mut p.a);
}

/// The force pass: everything one particle's acceleration reads.
struct ForcePass<'a, K, const PERIODIC: bool, const SINGLE: bool, const MULTI: bool> {
    k: &'a [K; 2],
    table: &'a MaterialTable,
    domain: &'a Domain,
    paper: bool,
    adami: bool,
    inv_rho0_2: Real,
    mu: Real,
    alpha: Real,
    c0: Real,
    rho0: Real,
    g: Vec3,
    nb: &'a NeighborLists,
    boundary: &'a Boundary,
    bnb: &'a NeighborLists,
    x: &'a [Vec3],
    v: &'a [Vec3],
    mass: &'a [Real],
    rho: &'a [Real],
    pressure: &'a [Real],
    layer: &'a [Layer],
    material: &'a [u16],
    /// `p / rho^2` (multi-fluid: `p V^2`) per particle.
    q: &'a [Real],
}

impl<K: Kernel, const PERIODIC: bool, const SINGLE: bool, const MULTI: bool> ParticleMap
    for ForcePass<'_, K, PERIODIC, SINGLE, MULTI>
{
    type Out = Vec3;

    #[inline(always)]
    fn at(&self, i: usize) -> Vec3 {
        let (k, x, v, mass, rho) = (self.k, self.x, self.v, self.mass, self.rho);
        let (alpha, c0, mu, paper) = (self.alpha, self.c0, self.mu, self.paper);
        let ki = &k[self.layer[i].index()];
        let (xi, vi, mi, rho_i) = (x[i], v[i], mass[i], rho[i]);
        let pi = self.q[i];
        // Multi-fluid: `1/m_i` of `-(1/m_i) (p_i V_i^2 + p_j V_j^2) gradW`, and the particle's
        // own rest density for the walls.
        let inv_mi = if MULTI { 1.0 / mi } else { 0.0 };
        let rho0_i = if MULTI {
            self.table.rho0(self.material, i)
        } else {
            self.rho0
        };
        let hi = ki.support();
        // Pair terms LANES at a time (`crate::lanes`): `sp` sums `x_ij s_ij` (pressure and
        // artificial viscosity both act along `gradW_ij = x_ij dW/r`), `sv` sums
        // `(v_j - v_i) c_ij` (eq 15). Each lane loop is straight-line code, so it vectorises.
        let mut sp = LaneSum3::default();
        let mut sv = LaneSum3::default();
        for chunk in self.nb.of(i).chunks(LANES) {
            let (mut xij, mut vij) = ([[0.0; LANES]; 3], [[0.0; LANES]; 3]);
            let (mut mj, mut rhoj, mut qj) = ([0.0; LANES], [1.0; LANES], [0.0; LANES]);
            let (mut small, mut visc) = ([false; LANES], [1.0; LANES]);
            for (l, &j) in chunk.iter().enumerate() {
                let j = j as usize;
                put3(&mut xij, l, self.domain.separation_as::<PERIODIC>(xi, x[j]));
                put3(&mut vij, l, vi - v[j]);
                (mj[l], rhoj[l], qj[l]) = (mass[j], rho[j], self.q[j]);
                small[l] = !SINGLE && self.layer[j] == Layer::Small;
                if MULTI && mu > 0.0 {
                    visc[l] = self
                        .table
                        .pair_viscosity(self.material[i], self.material[j]);
                }
            }
            let (mut r, mut d2, mut dw) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
            let (mut hj, mut active) = ([hi; LANES], [false; LANES]);
            for l in 0..LANES {
                d2[l] = norm2(&xij, l);
                r[l] = d2[l].sqrt();
                let dwi = ki.dw_dr(r[l]);
                if SINGLE {
                    dw[l] = dwi;
                    // The lists are exact (within the pair radius): only a padding lane
                    // (zero separation) is out.
                    active[l] = r[l] > 0.0;
                } else {
                    // Both layers' kernels, then the neighbour's: a select, not a branch.
                    let (d0, d1) = (k[0].dw_dr(r[l]), k[1].dw_dr(r[l]));
                    let (h0, h1) = (k[0].support(), k[1].support());
                    hj[l] = if small[l] { h1 } else { h0 };
                    dw[l] = 0.5 * (dwi + if small[l] { d1 } else { d0 });
                    active[l] = r[l] > 0.0;
                }
            }
            // Eq 14, and Monaghan's `-m_j Pi_ij` as a fraction `num / den`, both per unit of
            // `gradW_ij = x_ij dW/r`: `s = (t den + num) dW / (r den)`, one division per pair.
            let (mut t, mut num, mut den) = ([0.0; LANES], [0.0; LANES], [1.0; LANES]);
            for l in 0..LANES {
                let m_pair = if MULTI {
                    inv_mi
                } else if paper {
                    0.5 * (mi + mj[l])
                } else {
                    mj[l]
                };
                t[l] = pressure::coefficient(m_pair, pi, qj[l]);
            }
            if alpha > 0.0 {
                for l in 0..LANES {
                    (num[l], den[l]) = viscosity::monaghan_fraction(
                        alpha,
                        c0,
                        0.25 * (hi + hj[l]),
                        mj[l],
                        0.5 * (rho_i + rhoj[l]),
                        dot(&vij, &xij, l),
                        d2[l],
                    );
                }
            }
            let mut s = [0.0; LANES];
            for l in 0..LANES {
                s[l] = keep(
                    active[l],
                    (t[l] * den[l] + num[l]) * dw[l] / (r[l] * den[l]),
                );
            }
            sp.add_scaled(&xij, &s);
            if mu > 0.0 {
                let mut c = [0.0; LANES];
                for l in 0..LANES {
                    let vol = if paper {
                        0.5 * (mi / rho_i + mj[l] / rhoj[l])
                    } else {
                        mj[l] / rhoj[l]
                    };
                    let li = ki.lap(r[l]);
                    let lap = if SINGLE {
                        li
                    } else {
                        let (l0, l1) = (k[0].lap(r[l]), k[1].lap(r[l]));
                        0.5 * (li + if small[l] { l1 } else { l0 })
                    };
                    // `v_j - v_i = -v_ij`.
                    c[l] = keep(
                        active[l],
                        -viscosity::laplacian_coefficient(vol * visc[l], lap),
                    );
                }
                sv.add_scaled(&vij, &c);
            }
        }
        self.g + sp.total() + self.wall_terms(i, ki, rho0_i) + sv.total() * (mu / rho_i)
    }
}

impl<K: Kernel, const PERIODIC: bool, const SINGLE: bool, const MULTI: bool>
    ForcePass<'_, K, PERIODIC, SINGLE, MULTI>
{
    /// The wall terms of particle `i` (kernel `ki`, rest density `rho0_i`): pressure and
    /// artificial viscosity against walls at rest, LANES pairs at a time.
    #[inline(always)]
    fn wall_terms(&self, i: usize, ki: &K, rho0_i: Real) -> Vec3 {
        let (boundary, alpha, c0) = (self.boundary, self.alpha, self.c0);
        let (xi, vi, rho_i) = (self.x[i], self.v[i], self.rho[i]);
        let hi = ki.support();
        let rho0_i2 = rho0_i * rho0_i;
        // The wall term takes `p_i / rho_i^2` also in a multi-fluid scene.
        let pi_wall = if MULTI {
            self.pressure[i] / (rho_i * rho_i)
        } else {
            self.q[i]
        };
        let mut sp = LaneSum3::default();
        for chunk in self.bnb.of(i).chunks(LANES) {
            let mut xib = [[0.0; LANES]; 3];
            let (mut psi, mut pb) = ([0.0; LANES], [0.0; LANES]);
            for (l, &b) in chunk.iter().enumerate() {
                let b = b as usize;
                put3(
                    &mut xib,
                    l,
                    self.domain.separation_as::<PERIODIC>(xi, boundary.x[b]),
                );
                psi[l] = rho0_i * boundary.volume[b];
                // Adami: eq 14 with the extrapolated wall pressure (wall density rho0).
                // Akinci eq 10: `-Psi_b p_i/rho_i^2 gradW`, the gradient of the internal
                // energy with the wall term in the density. (Pressure mirroring, `p_b = p_i`
                // in eq 14, is neither: it grew round-off into a blow-up in a closed box,
                // measured.)
                pb[l] = match (self.adami, MULTI) {
                    (true, false) => boundary.pressure[b] * self.inv_rho0_2,
                    (true, true) => boundary.pressure[b] / rho0_i2,
                    (false, _) => 0.0,
                };
            }
            let mut s = [0.0; LANES];
            for l in 0..LANES {
                let d2 = norm2(&xib, l);
                let r = d2.sqrt();
                let active = r > 0.0;
                let t = pressure::coefficient(psi[l], pi_wall, pb[l]);
                let (num, den) = if alpha > 0.0 {
                    let vx = vi.x * xib[0][l] + vi.y * xib[1][l] + vi.z * xib[2][l];
                    viscosity::monaghan_fraction(alpha, c0, 0.5 * hi, psi[l], rho_i, vx, d2)
                } else {
                    (0.0, 1.0)
                };
                s[l] = keep(active, (t * den + num) * ki.dw_dr(r) / (r * den));
            }
            sp.add_scaled(&xib, &s);
        }
        sp.total()
    }
}

/// Largest `|a|` (m/s^2), for the body-force time-step limit.
pub(crate) fn max_acceleration(a: &[Vec3]) -> Real {
    crate::reduce::max_idx(a.len(), |i| a[i].length())
}
