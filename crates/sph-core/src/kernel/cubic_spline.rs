//! Cubic B-spline kernel (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30), written for the
//! support radius `h` as in SPlisHSPlasH's `CubicKernel`.

use super::{Kernel, brookshaw_lap, brookshaw_lap_lanes};
use crate::math::{PI, Real};
use crate::simd::{Lanes4, Simd};

/// `W = k (6q^3 - 6q^2 + 1)` for `q <= 1/2`, `2k (1-q)^3` for `q <= 1`, `k = 8/(pi h^3)`.
#[derive(Clone, Copy, Debug)]
pub struct CubicSpline {
    h: Real,
    inv_h: Real,
    k: Real,
}

impl Kernel for CubicSpline {
    fn new(h: Real) -> Self {
        Self {
            h,
            inv_h: 1.0 / h,
            k: 8.0 / (PI * h * h * h),
        }
    }

    fn support(&self) -> Real {
        self.h
    }

    // The B-spline as a sum of truncated powers, `W = k (2 a^3 - 8 b^3)` with
    // `a = max(1 - q, 0)`, `b = max(1/2 - q, 0)` (for `q <= 1/2` it expands to the inner
    // piece `k (6q^3 - 6q^2 + 1)`): no branch and no select, only `max`, so a pair loop
    // neither mispredicts on the two pieces (the inner one holds about a fifth of the
    // neighbours, in no pattern) nor needs a mask to vectorise.
    #[inline]
    fn w(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        let a = (1.0 - q).max(0.0);
        let b = (0.5 - q).max(0.0);
        self.k * (2.0 * a * a * a - 8.0 * b * b * b)
    }

    /// `dW/dr = (k/h) (-6 a^2 + 24 b^2)`, the derivative of [`CubicSpline::w`]'s form.
    #[inline]
    fn dw_dr(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        let a = (1.0 - q).max(0.0);
        let b = (0.5 - q).max(0.0);
        self.k * self.inv_h * (24.0 * b * b - 6.0 * a * a)
    }

    #[inline]
    fn lap(&self, r: Real) -> Real {
        brookshaw_lap(self.dw_dr(r), r, self.h)
    }

    // The lane forms: the same operations in the same order.
    #[inline(always)]
    fn w_lanes<S: Simd>(&self, s: S, r: S::V) -> S::V {
        let q = r * s.splat(self.inv_h);
        let a = (s.splat(1.0) - q).max(s.splat(0.0));
        let b = (s.splat(0.5) - q).max(s.splat(0.0));
        s.splat(self.k) * (s.splat(2.0) * a * a * a - s.splat(8.0) * b * b * b)
    }

    #[inline(always)]
    fn dw_dr_lanes<S: Simd>(&self, s: S, r: S::V) -> S::V {
        let q = r * s.splat(self.inv_h);
        let a = (s.splat(1.0) - q).max(s.splat(0.0));
        let b = (s.splat(0.5) - q).max(s.splat(0.0));
        s.splat(self.k * self.inv_h) * (s.splat(24.0) * b * b - s.splat(6.0) * a * a)
    }

    #[inline(always)]
    fn lap_lanes<S: Simd>(&self, s: S, r: S::V) -> S::V {
        brookshaw_lap_lanes(s, self.dw_dr_lanes(s, r), r, self.h)
    }
}
