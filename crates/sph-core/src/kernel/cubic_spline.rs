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

    #[inline]
    fn w(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        if q <= 0.5 {
            self.k * (6.0 * q * q * (q - 1.0) + 1.0)
        } else if q < 1.0 {
            let d = 1.0 - q;
            2.0 * self.k * d * d * d
        } else {
            0.0
        }
    }

    #[inline]
    fn dw_dr(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        let kh = self.k * self.inv_h;
        if q <= 0.5 {
            kh * q * (18.0 * q - 12.0)
        } else if q < 1.0 {
            let d = 1.0 - q;
            -6.0 * kh * d * d
        } else {
            0.0
        }
    }

    #[inline]
    fn lap(&self, r: Real) -> Real {
        brookshaw_lap(self.dw_dr(r), r, self.h)
    }
}
