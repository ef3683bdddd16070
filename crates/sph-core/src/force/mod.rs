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
use crate::grid::Neighbors;
use crate::kernel::{Kernel, Neighbours4, pair_pass, signed_by_layer};
use crate::lanes::{LANES, differences, separations};
use crate::math::{Real, Vec3};
use crate::multifluid::{MaterialTable, pressure_factor};
use crate::params::{BoundaryModel, SimParams, TwoScaleForm};
use crate::particles::{Layer, Particles};
use crate::simd::{Lanes4, ParticleMap, Simd, par_map};

/// Writes `a_i` = gravity + pressure + viscosity (+ boundary terms) for every particle.
///
/// `p_over_rho2` is scratch space for `p_i / rho_i^2` (multi-fluid: `p_i V_i^2`), computed
/// once per particle instead of once per pair (the same division, so the same bits);
/// `signed` for the masses with the layers ([`signed_by_layer`]) of a scene of two layers.
#[allow(clippy::too_many_arguments)]
pub(crate) fn internal_forces<K: Kernel>(
    k: &[K; 2],
    params: &SimParams,
    table: &MaterialTable,
    gravity: Vec3,
    nb: &Neighbors,
    boundary: &Boundary,
    bnb: &Neighbors,
    p: &mut Particles,
    (p_over_rho2, signed): (&mut Vec<Real>, &mut Vec<Real>),
) {
    pressure_factor(table, p, p_over_rho2);
    let q: &[Real] = p_over_rho2;
    let single = p.one_layer_one_mass();
    if !single {
        signed_by_layer(&p.mass, &p.layer, signed);
    }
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
        f.dispatch::<true>(p, q, signed, single);
    } else {
        f.dispatch::<false>(p, q, signed, single);
    }
}

/// The inputs of the force pass.
struct Forces<'a, K> {
    k: &'a [K; 2],
    params: &'a SimParams,
    table: &'a MaterialTable,
    gravity: Vec3,
    nb: &'a Neighbors,
    boundary: &'a Boundary,
    bnb: &'a Neighbors,
}

impl<K: Kernel> Forces<'_, K> {
    /// Static dispatch on periodicity and on "one layer, one mass" (see `density`).
    fn dispatch<const MULTI: bool>(
        &self,
        p: &mut Particles,
        q: &[Real],
        signed: &[Real],
        single: bool,
    ) {
        pair_pass!(
            self.params.domain.is_periodic(),
            single,
            pass::<K, MULTI>(self, p, q, signed)
        );
    }
}

fn pass<K: Kernel, const PERIODIC: bool, const SINGLE: bool, const MULTI: bool>(
    f: &Forces<'_, K>,
    p: &mut Particles,
    q: &[Real],
    signed: &[Real],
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
        signed,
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
    nb: &'a Neighbors,
    boundary: &'a Boundary,
    bnb: &'a Neighbors,
    x: &'a [Vec3],
    v: &'a [Vec3],
    mass: &'a [Real],
    rho: &'a [Real],
    pressure: &'a [Real],
    layer: &'a [Layer],
    material: &'a [u16],
    /// `p / rho^2` (multi-fluid: `p V^2`) per particle.
    q: &'a [Real],
    /// The masses with the layers in their signs ([`signed_by_layer`]; empty in `SINGLE`).
    signed: &'a [Real],
}

