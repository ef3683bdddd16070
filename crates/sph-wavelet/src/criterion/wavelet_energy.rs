//! Wavelet-transformed velocity and energy (paper §4.1, eqs 9-11, after Makoto et al. 2011).
//!
//! ```text
//! u^_i = 1 / (sqrt(s) psi_sum) * sum_j u_j psi(|x_i - x_j| / s),   psi_sum = sum_j psi   (9, 10)
//! e^_i = 1/2 m_i |u^_i|^2                                                               (11)
//! ```
//!
//! **Mother wavelet.** The Mexican hat in the form of the paper's Figure 2,
//! `psi(q) = (1 - q^2) exp(-q^2 / 2)` (the 3-D Laplacian-of-Gaussian form `(3 - q^2) ...` only
//! moves the zero crossing to `q = sqrt 3`).
//!
//! **Scale and the psi_sum guard (SPEC §2).** The scale is the support radius of particle
//! `i`'s layer, `s = h_i`, and the sum runs over the neighbours with `|x_ij| < s` plus `i`
//! itself. Inside that ball `q < 1`, so every `psi > 0` and `psi_sum >= psi(0) = 1`: `e^` is
//! finite for every configuration, an isolated particle included. (A Small particle's list
//! also holds Large neighbours out to `h_L > h_S`; they lie outside its scale and are skipped,
//! which is exactly the case where `psi < 0` could have cancelled `psi_sum`.)
//!
//! **Two forms.**
//! - [`WaveletForm::Paper`]: eqs 9-11 as printed. The normalised sum reproduces a uniform
//!   velocity, so a block translating at `U` gets `e^ = m U^2 / (2 s)`: a Galilean frame change
//!   alone decides the refinement.
//! - [`WaveletForm::Relative`] (default): `u_j - u_i` in eq 9, so `e^` measures only the part
//!   of the velocity that varies at scale `s` (zero for uniform translation, exactly), and the
//!   mass in eq 11 is the Large layer's `m_L` for every particle, so a region keeps its energy
//!   when it is refined (with `m_i`, splitting would divide the energy by `n` and the children
//!   would qualify for merging at once).
//!
//! Units: `u^` is in m^(1/2)/s because of the `1/sqrt(s)` of eq 9, so `e^` is in J/m; use the
//! percentile thresholds of [`crate::refine::EnergyThreshold`] to avoid picking absolute values.

use super::{Neighborhood, psi_lanes};
use sph_core::lanes::{LANES, differences};
use sph_core::simd::{Lanes4, ParticleMap, Portable, Simd, par_map};
use sph_core::{Real, Vec3};

/// Which form of eqs 9-11 to evaluate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum WaveletForm {
    /// Galilean invariant: relative velocities `u_j - u_i` and the Large mass `m_L` in eq 11.
    #[default]
    Relative,
    /// Eqs 9-11 exactly as printed (`criterion = "paper"`).
    Paper,
}

impl WaveletForm {
    /// The scene-file name.
    pub fn name(self) -> &'static str {
        match self {
            WaveletForm::Relative => "relative",
            WaveletForm::Paper => "paper",
        }
    }

    /// Parses a scene-file name.
    pub fn from_name(s: &str) -> Option<Self> {
        [WaveletForm::Relative, WaveletForm::Paper]
            .into_iter()
            .find(|f| f.name() == s)
    }
}

/// The Mexican-hat mother wavelet `psi(q) = (1 - q^2) exp(-q^2 / 2)`, from `q^2` in `[0, 1]`
/// (the scale ball, the only place eq 10 is evaluated).
///
/// `exp(-x)` for `x = q^2 / 2` in `[0, 1/2]` is its Taylor polynomial of degree 15: the first
/// omitted term, `0.5^16 / 16! = 7e-19`, bounds the truncation (an alternating series), far
/// below the `f64` round-off of the value (>= 0.6), so this is `exp` to a few ulp (test
/// `mexican_hat_matches_std_exp`). Unlike the libm call it is straight-line arithmetic that
/// vectorises over lanes, and it is evaluated in Estrin's scheme (pairs, then pairs of pairs
/// in `x^2`, `x^4`, `x^8`), whose dependency chain is 4 multiply-adds deep where Horner's is 15:
/// measured at 120k particles on one thread, the pass took 32.7 ms with Horner's scheme.
///
/// This is the scalar entry; the pair loops call [`mexican_hat_lanes`], the same arithmetic on
/// four lanes.
pub fn mexican_hat(q2: Real) -> Real {
    mexican_hat_lanes(Portable, Portable.splat(q2)).to_array()[0]
}

