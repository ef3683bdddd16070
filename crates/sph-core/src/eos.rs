//! Equation of state.

use crate::math::Real;
use crate::params::{FluidParams, NegativePressure};

/// Tait's equation (eq 13; the paper prints "rho =" where it means p):
/// `p = B ((rho/rho0)^7 - 1)`, `B = rho0 c0^2 / 7`, negative values clamped or kept, plus the
/// background pressure `p_b` of [`FluidParams::background_pressure`] (0 by default).
#[derive(Clone, Copy, Debug)]
pub struct Tait {
    inv_rho0: Real,
    stiffness: Real,
    clamp: bool,
    background: Real,
}

impl Tait {
    /// The equation for a fluid.
    pub fn new(f: &FluidParams) -> Self {
        Self {
            inv_rho0: 1.0 / f.rest_density,
            stiffness: f.stiffness(),
            clamp: f.negative_pressure == NegativePressure::Clamp,
            background: f.background_pressure,
        }
    }

    /// Pressure at density `rho`.
    #[inline]
    pub fn pressure(&self, rho: Real) -> Real {
        let q = rho * self.inv_rho0;
        let q2 = q * q;
        let p = self.stiffness * (q2 * q2 * q2 * q - 1.0);
        let p = if self.clamp { p.max(0.0) } else { p };
        // Without a background pressure eq 13 exactly (no `+ 0.0`, which would turn -0 into 0).
        if self.background == 0.0 {
            p
        } else {
            p + self.background
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tait_values() {
        let mut f = FluidParams::water();
        let t = Tait::new(&f);
        assert_eq!(t.pressure(1000.0), 0.0);
        assert_eq!(t.pressure(990.0), 0.0, "clamped");
        let b = f.stiffness();
        assert!((t.pressure(1010.0) - b * (1.01f64.powi(7) - 1.0)).abs() < 1e-9 * b);
        f.negative_pressure = NegativePressure::Keep;
        assert!(Tait::new(&f).pressure(990.0) < 0.0);
        f.background_pressure = 50.0;
        assert_eq!(Tait::new(&f).pressure(1000.0), 50.0, "p_b added at rho0");
        f.negative_pressure = NegativePressure::Clamp;
        assert_eq!(
            Tait::new(&f).pressure(990.0),
            50.0,
            "clamped, then p_b added"
        );
    }
}
