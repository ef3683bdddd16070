//! The pair term of the symmetric pressure acceleration, eq 14.

use crate::math::{Real, Vec3};

/// `-m (p_i/rho_i^2 + p_j/rho_j^2) gradW_ij`, with `m` the neighbour mass (momentum-conserving
/// form) or the pair mean `(m_i + m_j)/2` (eq 14 as printed). Already an acceleration.
#[inline(always)]
pub(super) fn pair(m: Real, pi_over_rho2: Real, pj_over_rho2: Real, grad: Vec3) -> Vec3 {
    grad * (-m * (pi_over_rho2 + pj_over_rho2))
}
