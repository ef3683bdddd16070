//! Cubic B-spline kernel (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30), written for the
//! support radius `h` as in SPlisHSPlasH's `CubicKernel`.

use super::{Kernel, brookshaw_lap};
use crate::math::{PI, Real};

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

    // Both pieces are evaluated and one is selected (no branch), so that pair loops taken
    // several pairs at a time (`crate::lanes`) vectorise; the selected value is the same.
    #[inline]
    fn w(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        let d = 1.0 - q;
        let inner = self.k * (6.0 * q * q * (q - 1.0) + 1.0);
        let outer = 2.0 * self.k * d * d * d;
        let w = if q <= 0.5 { inner } else { outer };
        if q < 1.0 { w } else { 0.0 }
    }

    #[inline]
    fn dw_dr(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        let kh = self.k * self.inv_h;
        let d = 1.0 - q;
        let inner = kh * q * (18.0 * q - 12.0);
        let outer = -6.0 * kh * d * d;
        let dw = if q <= 0.5 { inner } else { outer };
        if q < 1.0 { dw } else { 0.0 }
    }

    #[inline]
    fn lap(&self, r: Real) -> Real {
        brookshaw_lap(self.dw_dr(r), r, self.h)
    }
}
