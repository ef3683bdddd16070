//! The material-interface criterion (issue #8): the wavelet transform of a material indicator.
//!
//! The paper claims its criterion "identifies fine-detailed interfaces between different
//! materials anywhere within the fluid", but the wavelet transform of the velocity (eqs 9-11)
//! sees only shear: two fluids at rest, or moving together, have no velocity detail at their
//! interface. Abrupt material change is a detail of the *material* field, so we transform
//! that: eq 9 in its relative form with the velocity replaced by the indicator
//! `c_ij = 1` when `j` is of another material than `i`, else 0, and without the `1/sqrt(s)`
//! (so the result is dimensionless):
//!
//! ```text
//! chi_i = sum_j c_ij psi(|x_ij| / s) / psi_sum,   psi_sum = 1 + sum_j psi(|x_ij| / s)
//! ```
//!
//! `chi_i` is 0 in the bulk of a fluid, and at a flat interface between two lattices about
//! 0.1-0.3 in the first rows; it falls to 0 at the distance `s` from the interface. Unlike a
//! density ratio it needs no density and sees interfaces between fluids of equal density too.
//!
//! **Scale.** The scale is the Small support `s = h_S` for every particle, whatever its layer:
//! the neighbour lists hold every pair within `h_S` (for Small-Small pairs no more), so both
//! layers measure the same band and a split particle's children see what their parent saw (a
//! Large-only scale `h_L` would let children between `h_S` and `h_L` from the interface merge
//! back at once). Refined band: within `h_S = h_L / cbrt(n)` of the interface on both sides.

use super::{Neighborhood, psi_lanes};
use sph_core::lanes::LANES;
use sph_core::simd::{Lanes4, ParticleMap, Simd, par_map};
use sph_core::{Layer, Real};

/// Column of the material-interface indicator `chi` (dimensionless, in [0, 1)).
pub const INTERFACE_COLUMN: &str = "material_interface";

/// Writes `chi_i` of every particle into `out`.
pub fn material_interface(nb: &Neighborhood<'_>, material: &[u16], out: &mut [Real]) {
    let s = nb.layers.support[Layer::Small.index()];
    let map = InterfaceMap {
        nb,
        material,
        inv_s2: 1.0 / (s * s),
    };
    par_map(&map, out);
}

/// `chi_i` for one particle.
struct InterfaceMap<'a> {
    nb: &'a Neighborhood<'a>,
    material: &'a [u16],
    inv_s2: Real,
}

impl ParticleMap for InterfaceMap<'_> {
    type Out = Real;

    #[inline(always)]
    fn at<S: Simd>(&self, s: S, i: usize) -> Real {
        let (nb, material) = (self.nb, self.material);
        let (xi, mi) = (nb.x[i], material[i]);
        let zero = s.splat(0.0);
        let (mut psi_sum, mut other) = (zero, zero);
        sph_core::for_each_chunk!(nb.lists.of(i).chunks::<LANES>(), |chunk| {
            let psi = psi_lanes(s, nb, xi, &chunk, self.inv_s2);
            let mut c = [0.0; LANES];
            sph_core::for_each_lane!(chunk, |l, j| {
                c[l] = if material[j] != mi { 1.0 } else { 0.0 };
            });
            psi_sum = psi_sum + psi;
            other = other + S::V::lt_select(s.splat(0.5), s.load(c), psi, zero);
        });
        // The self term: psi(0) = 1, and the indicator of `i` against itself is 0. psi > 0
        // inside the scale, so psi_sum >= 1 and 0 <= chi < 1.
        other.total() / (1.0 + psi_sum.total())
    }
}