impl<K: Kernel, const PERIODIC: bool, const SINGLE: bool, const MULTI: bool> ParticleMap
    for ForcePass<'_, K, PERIODIC, SINGLE, MULTI>
{
    type Out = Vec3;

    #[inline(always)]
    fn at<S: Simd>(&self, s: S, i: usize) -> Vec3 {
        // Every column cut to the positions' length: one bounds check per neighbour, not five.
        let (k, x) = (self.k, self.x);
        let n = x.len();
        let (v, rho, q) = (&self.v[..n], &self.rho[..n], &self.q[..n]);
        let signed = &self.signed[..if SINGLE { 0 } else { n }];
        let (alpha, c0, mu, paper) = (self.alpha, self.c0, self.mu, self.paper);
        let own = self.layer[i].index();
        let ki = &k[own];
        let (xi, vi, mi, rho_i) = (x[i], v[i], self.mass[i], rho[i]);
        let pi = q[i];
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
        // `(v_j - v_i) c_ij` (eq 15), on the lanes of `crate::simd`.
        let mut sp = [s.splat(0.0); 3];
        let mut sv = [s.splat(0.0); 3];
        crate::for_each_chunk!(self.nb.of(i).chunks::<LANES>(), |chunk| {
            let [dx, dy, dz] = separations::<S, PERIODIC>(s, self.domain, xi, x, &chunk);
            let [vx, vy, vz] = differences(s, vi, v, &chunk);
            let (mut sw, mut rhoj, mut qj) = ([0.0; LANES], [1.0; LANES], [0.0; LANES]);
            let mut visc = [1.0; LANES];
            crate::for_each_lane!(chunk, |l, j| {
                (rhoj[l], qj[l]) = (rho[j], q[j]);
                if !SINGLE {
                    sw[l] = signed[j];
                }
                if MULTI && mu > 0.0 {
                    visc[l] = self
                        .table
                        .pair_viscosity(self.material[i], self.material[j]);
                }
            });
            // The pair terms four lanes at a time in vector registers (`crate::simd`).
            let zero = s.splat(0.0);
            let half = s.splat(0.5);
            let d2 = dz.mul_add(dz, dy.mul_add(dy, dx * dx));
            let r = d2.sqrt();
            // Both layers' kernels where the chunk has neighbours of the other layer; the
            // particle's and each neighbour's is one of the two (a select, not a branch).
            let nbr = Neighbours4::new(s.load(sw), chunk.len(), own);
            let (dw, hj) = if SINGLE || !nbr.mixed {
                (ki.dw_dr_lanes(s, r), s.splat(hi))
            } else {
                let dw = [k[0].dw_dr_lanes(s, r), k[1].dw_dr_lanes(s, r)];
                let hj = nbr.by_layer(s.splat(k[0].support()), s.splat(k[1].support()));
                (nbr.two_scale_mean(s, dw, own), hj)
            };
            // One mass: `m_j = m_i`; a padding lane (zero separation) is masked out below
            // whatever its mass.
            let mjv = if SINGLE { s.splat(mi) } else { nbr.weight };
            let rhojv = s.load(rhoj);
            // Eq 14, and Monaghan's `-m_j Pi_ij` as a fraction `num / den`, both per unit of
            // `gradW_ij = x_ij dW/r`: `s = (t den + num) dW / (r den)`, one division per pair.
            let m_pair = if MULTI {
                s.splat(inv_mi)
            } else if paper {
                half * (s.splat(mi) + mjv)
            } else {
                mjv
            };
            let t = pressure::coefficient(m_pair, s.splat(pi), s.load(qj));
            let (num, den) = if alpha > 0.0 {
                viscosity::monaghan_fraction(
                    s,
                    alpha * c0,
                    s.splat(0.25) * (s.splat(hi) + hj),
                    mjv,
                    half * (s.splat(rho_i) + rhojv),
                    vz.mul_add(dz, vy.mul_add(dy, vx * dx)),
                    d2,
                )
            } else {
                (zero, s.splat(1.0))
            };
            // Only a padding lane (zero separation) is out: the lists are exact.
            let sc = S::V::lt_select(zero, r, t.mul_add(den, num) * dw / (r * den), zero);
            sp = [
                dx.mul_add(sc, sp[0]),
                dy.mul_add(sc, sp[1]),
                dz.mul_add(sc, sp[2]),
            ];
            if mu > 0.0 {
                let vol = if paper {
                    half * (s.splat(mi / rho_i) + mjv / rhojv)
                } else {
                    mjv / rhojv
                };
                let lap = if SINGLE || !nbr.mixed {
                    ki.lap_lanes(s, r)
                } else {
                    nbr.two_scale_mean(s, [k[0].lap_lanes(s, r), k[1].lap_lanes(s, r)], own)
                };
                // `v_j - v_i = -v_ij`.
                let c = -viscosity::laplacian_coefficient(vol * s.load(visc), lap);
                let c = S::V::lt_select(zero, r, c, zero);
                sv = [sv[0] + vx * c, sv[1] + vy * c, sv[2] + vz * c];
            }
        });
        let total = |a: [S::V; 3]| Vec3::new(a[0].total(), a[1].total(), a[2].total());
        self.g + total(sp) + self.wall_terms(s, i, ki, rho0_i) + total(sv) * (mu / rho_i)
    }
}

