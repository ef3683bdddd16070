//! Viscosity pair terms, as coefficients of a pair vector, on four lanes (the force pass sums
//! them on the lanes of [`crate::simd`]).

use crate::math::Real;
use crate::simd::{Lanes4, Simd};

/// The coefficient of `v_j - v_i` in one term of eq 15, `V lapW_ij`, with `V` the neighbour
/// volume `m_j/rho_j` (momentum-conserving form) or the pair mean `(V_i+V_j)/2` (as printed),
/// times the pair viscosity factor of a multi-fluid scene (1 otherwise). The sum, times `mu`,
/// is a force density; divided by `rho_i` it is the acceleration (eq 3).
#[inline(always)]
pub(super) fn laplacian_coefficient<V: Lanes4>(volume: V, lap: V) -> V {
    volume * lap
}

/// Artificial viscosity of Monaghan 1992 (Annu. Rev. Astron. Astrophys. 30, eq 4.1) with only
/// the linear term, as the coefficient of `gradW_ij`: `-m_j Pi_ij`, `Pi_ij = -alpha c0 mu_ij /
/// rho_ij`, `mu_ij = h v_ij.x_ij / (r^2 + 0.01 h^2)` for approaching pairs (`v_ij.x_ij < 0`),
/// else 0; takes `vx = v_ij . x_ij` and `r2 = r^2`.
///
/// Returned as a fraction `(numerator, denominator)` with `denominator = (r^2 + 0.01 h^2)
/// rho_ij > 0`, so that the force pass adds it to the pressure coefficient and divides once
/// per pair, together with the `1/r` of `gradW_ij` (divisions, not arithmetic, bound the
/// pair loop).
#[inline(always)]
pub(super) fn monaghan_fraction<S: Simd>(
    s: S,
    alpha_c0: Real,
    h: S::V,
    m_j: S::V,
    rho_ij: S::V,
    vx: S::V,
    r2: S::V,
) -> (S::V, S::V) {
    let num = s.splat(alpha_c0) * h * m_j * vx;
    let zero = s.splat(0.0);
    // A select, not a branch.
    (
        S::V::lt_select(vx, zero, num, zero),
        (r2 + s.splat(0.01) * h * h) * rho_ij,
    )
}
