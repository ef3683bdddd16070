//! Neighbour sums taken [`LANES`] pairs at a time.
//!
//! A pair loop written one neighbour at a time is a chain of dependent additions into one
//! accumulator, with a square root and divisions on the critical path: the CPU waits on
//! latencies. The lane loops instead gather [`LANES`] neighbours into small arrays and add
//! each lane's pair term into its own partial sum ([`LaneSum`], [`LaneSum3`]); the partial
//! sums are added at the end in a fixed order. The order of every addition depends only on
//! the neighbour list, so results stay bitwise identical for any thread count. A padding lane
//! of the last chunk has zero separation and zero mass (or volume): every pair term weighs it
//! by exactly 0.
//!
//! LLVM leaves the array form mostly scalar (its superword vectoriser starts from stores;
//! these sums live in registers), so the hot loops (forces, density, wavelet energy,
//! material indicator) evaluate their terms on the explicit lanes of [`crate::simd::Lanes4`]
//! instead, with the same operations and the same `(l0 + l1) + (l2 + l3)` total; the arrays
//! here hold the gathered neighbour data, and [`LaneSum`] / [`LaneSum3`] remain for the
//! loops not moved (the surface offset).

// Lane loops index several arrays by the lane number (`crate::lanes`).
#![allow(clippy::needless_range_loop)]

use crate::math::{Real, Vec3};

/// Pairs evaluated together.
pub const LANES: usize = 4;

/// One value per lane.
pub type Lanes = [Real; LANES];

/// Per-lane partial sums of a scalar.
#[derive(Clone, Copy, Debug, Default)]
pub struct LaneSum(Lanes);

impl LaneSum {
    /// Adds `v[l]` into lane `l`.
    #[inline(always)]
    pub fn add(&mut self, v: &Lanes) {
        for l in 0..LANES {
            self.0[l] += v[l];
        }
    }

    /// The sum, `(s0 + s1) + (s2 + s3)`.
    #[inline(always)]
    pub fn total(&self) -> Real {
        (self.0[0] + self.0[1]) + (self.0[2] + self.0[3])
    }
}

/// Per-lane partial sums of a vector.
#[derive(Clone, Copy, Debug, Default)]
pub struct LaneSum3([LaneSum; 3]);

impl LaneSum3 {
    /// Adds `d[k][l] * s[l]` into lane `l` of component `k`.
    #[inline(always)]
    pub fn add_scaled(&mut self, d: &[Lanes; 3], s: &Lanes) {
        for k in 0..3 {
            let mut t = [0.0; LANES];
            for l in 0..LANES {
                t[l] = d[k][l] * s[l];
            }
            self.0[k].add(&t);
        }
    }

    /// The sum, component by component as [`LaneSum::total`].
    #[inline(always)]
    pub fn total(&self) -> Vec3 {
        Vec3::new(self.0[0].total(), self.0[1].total(), self.0[2].total())
    }
}

/// `v` for a true lane, else 0 (a select: NaN or infinity in an unused lane stays out).
#[inline(always)]
pub fn keep(active: bool, v: Real) -> Real {
    if active { v } else { 0.0 }
}

/// A 3-vector spread over lanes: component `k` of lane `l` is `v[k][l]`.
pub type Lanes3 = [Lanes; 3];

/// Stores `v` in lane `l` of `out`.
#[inline(always)]
pub fn put3(out: &mut Lanes3, l: usize, v: Vec3) {
    out[0][l] = v.x;
    out[1][l] = v.y;
    out[2][l] = v.z;
}

/// `|d|^2` of lane `l`, in `Vec3::length_squared`'s order `(x x + y y) + z z`.
#[inline(always)]
pub fn norm2(d: &Lanes3, l: usize) -> Real {
    d[0][l] * d[0][l] + d[1][l] * d[1][l] + d[2][l] * d[2][l]
}

/// `a . b` of lane `l`.
#[inline(always)]
pub fn dot(a: &Lanes3, b: &Lanes3, l: usize) -> Real {
    a[0][l] * b[0][l] + a[1][l] * b[1][l] + a[2][l] * b[2][l]
}