impl<K: Kernel, const PERIODIC: bool, const SINGLE: bool, const MULTI: bool>
    ForcePass<'_, K, PERIODIC, SINGLE, MULTI>
{
    /// The wall terms of particle `i` (kernel `ki`, rest density `rho0_i`): pressure and
    /// artificial viscosity against walls at rest, LANES pairs at a time.
    #[inline(always)]
    fn wall_terms<S: Simd>(&self, s: S, i: usize, ki: &K, rho0_i: Real) -> Vec3 {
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
        let zero = s.splat(0.0);
        let mut sp = [zero; 3];
        crate::for_each_chunk!(self.bnb.of(i).chunks::<LANES>(), |chunk| {
            let [dx, dy, dz] = separations::<S, PERIODIC>(s, self.domain, xi, &boundary.x, &chunk);
            let (mut psi, mut pb) = ([0.0; LANES], [0.0; LANES]);
            crate::for_each_lane!(chunk, |l, b| {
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
            });
            let d2 = dx * dx + dy * dy + dz * dz;
            let r = d2.sqrt();
            let psi = s.load(psi);
            let t = pressure::coefficient(psi, s.splat(pi_wall), s.load(pb));
            let (num, den) = if alpha > 0.0 {
                let vx = s.splat(vi.x) * dx + s.splat(vi.y) * dy + s.splat(vi.z) * dz;
                let rho = s.splat(rho_i);
                viscosity::monaghan_fraction(s, alpha * c0, s.splat(0.5 * hi), psi, rho, vx, d2)
            } else {
                (zero, s.splat(1.0))
            };
            let dw = ki.dw_dr_lanes(s, r);
            let sc = S::V::lt_select(zero, r, (t * den + num) * dw / (r * den), zero);
            sp = [sp[0] + dx * sc, sp[1] + dy * sc, sp[2] + dz * sc];
        });
        Vec3::new(sp[0].total(), sp[1].total(), sp[2].total())
    }
}

/// Largest `|a|` (m/s^2), for the body-force time-step limit; infinite when some acceleration
/// is not finite (a NaN magnitude would be skipped by the maximum, and the step would report
/// the velocity it makes instead of the acceleration).
pub(crate) fn max_acceleration(a: &[Vec3]) -> Real {
    crate::reduce::max_idx(a.len(), |i| acceleration_magnitude(a[i]))
}

/// `|a|` as [`max_acceleration`] takes it: infinite where it is NaN. A NaN or infinite
/// component gives a NaN or infinite magnitude: one test, not three (the checks of a 12k
/// step 1.05-1.06 x with `Vec3::is_finite`, A/B).
#[inline(always)]
pub(crate) fn acceleration_magnitude(a: Vec3) -> Real {
    let l = a.length();
    if l.is_nan() { Real::INFINITY } else { l }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nan_acceleration_makes_the_largest_infinite() {
        let mut a = vec![Vec3::new(0.0, 3.0, -4.0); 9];
        assert_eq!(max_acceleration(&a), 5.0);
        a[7].x = Real::NAN;
        assert_eq!(max_acceleration(&a), Real::INFINITY);
    }
}