/// [`mexican_hat`] of four `q^2` (`sph_core::simd`), the same operations lane by lane.
#[inline(always)]
pub fn mexican_hat_lanes<S: Simd>(s: S, q2: S::V) -> S::V {
    // Plain loops, no closures: a closure's body may stay out of line, compiled for the
    // baseline instead of inside the vectorised function.
    let c = &TAYLOR_EXP_NEG;
    let x = s.splat(0.5) * q2;
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let mut a = [x; 8];
    for k in 0..8 {
        a[k] = s.splat(c[2 * k]) + s.splat(c[2 * k + 1]) * x;
    }
    let mut b = [x; 4];
    for k in 0..4 {
        b[k] = a[2 * k] + a[2 * k + 1] * x2;
    }
    let d0 = b[0] + b[1] * x4;
    let d1 = b[2] + b[3] * x4;
    (s.splat(1.0) - q2) * (d0 + d1 * x8)
}

/// `(-1)^k / k!` for `k = 0..16`: the Taylor coefficients of `exp(-x)`.
const TAYLOR_EXP_NEG: [Real; 16] = {
    let mut c = [1.0; 16];
    let mut k = 1;
    while k < 16 {
        c[k] = -c[k - 1] / k as Real;
        k += 1;
    }
    c
};

/// Writes `e^_i` (eq 11) of every particle into `out`.
pub fn wavelet_energy(
    nb: &Neighborhood<'_>,
    v: &[Vec3],
    mass: &[Real],
    form: WaveletForm,
    out: &mut [Real],
) {
    let map = EnergyMap {
        nb,
        v,
        mass,
        relative: form == WaveletForm::Relative,
        m_large: nb.layers.mass[0],
    };
    par_map(&map, out);
}

/// Eqs 9-11 for one particle.
struct EnergyMap<'a> {
    nb: &'a Neighborhood<'a>,
    v: &'a [Vec3],
    mass: &'a [Real],
    relative: bool,
    m_large: Real,
}

impl ParticleMap for EnergyMap<'_> {
    type Out = Real;

    #[inline(always)]
    fn at<S: Simd>(&self, s: S, i: usize) -> Real {
        let (nb, v) = (self.nb, self.v);
        let scale = nb.h(i);
        let inv_s2 = 1.0 / (scale * scale);
        let (xi, vi) = (nb.x[i], v[i]);
        // Relative form: u_j - u_i; paper form: u_j (minus zero, the same bits).
        let origin = if self.relative { vi } else { Vec3::ZERO };
        let zero = s.splat(0.0);
        let (mut psi_sum, mut acc) = (zero, [zero; 3]);
        sph_core::for_each_chunk!(nb.lists.of(i).chunks::<LANES>(), |chunk| {
            let psi = psi_lanes(s, nb, xi, &chunk, inv_s2);
            // `u_j - origin` as `0 - (origin - u_j)`, the same value (a zero may change
            // sign, which leaves the sums' bits as they are: they never hold -0).
            let u = differences(s, origin, v, &chunk).map(|d| zero - d);
            psi_sum = psi_sum + psi;
            for k in 0..3 {
                acc[k] = acc[k] + u[k] * psi;
            }
        });
        let acc = Vec3::new(acc[0].total(), acc[1].total(), acc[2].total());
        // The self term: psi(0) = 1 times u_i - origin.
        let u_hat = (vi - origin + acc) / (scale.sqrt() * (1.0 + psi_sum.total()));
        // Eq 9 above (psi_sum >= 1 by construction, module docs); eq 11:
        let m = if self.relative {
            self.m_large
        } else {
            self.mass[i]
        };
        0.5 * m * u_hat.length_squared()
    }
}

#[cfg(test)]
mod tests {
    use super::mexican_hat;
    use sph_core::Real;

    /// The polynomial `exp` of [`mexican_hat`] against the standard library's over the scale.
    #[test]
    fn mexican_hat_matches_std_exp() {
        let mut worst: Real = 0.0;
        for k in 0..=10_000 {
            let q2 = k as Real / 10_000.0;
            let exact = (1.0 - q2) * (-0.5 * q2).exp();
            let err = (mexican_hat(q2) - exact).abs();
            worst = worst.max(err);
            assert!(
                err <= 4.0 * Real::EPSILON,
                "q2 = {q2}: {} vs {exact}",
                mexican_hat(q2)
            );
        }
        eprintln!("largest |psi - psi_std| over [0, 1]: {worst:.3e}");
    }
}
