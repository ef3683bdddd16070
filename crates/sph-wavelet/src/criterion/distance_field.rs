//! Approximate distance to the surface (paper §4.2, Algorithm 1).
//!
//! Surface particles get `d = 0`; then `d_i = min(d_i, d_j + |x_i - x_j|)` is relaxed over
//! neighbour pairs, one hop per iteration, like the paper's tag propagation. Two changes make
//! it cheap (SPEC §2 asks for a small share of the step, where the paper spent 60 %):
//!
//! - **Frontier:** in each iteration only particles with a neighbour that changed in the
//!   previous one are looked at, and only through those neighbours (the others were already
//!   taken into account), so the work is proportional to the particles near the surface.
//! - **Cap:** values never grow past `cap` (the largest threshold plus one support): a particle
//!   deeper than that keeps `d = cap` and stops the propagation, since deeper values are never
//!   used. The iteration count is then about `cap / hop` whatever the particle count.
//!
//! Each iteration reads the previous iteration's values only (Jacobi order), so the result is
//! the same for any thread count. The value is the shortest path through the neighbour graph
//! from a surface particle, an upper bound of the Euclidean distance to the nearest surface
//! particle; the tests measure the difference.

use super::Neighborhood;
use rayon::prelude::*;
use sph_core::Real;
use std::sync::atomic::{AtomicBool, Ordering};

/// Statistics of one evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DistanceField {
    /// Relaxation sweeps until nothing changed.
    pub iterations: usize,
    /// Particles below the cap.
    pub finite: usize,
}

/// Writes `d_i` into `out` from the surface flags.
pub fn distance_field(
    nb: &Neighborhood<'_>,
    surface: &[bool],
    cap: Real,
    out: &mut [Real],
) -> DistanceField {
    out.par_iter_mut()
        .zip(surface.par_iter())
        .for_each(|(d, &s)| *d = if s { 0.0 } else { cap });
    let n = out.len();
    let mut changed: Vec<bool> = surface.to_vec();
    let mut frontier: Vec<usize> = (0..n).into_par_iter().filter(|&i| surface[i]).collect();
    let mark: Vec<AtomicBool> = (0..n).map(|_| AtomicBool::new(false)).collect();
    let mut iterations = 0;
    while !frontier.is_empty() {
        // Candidates: the neighbours of the particles that changed last sweep (the lists are
        // symmetric), marked in parallel (a mark is only ever set, so the order of the
        // stores does not matter), then collected in index order so the sweep is the same for
        // any thread count. (Marked one by one on one thread, the pass took 1.27 x as long at
        // 120k particles on two threads.)
        frontier.par_iter().for_each(|&j| {
            for k in nb.lists.of(j) {
                let k = k as usize;
                if !surface[k] {
                    mark[k].store(true, Ordering::Relaxed);
                }
            }
        });
        let cand: Vec<usize> = (0..n)
            .into_par_iter()
            .filter(|&k| mark[k].load(Ordering::Relaxed))
            .collect();
        let prev: &[Real] = out;
        let update: Vec<Option<Real>> = cand
            .par_iter()
            .map(|&i| {
                let mut best = prev[i];
                for j in nb.lists.of(i) {
                    let j = j as usize;
                    if changed[j] {
                        let r = nb.domain.separation(nb.x[i], nb.x[j]).length();
                        best = best.min(prev[j] + r);
                    }
                }
                (best < prev[i]).then_some(best)
            })
            .collect();
        for &j in &frontier {
            changed[j] = false;
        }
        frontier.clear();
        for (&i, u) in cand.iter().zip(&update) {
            mark[i].store(false, Ordering::Relaxed);
            if let Some(v) = u {
                out[i] = *v;
                changed[i] = true;
                frontier.push(i);
            }
        }
        if !frontier.is_empty() {
            iterations += 1;
        }
    }
    DistanceField {
        iterations,
        finite: out.par_iter().filter(|d| **d < cap).count(),
    }
}
