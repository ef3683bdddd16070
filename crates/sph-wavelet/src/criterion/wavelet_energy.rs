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

use super::{Neighborhood, for_each_in_scale};
use rayon::prelude::*;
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

/// The Mexican-hat mother wavelet `psi(q) = (1 - q^2) exp(-q^2 / 2)`, from `q^2`.
#[inline]
pub fn mexican_hat(q2: Real) -> Real {
    (1.0 - q2) * (-0.5 * q2).exp()
}

/// Writes `e^_i` (eq 11) of every particle into `out`.
pub fn wavelet_energy(
    nb: &Neighborhood<'_>,
    v: &[Vec3],
    mass: &[Real],
    form: WaveletForm,
    out: &mut [Real],
) {
    let m_large = nb.layers.mass[0];
    out.par_iter_mut().enumerate().for_each(|(i, e)| {
        let s = nb.h(i);
        let inv_s2 = 1.0 / (s * s);
        let vi = v[i];
        // The self term: psi(0) = 1.
        let (mut psi_sum, mut acc) = match form {
            WaveletForm::Paper => (1.0, vi),
            WaveletForm::Relative => (1.0, Vec3::ZERO),
        };
        for_each_in_scale(nb, i, inv_s2, |j, psi| {
            psi_sum += psi;
            acc += psi
                * match form {
                    WaveletForm::Paper => v[j],
                    WaveletForm::Relative => v[j] - vi,
                };
        });
        // Eq 9; psi_sum >= 1 by construction (module docs).
        let u_hat = acc / (s.sqrt() * psi_sum);
        let m = match form {
            WaveletForm::Paper => mass[i],
            WaveletForm::Relative => m_large,
        };
        *e = 0.5 * m * u_hat.length_squared();
    });
}
