//! Zeroth-order correction of the pressure force at a two-scale layer interface.
//!
//! With the symmetrised kernel of eq 14 the gradient sum `E_i = sum_j V_j gradW_ij` (walls
//! included, `V_b` their lattice volumes) does not vanish next to a Large/Small interface,
//! even on perfect lattices and in the continuum limit: a particle's neighbours on the other
//! side of the interface are seen through the mean of two kernels, on its own side through
//! one. The conservative pressure force carries `-2 (p_i / rho_i) E_i`, about `g` at the
//! mid-depth interface of the two-layer hydrostatic tank, and drives a spurious flow there.
//!
//! The pair gradient is replaced, for the pressure term only, by
//!
//! ```text
//! G_ij = gradW_ij - (a_i - a_j) W_ij,       G_ib = gradW_ib - a_i W_ib   (walls)
//! ```
//!
//! with `W_ij` the symmetrised kernel. `G_ij = -G_ji` for any vectors `a`, so the pair forces
//! stay equal and opposite and momentum is conserved to round-off. `a` is chosen so that the
//! zeroth-order sum `sum_j V_j G_ij + sum_b V_b G_ib = E_i - a_i S_i + sum_j V_j W_ij a_j`
//! (`S_i = sum_{j != i} V_j W_ij + sum_b V_b W_ib`) vanishes, by Jacobi sweeps from `a = 0`:
//!
//! ```text
//! a_i <- (E_i + sum_j V_j W_ij a_j) / S_i
//! ```
//!
//! on the particles that have a neighbour of the other layer and a full neighbourhood
//! (Shepard sum `c_i >= 0.9`: the correction is not applied at a free surface, where the
//! conservative form's `E_i` is what the free-surface condition rests on); `a = 0` elsewhere.
//! The correction of the pressure acceleration is then
//!
//! `-sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) (G_ij - gradW_ij) = sum_j m_j (p_i/rho_i^2 +
//! p_j/rho_j^2) (a_i - a_j) W_ij` (+ the Adami wall term with `p_b / rho0^2`).
//!
//! This is the antisymmetric form `(a_i - a_j) W_ij` of a zeroth-order (Shepard-type)
//! gradient correction, in the spirit of Bonet & Lok 1999 (Comput. Methods Appl. Mech. Engrg.
//! 180:97, §3, the corrected gradient) but built so the pair force stays antisymmetric.
//! Single-fluid scenes only (the multi-fluid pressure of [`crate::multifluid`] is not
//! corrected).

use crate::boundary::Boundary;
use crate::domain::Domain;
use crate::grid::NeighborLists;
use crate::kernel::Kernel;
use crate::math::{Real, Vec3};
use crate::params::BoundaryModel;
use crate::particles::Particles;
use rayon::prelude::*;

/// Shepard sum below which a particle is at a free surface and left uncorrected.
const FULL_NEIGHBOURHOOD: Real = 0.9;

/// Scratch columns of the correction, kept between steps to reuse their buffers.
#[derive(Default)]
pub(crate) struct InterfaceScratch {
    e: Vec<Vec3>,
    s: Vec<Real>,
    mask: Vec<bool>,
    a: Vec<Vec3>,
    next: Vec<Vec3>,
}

