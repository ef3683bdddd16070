//! Neighbour data gathered [`LANES`] pairs at a time, for the pair loops on the explicit lanes
//! of [`crate::simd::Lanes4`].
//!
//! A pair loop written one neighbour at a time is a chain of dependent additions into one
//! accumulator, with a square root and divisions on the critical path: the CPU waits on
//! latencies. The pair loops (forces, density, the wavelet energy, the material indicator,
//! the surface offset) instead gather [`LANES`] neighbours into small arrays ([`put3`]) and
//! load them into lanes, or take positions and velocities straight into lanes ([`differences`],
//! [`separations`]), evaluate the pair terms there and add each lane into its own partial sum;
//! the partial sums are added at the end in a fixed order, `(l0 + l1) + (l2 + l3)`
//! ([`crate::simd::Lanes4::total`]). The order of every addition depends only on the
//! neighbour list, so results stay bitwise identical for any thread count. A padding lane of
//! the last chunk has zero separation and zero mass (or volume): every pair term weighs it by
//! exactly 0.

use crate::domain::Domain;
use crate::grid::Chunk;
use crate::math::{Real, Vec3};
use crate::simd::{Lanes4, Simd};

/// Pairs evaluated together.
pub const LANES: usize = 4;

/// One value per lane.
pub type Lanes = [Real; LANES];

/// A 3-vector spread over lanes: component `k` of lane `l` is `v[k][l]`.
pub type Lanes3 = [Lanes; 3];

/// Stores `v` in lane `l` of `out`.
#[inline(always)]
pub fn put3(out: &mut Lanes3, l: usize, v: Vec3) {
    out[0][l] = v.x;
    out[1][l] = v.y;
    out[2][l] = v.z;
}

/// `o - p[j]` over the lanes of `chunk`, one vector per component (a padding lane 0): a whole
/// chunk takes the lane loads of [`Simd::differences`], a list's last chunk goes lane by lane.
/// The same subtractions either way, so the same bits.
#[inline(always)]
pub fn differences<S: Simd>(s: S, o: Vec3, p: &[Vec3], chunk: &Chunk<LANES>) -> [S::V; 3] {
    if chunk.is_full() {
        return s.differences(o, p, chunk.slots());
    }
    lane_by_lane(s, chunk, |j| o - p[j])
}

/// The pair separations `x_i - x_j` over the lanes of `chunk` (a padding lane 0): the minimum
/// image on a periodic domain (lane by lane), else [`differences`].
#[inline(always)]
pub fn separations<S: Simd, const PERIODIC: bool>(
    s: S,
    domain: &Domain,
    xi: Vec3,
    x: &[Vec3],
    chunk: &Chunk<LANES>,
) -> [S::V; 3] {
    if !PERIODIC {
        return differences(s, xi, x, chunk);
    }
    lane_by_lane(s, chunk, |j| domain.separation(xi, x[j]))
}

/// [`separations`] for a pair loop not specialised on periodicity: the test is made per chunk
/// (a branch the CPU predicts), the lanes are the same.
#[inline(always)]
pub fn separations_in<S: Simd>(
    s: S,
    domain: &Domain,
    xi: Vec3,
    x: &[Vec3],
    chunk: &Chunk<LANES>,
) -> [S::V; 3] {
    if domain.is_periodic() {
        separations::<S, true>(s, domain, xi, x, chunk)
    } else {
        separations::<S, false>(s, domain, xi, x, chunk)
    }
}

/// `v` on the neighbours' lanes of `chunk`, `fill` on its padding lanes.
#[inline(always)]
pub fn live_or<S: Simd>(s: S, chunk: &Chunk<LANES>, v: S::V, fill: Real) -> S::V {
    if chunk.is_full() {
        return v;
    }
    let lane = s.load(std::array::from_fn(|l| l as Real));
    S::V::lt_select(lane, s.splat(chunk.len() as Real), v, s.splat(fill))
}

/// `f(j)` for the neighbours `j` of `chunk`, one vector per component (a padding lane 0).
#[inline(always)]
fn lane_by_lane<S: Simd>(s: S, chunk: &Chunk<LANES>, f: impl Fn(usize) -> Vec3) -> [S::V; 3] {
    let mut d = [[0.0; LANES]; 3];
    crate::for_each_lane!(chunk, |l, j| {
        put3(&mut d, l, f(j));
    });
    [s.load(d[0]), s.load(d[1]), s.load(d[2])]
}
