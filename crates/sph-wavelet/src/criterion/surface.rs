//! Surface particles (paper §4.2).
//!
//! The paper defines the fluid surface implicitly (eq 12): `phi(x) = |x - p| - h_p`, with `p`
//! the particle nearest to `x`; `phi < 0` is fluid, `phi > 0` air, and the surface particles are
//! those "near `phi = 0`". Two detectors:
//!
//! - [`SurfaceDetector::Implicit`] evaluates eq 12 literally: particle `i` is a surface
//!   particle when some point of its own sphere `x_i + h_i d` (26 lattice directions `d`) has
//!   `phi >= 0`, i.e. lies inside no other particle's ball (fluid particles with their own
//!   `h_j`, boundary particles with `h_i`), so `i`'s ball is part of the boundary of the union
//!   of balls that `phi < 0` describes. Costs 26 probes per neighbour.
//! - [`SurfaceDetector::Offset`] (default): the volume-weighted centroid of the neighbours
//!   within `h_i`, `o_i = sum_j V_j (x_j - x_i) / sum_j V_j` (self included, boundary
//!   particles with their Akinci volumes), is far from `x_i` exactly where a side of the ball
//!   is empty. In a half-space it is `3h/8` on the surface layer and about `h/8` one spacing
//!   below, so a threshold between the two (default `0.2 h`) selects the outer layer; this is
//!   the (un-normalised) colour-field gradient detector that SPEC §2 allows. One pass with no
//!   kernel evaluation. The tests check that both detectors find the outer layer of a sphere
//!   and a box.

use super::Neighborhood;
use rayon::prelude::*;
use sph_core::{Real, Vec3};

/// How surface particles are found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SurfaceDetector {
    /// Volume-weighted neighbour centroid offset above `threshold * h_i`.
    Offset {
        /// Fraction of the support radius, in (0, 1) (default 0.2).
        threshold: Real,
    },
    /// The implicit function of eq 12, probed in 26 directions.
    Implicit,
}

impl Default for SurfaceDetector {
    fn default() -> Self {
        SurfaceDetector::Offset { threshold: 0.2 }
    }
}

/// The 26 directions to the neighbours of a cube cell, normalised.
fn directions() -> Vec<Vec3> {
    let mut d = Vec::with_capacity(26);
    for z in -1i32..=1 {
        for y in -1i32..=1 {
            for x in -1i32..=1 {
                if (x, y, z) != (0, 0, 0) {
                    d.push(Vec3::new(x as Real, y as Real, z as Real).normalize());
                }
            }
        }
    }
    d
}

/// Flags the surface particles into `out`. `volume[i]` is the fluid particle volume `m / rho`
/// (used by the offset detector only).
pub fn detect_surface(
    nb: &Neighborhood<'_>,
    volume: &[Real],
    detector: SurfaceDetector,
    out: &mut [bool],
) {
    match detector {
        SurfaceDetector::Offset { threshold } => offset(nb, volume, threshold, out),
        SurfaceDetector::Implicit => implicit(nb, out),
    }
}

fn offset(nb: &Neighborhood<'_>, volume: &[Real], threshold: Real, out: &mut [bool]) {
    out.par_iter_mut().enumerate().for_each(|(i, s)| {
        let (xi, h) = (nb.x[i], nb.h(i));
        let h2 = h * h;
        let mut vsum = volume[i];
        let mut first = Vec3::ZERO;
        let mut add = |d: Vec3, vol: Real| {
            if d.length_squared() < h2 {
                vsum += vol;
                first += d * vol;
            }
        };
        for &j in nb.lists.of(i) {
            let j = j as usize;
            add(nb.domain.separation(nb.x[j], xi), volume[j]);
        }
        if let Some((b, bl)) = nb.boundary {
            for &k in bl.of(i) {
                let k = k as usize;
                add(nb.domain.separation(b.x[k], xi), b.volume[k]);
            }
        }
        *s = (first / vsum).length() > threshold * h;
    });
}

fn implicit(nb: &Neighborhood<'_>, out: &mut [bool]) {
    let dirs = directions();
    out.par_iter_mut().enumerate().for_each(|(i, s)| {
        let (xi, h) = (nb.x[i], nb.h(i));
        let covered = |y: Vec3| {
            nb.lists.of(i).iter().any(|&j| {
                let hj = nb.h(j as usize);
                nb.domain.separation(y, nb.x[j as usize]).length_squared() < hj * hj
            }) || nb.boundary.is_some_and(|(b, bl)| {
                bl.of(i)
                    .iter()
                    .any(|&k| nb.domain.separation(y, b.x[k as usize]).length_squared() < h * h)
            })
        };
        // Eq 12: phi(x_i + h d) >= 0 for some d means i's ball reaches the surface.
        *s = dirs.iter().any(|&d| !covered(xi + d * h));
    });
}
