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
//! on the particles within one neighbour ring of one with a neighbour of the other layer
//! ([`MASK_RINGS`]) and with a full neighbourhood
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
//! corrected). Made for near-hydrostatic interfaces: in a stirred periodic box (random
//! 0.5 m/s on a jittered lattice, `tests/conservation.rs`) the corrected run overcompresses
//! at step 256 where the uncorrected one runs 1000 steps. Where the mask covers a whole
//! region without walls or uncorrected neighbours, a constant `a` is in the null space of the
//! sweeps (it leaves every `G_ij` inside unchanged) and only their count bounds it.

use crate::boundary::Boundary;
use crate::domain::Domain;
use crate::grid::Neighbors;
use crate::kernel::Kernel;
use crate::math::{Real, Vec3};
use crate::params::BoundaryModel;
use crate::particles::Particles;
use rayon::prelude::*;

/// Neighbour rings by which the corrected region extends past the particles with a neighbour
/// of the other layer. At its edge the unmasked neighbours' zeroth-order sum carries
/// `-sum_j V_j W_ij a_j`; one ring further out `a` has relaxed towards zero (two-layer
/// hydrostatic tank, 10 sweeps: largest spurious speed 1.06 % of sqrt(gH) with none, 0.54 %
/// with one).
const MASK_RINGS: usize = 1;

/// Shepard sum below which a particle is at a free surface and left uncorrected.
const FULL_NEIGHBOURHOOD: Real = 0.9;

/// Scratch of the correction, kept between steps to reuse its buffers.
#[derive(Default)]
pub(crate) struct InterfaceScratch {
    /// Per particle: a candidate (mixed, or within `MASK_RINGS` of one), then corrected (a
    /// candidate with a full neighbourhood).
    mask: Vec<bool>,
    grown: Vec<bool>,
    /// The candidates and their neighbours, ascending.
    touched: Vec<u32>,
    /// Per touched particle: `E_i`, `S_i`, and its pairs with a candidate end (`j`, `W_ij`).
    rows: Vec<Row>,
    /// Per particle: the correction vector `a`, and the next sweep's.
    a: Vec<Vec3>,
    next: Vec<Vec3>,
}

/// One touched particle's sums and pair weights.
#[derive(Default)]
struct Row {
    e: Vec3,
    s: Real,
    pairs: Vec<(u32, Real)>,
}

