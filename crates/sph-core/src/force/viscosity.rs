//! Viscosity pair terms.

use crate::math::{Real, Vec3};

/// One term of eq 15: `V (v_j - v_i) lapW_ij`, with `V` the neighbour volume `m_j/rho_j`
/// (momentum-conserving form) or the pair mean `(V_i+V_j)/2` (as printed). The sum, times
/// `mu`, is a force density; divided by `rho_i` it is the acceleration (eq 3).
#[inline(always)]
pub(super) fn laplacian_pair(volume: Real, v_ji: Vec3, lap: Real) -> Vec3 {
    v_ji * (volume * lap)
}

/// Artificial viscosity of Monaghan 1992 (Annu. Rev. Astron. Astrophys. 30, eq 4.1) with only
/// the linear term: `-m_j Pi_ij gradW_ij`, `Pi_ij = -alpha c0 mu_ij / rho_ij`,
/// `mu_ij = h v_ij.x_ij / (r^2 + 0.01 h^2)` for approaching pairs, else 0.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn monaghan_pair(
    alpha: Real,
    c0: Real,
    h: Real,
    m_j: Real,
    rho_ij: Real,
    v_ij: Vec3,
    x_ij: Vec3,
    r: Real,
    grad: Vec3,
) -> Vec3 {
    let vx = v_ij.dot(x_ij);
    if vx >= 0.0 {
        return Vec3::ZERO;
    }
    let mu_ij = h * vx / (r * r + 0.01 * h * h);
    let pi_ij = -alpha * c0 * mu_ij / rho_ij;
    grad * (-m_j * pi_ij)
}
