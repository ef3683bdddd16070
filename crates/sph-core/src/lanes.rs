//! Neighbour data gathered [`LANES`] pairs at a time, for the pair loops on the explicit lanes
//! of [`crate::simd::Lanes4`].
//!
//! A pair loop written one neighbour at a time is a chain of dependent additions into one
//! accumulator, with a square root and divisions on the critical path: the CPU waits on
//! latencies. The pair loops (forces, density, the wavelet energy, the material indicator,
//! the surface offset) instead gather [`LANES`] neighbours into small arrays ([`put3`]), load
//! them into lanes, evaluate the pair terms there and add each lane into its own partial sum;
//! the partial sums are added at the end in a fixed order, `(l0 + l1) + (l2 + l3)`
//! ([`crate::simd::Lanes4::total`]). The order of every addition depends only on the
//! neighbour list, so results stay bitwise identical for any thread count. A padding lane of
//! the last chunk has zero separation and zero mass (or volume): every pair term weighs it by
//! exactly 0.

use crate::math::{Real, Vec3};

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
