//! The kernel trio of Müller, Charypar & Gross 2003 ([MCG03] eqs 20–22), which the paper uses.

use super::Kernel;
use crate::math::{PI, Real};

/// poly6 for `W`, spiky for `dW/dr`, the viscosity kernel's Laplacian for [`Kernel::lap`].
#[derive(Clone, Copy, Debug)]
pub struct Mueller2003 {
    h: Real,
    h2: Real,
    poly6: Real,
    spiky: Real,
    visc: Real,
}

impl Kernel for Mueller2003 {
    fn new(h: Real) -> Self {
        Self {
            h,
            h2: h * h,
            poly6: 315.0 / (64.0 * PI * h.powi(9)),
            spiky: -45.0 / (PI * h.powi(6)),
            visc: 45.0 / (PI * h.powi(6)),
        }
    }

    fn support(&self) -> Real {
        self.h
    }

    /// poly6: `315/(64 pi h^9) (h^2 - r^2)^3`.
    #[inline]
    fn w(&self, r: Real) -> Real {
        let d = self.h2 - r * r;
        if d <= 0.0 {
            0.0
        } else {
            self.poly6 * d * d * d
        }
    }

    /// spiky: `-45/(pi h^6) (h - r)^2`.
    #[inline]
    fn dw_dr(&self, r: Real) -> Real {
        let d = self.h - r;
        if d <= 0.0 { 0.0 } else { self.spiky * d * d }
    }

    /// viscosity kernel: `45/(pi h^6) (h - r)`.
    #[inline]
    fn lap(&self, r: Real) -> Real {
        let d = self.h - r;
        if d <= 0.0 { 0.0 } else { self.visc * d }
    }
}
