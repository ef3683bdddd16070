//! The pair term of the symmetric pressure acceleration, eq 14.

use crate::math::Real;

/// `-m (p_i/rho_i^2 + p_j/rho_j^2)`, the coefficient of `gradW_ij` in eq 14, with `m` the
/// neighbour mass (momentum-conserving form) or the pair mean `(m_i + m_j)/2` (eq 14 as
/// printed). Times `gradW_ij` it is an acceleration.
#[inline(always)]
pub(super) fn coefficient(m: Real, pi_over_rho2: Real, pj_over_rho2: Real) -> Real {
    -m * (pi_over_rho2 + pj_over_rho2)
}
