//! The pair term of the symmetric pressure acceleration, eq 14.

use crate::simd::Lanes4;

/// `-m (p_i/rho_i^2 + p_j/rho_j^2)`, the coefficient of `gradW_ij` in eq 14, with `m` the
/// neighbour mass (momentum-conserving form) or the pair mean `(m_i + m_j)/2` (eq 14 as
/// printed). Times `gradW_ij` it is an acceleration.
#[inline(always)]
pub(super) fn coefficient<V: Lanes4>(m: V, pi_over_rho2: V, pj_over_rho2: V) -> V {
    -m * (pi_over_rho2 + pj_over_rho2)
}
