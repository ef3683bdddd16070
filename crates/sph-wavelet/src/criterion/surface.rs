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
use sph_core::grid::Pairs;
use sph_core::lanes::{LANES, separations_in};
use sph_core::simd::{Lanes4, ParticleMap, Simd, par_map};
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
    par_map(
        &OffsetMap {
            nb,
            volume,
            threshold,
        },
        out,
    );
}

/// The centroid-offset test of one particle.
struct OffsetMap<'a> {
    nb: &'a Neighborhood<'a>,
    volume: &'a [Real],
    threshold: Real,
}

impl ParticleMap for OffsetMap<'_> {
    type Out = bool;

    #[inline(always)]
    fn at<S: Simd>(&self, s: S, i: usize) -> bool {
        let nb = self.nb;
        let (xi, h) = (nb.x[i], nb.h(i));
        let h2 = h * h;
        let mut moments = Moments::new(s);
        moments.add(s, nb, xi, h2, nb.lists.of(i), nb.x, self.volume);
        if let Some((b, bl)) = nb.boundary {
            moments.add(s, nb, xi, h2, bl.of(i), &b.x, &b.volume);
        }
        // The self term: volume V_i at zero offset.
        let f = moments.first;
        let first = Vec3::new(f[0].total(), f[1].total(), f[2].total());
        let first = first / (self.volume[i] + moments.volume.total());
        first.length() > self.threshold * h
    }
}

/// `sum_j V_j` and `sum_j V_j (x_j - x_i)` over the neighbours within `h`, on lanes
/// (`sph_core::simd`).
struct Moments<V> {
    volume: V,
    first: [V; 3],
}

impl<V: Lanes4> Moments<V> {
    #[inline(always)]
    fn new<S: Simd<V = V>>(s: S) -> Self {
        let zero = s.splat(0.0);
        Self {
            volume: zero,
            first: [zero; 3],
        }
    }

    /// Adds the neighbours `ids` (into `x` and `vol`) of the particle at `xi` within
    /// `sqrt(h2)`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn add<S: Simd<V = V>>(
        &mut self,
        s: S,
        nb: &Neighborhood<'_>,
        xi: Vec3,
        h2: Real,
        ids: Pairs<'_>,
        x: &[Vec3],
        vol: &[Real],
    ) {
        sph_core::for_each_chunk!(ids.chunks::<LANES>(), |chunk| {
            let mut v = [0.0; LANES];
            sph_core::for_each_lane!(chunk, |l, j| {
                v[l] = vol[j];
            });
            // `x_j - x_i` as `0 - (x_i - x_j)`: the same value (the minimum image is odd; a
            // zero may change sign, which leaves the sums' bits as they are).
            let zero = s.splat(0.0);
            let [dx, dy, dz] = separations_in(s, nb.domain, xi, x, &chunk).map(|d| zero - d);
            let w = V::lt_select(
                dx * dx + dy * dy + dz * dz,
                s.splat(h2),
                s.load(v),
                s.splat(0.0),
            );
            self.volume = self.volume + w;
            self.first = [
                self.first[0] + dx * w,
                self.first[1] + dy * w,
                self.first[2] + dz * w,
            ];
        });
    }
}

fn implicit(nb: &Neighborhood<'_>, out: &mut [bool]) {
    let dirs = directions();
    out.par_iter_mut().enumerate().for_each(|(i, s)| {
        let (xi, h) = (nb.x[i], nb.h(i));
        let covered = |y: Vec3| {
            nb.lists.of(i).iter().any(|j| {
                let hj = nb.h(j as usize);
                nb.domain.separation(y, nb.x[j as usize]).length_squared() < hj * hj
            }) || nb.boundary.is_some_and(|(b, bl)| {
                bl.of(i)
                    .iter()
                    .any(|k| nb.domain.separation(y, b.x[k as usize]).length_squared() < h * h)
            })
        };
        // Eq 12: phi(x_i + h d) >= 0 for some d means i's ball reaches the surface.
        *s = dirs.iter().any(|&d| !covered(xi + d * h));
    });
}