/// Adds the correction to `acc` after `sweeps` Jacobi sweeps (nothing when `sweeps == 0`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn correct<K: Kernel>(
    k: &[K; 2],
    sweeps: u32,
    domain: &Domain,
    model: BoundaryModel,
    rho0: Real,
    nb: &NeighborLists,
    boundary: &Boundary,
    bnb: &NeighborLists,
    p: &Particles,
    acc: &mut [Vec3],
    scratch: &mut InterfaceScratch,
) {
    if sweeps == 0 || p.count_per_layer().contains(&0) {
        return;
    }
    let n = p.len();
    let (x, mass, rho, layer) = (&p.x, &p.mass, &p.density, &p.layer);
    let pair_w =
        |i: usize, j: usize, r: Real| 0.5 * (k[layer[i].index()].w(r) + k[layer[j].index()].w(r));
    let sc = scratch;
    // E_i, S_i and the mask.
    let mut es: Vec<(Vec3, Real, bool)> = Vec::with_capacity(n);
    (0..n)
        .into_par_iter()
        .map(|i| {
            let ki = &k[layer[i].index()];
            let (mut e, mut s) = (Vec3::ZERO, 0.0);
            let mut mixed = false;
            for &j in nb.of(i) {
                let j = j as usize;
                let xij = domain.separation(x[i], x[j]);
                let r = xij.length();
                if r <= 0.0 {
                    continue;
                }
                let kj = &k[layer[j].index()];
                let v = mass[j] / rho[j];
                e += xij * (v * 0.5 * (ki.dw_dr(r) + kj.dw_dr(r)) / r);
                s += v * 0.5 * (ki.w(r) + kj.w(r));
                mixed |= layer[j] != layer[i];
            }
            for &b in bnb.of(i) {
                let b = b as usize;
                let xib = domain.separation(x[i], boundary.x[b]);
                let r = xib.length();
                if r <= 0.0 || r >= ki.support() {
                    continue;
                }
                e += xib * (boundary.volume[b] * ki.dw_dr(r) / r);
                s += boundary.volume[b] * ki.w(r);
            }
            let shepard = s + mass[i] / rho[i] * ki.w_zero();
            (e, s, mixed && shepard >= FULL_NEIGHBOURHOOD)
        })
        .collect_into_vec(&mut es);
    sc.e.clear();
    sc.s.clear();
    sc.mask.clear();
    sc.e.extend(es.iter().map(|t| t.0));
    sc.s.extend(es.iter().map(|t| t.1));
    sc.mask.extend(es.iter().map(|t| t.2));
    if !sc.mask.iter().any(|&m| m) {
        return;
    }
    // Jacobi sweeps from a = 0.
    sc.a.clear();
    sc.a.resize(n, Vec3::ZERO);
    for _ in 0..sweeps {
        let (a, e, s, mask) = (&sc.a, &sc.e, &sc.s, &sc.mask);
        (0..n)
            .into_par_iter()
            .map(|i| {
                if !mask[i] {
                    return Vec3::ZERO;
                }
                let mut sum = e[i];
                for &j in nb.of(i) {
                    let j = j as usize;
                    if !mask[j] {
                        continue;
                    }
                    let r = domain.separation(x[i], x[j]).length();
                    sum += a[j] * (mass[j] / rho[j] * pair_w(i, j, r));
                }
                sum / s[i]
            })
            .collect_into_vec(&mut sc.next);
        std::mem::swap(&mut sc.a, &mut sc.next);
    }
    // The correction of the pressure acceleration.
    let (a, mask) = (&sc.a, &sc.mask);
    let q = |i: usize| p.pressure[i] / (rho[i] * rho[i]);
    let adami = model == BoundaryModel::Adami2012;
    acc.par_iter_mut().enumerate().for_each(|(i, out)| {
        let ki = &k[layer[i].index()];
        let qi = q(i);
        let mut f = Vec3::ZERO;
        for &j in nb.of(i) {
            let j = j as usize;
            if !mask[i] && !mask[j] {
                continue;
            }
            let r = domain.separation(x[i], x[j]).length();
            if r <= 0.0 {
                continue;
            }
            f += (a[i] - a[j]) * (mass[j] * (qi + q(j)) * pair_w(i, j, r));
        }
        if mask[i] {
            // Adami: `-psi (q_i + p_b/rho0^2) G_ib`; Akinci: `-psi q_i G_ib`.
            for &b in bnb.of(i) {
                let b = b as usize;
                let r = domain.separation(x[i], boundary.x[b]).length();
                if r >= ki.support() {
                    continue;
                }
                let pb = if adami {
                    boundary.pressure[b] / (rho0 * rho0)
                } else {
                    0.0
                };
                f += a[i] * (rho0 * boundary.volume[b] * (qi + pb) * ki.w(r));
            }
        }
        *out += f;
    });
}