/// Adds the correction to `acc` after `sweeps` Jacobi sweeps. The caller runs it only where
/// both layers are present. Kernel values are taken once per pair with a corrected end; the
/// sweeps reuse them.
#[allow(clippy::too_many_arguments)]
pub(crate) fn correct<K: Kernel>(
    k: &[K; 2],
    sweeps: u32,
    domain: &Domain,
    model: BoundaryModel,
    rho0: Real,
    nb: &Neighbors,
    boundary: &Boundary,
    bnb: &Neighbors,
    p: &Particles,
    acc: &mut [Vec3],
    scratch: &mut InterfaceScratch,
) {
    let n = p.len();
    let (x, mass, rho, layer) = (&p.x, &p.mass, &p.density, &p.layer);
    let sc = scratch;
    // The mixed particles (a neighbour of the other layer), `MASK_RINGS` neighbour rings
    // wider (see the constant): no kernel work yet.
    (0..n)
        .into_par_iter()
        .map(|i| nb.of(i).iter().any(|j| layer[j as usize] != layer[i]))
        .collect_into_vec(&mut sc.mask);
    for _ in 0..MASK_RINGS {
        grow(nb, &sc.mask, &mut sc.grown);
        std::mem::swap(&mut sc.mask, &mut sc.grown);
    }
    // The candidates and their neighbours, ascending.
    grow(nb, &sc.mask, &mut sc.grown);
    sc.touched.clear();
    sc.touched
        .extend((0..n as u32).filter(|&i| sc.grown[i as usize]));
    if sc.touched.is_empty() {
        return;
    }
    // Rows: `E_i`, `S_i` (`S_i` without the self term) of the candidates, and the pair
    // weights of every pair with a candidate end.
    let candidate = &sc.mask;
    sc.touched
        .par_iter()
        .map(|&i| {
            let i = i as usize;
            let ki = &k[layer[i].index()];
            let mut row = Row::default();
            for j in nb.of(i) {
                let j = j as usize;
                let xij = domain.separation(x[i], x[j]);
                let r = xij.length();
                if r <= 0.0 || !(candidate[i] || candidate[j]) {
                    continue;
                }
                let kj = &k[layer[j].index()];
                let w = 0.5 * (ki.w(r) + kj.w(r));
                if candidate[i] {
                    let v = mass[j] / rho[j];
                    row.e += xij * (v * 0.5 * (ki.dw_dr(r) + kj.dw_dr(r)) / r);
                    row.s += v * w;
                }
                row.pairs.push((j as u32, w));
            }
            if candidate[i] {
                for b in bnb.of(i) {
                    let b = b as usize;
                    let xib = domain.separation(x[i], boundary.x[b]);
                    let r = xib.length();
                    if r <= 0.0 || r >= ki.support() {
                        continue;
                    }
                    row.e += xib * (boundary.volume[b] * ki.dw_dr(r) / r);
                    row.s += boundary.volume[b] * ki.w(r);
                }
            }
            row
        })
        .collect_into_vec(&mut sc.rows);
    // Corrected: the candidates whose neighbourhood is full (Shepard sum `S_i` plus the self
    // term).
    for (&i, row) in sc.touched.iter().zip(&sc.rows) {
        let i = i as usize;
        if sc.mask[i] {
            let self_term = mass[i] / rho[i] * k[layer[i].index()].w_zero();
            sc.mask[i] = self_term + row.s >= FULL_NEIGHBOURHOOD;
        }
    }
    let mask = &sc.mask;
    // Jacobi sweeps from a = 0, on the corrected particles.
    sc.a.clear();
    sc.a.resize(n, Vec3::ZERO);
    sc.next.clone_from(&sc.a);
    for _ in 0..sweeps {
        let (a, rows) = (&sc.a, &sc.rows);
        let next: Vec<(usize, Vec3)> = sc
            .touched
            .par_iter()
            .zip(rows.par_iter())
            .filter(|(i, _)| mask[**i as usize])
            .map(|(&i, row)| {
                let sum = row.pairs.iter().filter(|(j, _)| mask[*j as usize]).fold(
                    row.e,
                    |sum, &(j, w)| {
                        let j = j as usize;
                        sum + a[j] * (mass[j] / rho[j] * w)
                    },
                );
                (i as usize, sum / row.s)
            })
            .collect();
        for (i, v) in next {
            sc.next[i] = v;
        }
        std::mem::swap(&mut sc.a, &mut sc.next);
    }
    // The correction of the pressure acceleration.
    let a = &sc.a;
    let q = |i: usize| p.pressure[i] / (rho[i] * rho[i]);
    let adami = model == BoundaryModel::Adami2012;
    let forces: Vec<Vec3> = sc
        .touched
        .par_iter()
        .zip(sc.rows.par_iter())
        .map(|(&i, row)| {
            let i = i as usize;
            let qi = q(i);
            let mut f = row
                .pairs
                .iter()
                .filter(|(j, _)| mask[i] || mask[*j as usize])
                .fold(Vec3::ZERO, |f, &(j, w)| {
                    let j = j as usize;
                    f + (a[i] - a[j]) * (mass[j] * (qi + q(j)) * w)
                });
            if mask[i] {
                // Adami: `-psi (q_i + p_b/rho0^2) G_ib`; Akinci: `-psi q_i G_ib`.
                let ki = &k[layer[i].index()];
                for b in bnb.of(i) {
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
            f
        })
        .collect();
    for (&i, f) in sc.touched.iter().zip(forces) {
        acc[i as usize] += f;
    }
}

/// `out[i]`: `mask[i]` or a neighbour's.
fn grow(nb: &Neighbors, mask: &[bool], out: &mut Vec<bool>) {
    (0..mask.len())
        .into_par_iter()
        .map(|i| mask[i] || nb.of(i).iter().any(|j| mask[j as usize]))
        .collect_into_vec(out);
}
