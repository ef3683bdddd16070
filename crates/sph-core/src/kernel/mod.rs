//! Smoothing kernels.
//!
//! Convention: `h` is the **support radius** (the kernel is zero for `r >= h`), as in
//! MCG03 and the paper's Table 1 ("large kernel 0.04 m"). Each kernel precomputes its
//! normalisation constants for one `h` once ([`Kernel::new`]); a two-scale simulation holds
//! one instance per layer.
//!
//! Three functions per kernel:
//! - [`Kernel::w`], the kernel used for density (eq 4) and interpolation (eq 1);
//! - [`Kernel::dw_dr`], the radial derivative, whose gradient `dW/dr * x/r` drives pressure
//!   (eq 14);
//! - [`Kernel::lap`], the scalar "viscous Laplacian" of eq 15, non-negative inside the support.
//!
//! MCG03: Müller, Charypar, Gross 2003, "Particle-based fluid simulation for interactive
//! applications", SCA.

mod cubic_spline;
mod mueller2003;
mod wendland_c2;

pub use cubic_spline::CubicSpline;
pub use mueller2003::Mueller2003;
pub use wendland_c2::WendlandC2;

use crate::math::{Real, Vec3};
use crate::particles::Layer;
use crate::simd::{Lanes4, Simd};
use rayon::prelude::*;

/// A radial smoothing kernel with support radius `h`, constants precomputed.
pub trait Kernel: Copy + Send + Sync + 'static {
    /// Precomputes the constants for support radius `h > 0`.
    fn new(h: Real) -> Self;
    /// The support radius.
    fn support(&self) -> Real;
    /// `W(r)`, normalised so that its integral over space is 1.
    fn w(&self, r: Real) -> Real;
    /// `dW/dr` at distance `r` (non-positive).
    fn dw_dr(&self, r: Real) -> Real;
    /// The scalar Laplacian used by viscosity (eq 15), `>= 0` inside the support.
    fn lap(&self, r: Real) -> Real;
    /// `W(r)` at zero distance (the self-contribution to density).
    fn w_zero(&self) -> Real {
        self.w(0.0)
    }
    /// [`Kernel::w`] of four distances (the same bits, lane by lane; [`crate::simd`]).
    #[inline(always)]
    fn w_lanes<S: Simd>(&self, s: S, r: S::V) -> S::V {
        let r = r.to_array();
        s.load([self.w(r[0]), self.w(r[1]), self.w(r[2]), self.w(r[3])])
    }
    /// [`Kernel::dw_dr`] of four distances (the same bits, lane by lane).
    #[inline(always)]
    fn dw_dr_lanes<S: Simd>(&self, s: S, r: S::V) -> S::V {
        let r = r.to_array();
        s.load([
            self.dw_dr(r[0]),
            self.dw_dr(r[1]),
            self.dw_dr(r[2]),
            self.dw_dr(r[3]),
        ])
    }
    /// [`Kernel::lap`] of four distances (the same bits, lane by lane).
    #[inline(always)]
    fn lap_lanes<S: Simd>(&self, s: S, r: S::V) -> S::V {
        let r = r.to_array();
        s.load([
            self.lap(r[0]),
            self.lap(r[1]),
            self.lap(r[2]),
            self.lap(r[3]),
        ])
    }
    /// `grad W` at separation `x` with `r = |x| > 0`.
    #[inline]
    fn grad(&self, x: Vec3, r: Real) -> Vec3 {
        if r <= 0.0 {
            Vec3::ZERO
        } else {
            x * (self.dw_dr(r) / r)
        }
    }
}

/// Calls `$f::<$K, PERIODIC, SINGLE, ...>(args)` with the two const flags of the pair loops
/// (eqs 4, 14, 15 and the continuity equation) set from `$periodic` (any periodic axis) and
/// `$single` (one layer only): static dispatch, so the pair loop tests neither.
macro_rules! pair_pass {
    ($periodic:expr, $single:expr, $f:ident::<$K:ty $(, $c:tt)*>($($arg:expr),* $(,)?)) => {
        match ($periodic, $single) {
            (false, true) => $f::<$K, false, true $(, $c)*>($($arg),*),
            (false, false) => $f::<$K, false, false $(, $c)*>($($arg),*),
            (true, true) => $f::<$K, true, true $(, $c)*>($($arg),*),
            (true, false) => $f::<$K, true, false $(, $c)*>($($arg),*),
        }
    };
}
pub(crate) use pair_pass;

/// The weights `w` of the particles (masses, or the multi-fluid rest volumes: never negative)
/// with each one's layer in the sign bit: `-w` for a Small particle (`-0` for a Small one of
/// zero mass, as a split's children start). The two-layer pair loops gather a neighbour's
/// weight and layer in this one column ([`Neighbours4`]) instead of two, and evaluate one
/// kernel for a chunk of the particle's own layer (session 21, the two-layer dam break of
/// `LAYERS=2 pass_table 43 10 2`, 2 threads, min of 3 interleaved rounds: density 12.67 ->
/// 9.94 ms, forces 20.58 -> 19.51, step 46.96 -> 44.18; the same bits).
pub(crate) fn signed_by_layer(w: &[Real], layer: &[Layer], out: &mut Vec<Real>) {
    out.clear();
    out.par_extend(
        (w.par_iter().zip(layer.par_iter())).map(|(&w, &l)| if l == Layer::Small { -w } else { w }),
    );
}

/// A chunk of neighbours on lanes, from their [`signed_by_layer`] values: their weights, their
/// layers, and whether some live lane is of the other layer than particle `i`.
#[derive(Clone, Copy)]
pub(crate) struct Neighbours4<V> {
    /// `|signed|`: the weights (0 on a padding lane).
    pub weight: V,
    /// The signed values: a lane's sign bit says Small.
    signed: V,
    /// Some live lane's layer is not particle `i`'s: only then do the two-scale means need
    /// both layers' kernels (otherwise `(f + f) / 2 = f` exactly, one evaluation).
    pub mixed: bool,
}

impl<V: Lanes4> Neighbours4<V> {
    /// The lanes `signed` of a chunk of `live` neighbours of a particle of layer index `own`
    /// (`Layer::index`, 1 for Small).
    #[inline(always)]
    pub fn new(signed: V, live: usize, own: usize) -> Self {
        let all = (1u32 << live) - 1;
        let small = signed.sign_mask() & all;
        Self {
            weight: signed.abs(),
            signed,
            mixed: small != if own == 1 { all } else { 0 },
        }
    }

    /// `large` on the lanes of Large neighbours, `small` on those of Small ones.
    #[inline(always)]
    pub fn by_layer(&self, large: V, small: V) -> V {
        V::sign_select(self.signed, small, large)
    }

    /// The two-scale symmetrised kernel term `(f(h_i) + f(h_j)) / 2` (eq 4's `W_ij`, and its
    /// derivatives in eqs 14-15) from both layers' values `f = [f(h_L), f(h_S)]` of the
    /// lanes' distances, for a particle of layer index `own` (its value is one of the two, so
    /// the pair loop evaluates two kernels, not three).
    #[inline(always)]
    pub fn two_scale_mean<S: Simd<V = V>>(&self, s: S, f: [V; 2], own: usize) -> V {
        let fi = if own == 1 { f[1] } else { f[0] };
        s.splat(0.5) * (fi + self.by_layer(f[0], f[1]))
    }
}

/// The "Brookshaw / Morris" Laplacian `-2 (dW/dr) / r`, used by kernels whose second
/// derivative changes sign (Morris, Fox, Zhu 1997, J. Comput. Phys. 136, eq 10).
#[inline]
pub(crate) fn brookshaw_lap(dw_dr: Real, r: Real, h: Real) -> Real {
    // `0.01 h^2` regularises r -> 0, as in Morris et al.
    -2.0 * dw_dr * r / (r * r + 0.01 * h * h)
}

/// [`brookshaw_lap`] of four pairs (the same bits, lane by lane).
#[inline(always)]
pub(crate) fn brookshaw_lap_lanes<S: Simd>(s: S, dw_dr: S::V, r: S::V, h: Real) -> S::V {
    s.splat(-2.0) * dw_dr * r / (r * r + s.splat(0.01 * h * h))
}

/// `sum_j W(|x_j|)` over a cubic lattice of `spacing` centred on a lattice point, itself
/// included: the density a full lattice of unit mass gives. Masses and boundary volumes are
/// set from it, so that a fluid at rest on its initial lattice has exactly the rest density
/// (the plain `rho0 s^3` is off by the kernel's discretisation error, about 1 % for the cubic
/// spline at `h = 2 s`, which at `c0 = 10 sqrt(gH)` is a pressure offset of the order of the
/// whole hydrostatic pressure).
pub fn lattice_sum<K: Kernel>(k: &K, spacing: Real) -> Real {
    let n = (k.support() / spacing).ceil() as i64;
    let mut sum = 0.0;
    for i in -n..=n {
        for j in -n..=n {
            for l in -n..=n {
                let r = spacing * ((i * i + j * j + l * l) as Real).sqrt();
                sum += k.w(r);
            }
        }
    }
    sum
}

/// Which kernel a scene uses, by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum KernelKind {
    /// The paper's trio (MCG03): poly6 for density, spiky gradient for pressure and the
    /// viscosity kernel's Laplacian for viscosity.
    Mueller2003,
    /// Cubic B-spline (Monaghan 1992), support = 2 smoothing lengths.
    #[default]
    CubicSpline,
    /// Wendland C2 (Wendland 1995; Dehnen & Aly 2012).
    WendlandC2,
}

impl KernelKind {
    /// Every kernel, for tests and benchmarks that sweep them.
    pub const ALL: [KernelKind; 3] = [
        KernelKind::Mueller2003,
        KernelKind::CubicSpline,
        KernelKind::WendlandC2,
    ];

    /// The scene-file name (`kernel = "cubic_spline"`).
    pub fn name(self) -> &'static str {
        match self {
            KernelKind::Mueller2003 => "mueller2003",
            KernelKind::CubicSpline => "cubic_spline",
            KernelKind::WendlandC2 => "wendland_c2",
        }
    }

    /// [`lattice_sum`] for this kernel with support `support`.
    pub fn lattice_sum(self, spacing: Real, support: Real) -> Real {
        crate::with_kernel!(self, K => lattice_sum(&K::new(support), spacing))
    }

    /// Parses a scene-file name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

impl std::fmt::Display for KernelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Calls `$body` with `$K` bound to the concrete kernel type of `$kind`: static dispatch at
/// the top of a pass, none inside the pair loop.
#[macro_export]
macro_rules! with_kernel {
    ($kind:expr, $K:ident => $body:expr) => {
        match $kind {
            $crate::kernel::KernelKind::Mueller2003 => {
                type $K = $crate::kernel::Mueller2003;
                $body
            }
            $crate::kernel::KernelKind::CubicSpline => {
                type $K = $crate::kernel::CubicSpline;
                $body
            }
            $crate::kernel::KernelKind::WendlandC2 => {
                type $K = $crate::kernel::WendlandC2;
                $body
            }
        }
    };
}

#[cfg(test)]
mod tests {
    //! One property test run on every kernel (after SPlisHSPlasH `Tests/Kernel/KernelTests.cpp`):
    //! normalisation, zero gradient sum, symmetry, non-negativity and compact support.
    use super::*;

    fn lattice_sums<K: Kernel>(k: &K, spacing: Real) -> (Real, Vec3, Real) {
        let n = (k.support() / spacing).ceil() as i64 + 1;
        let vol = spacing.powi(3);
        let (mut sw, mut sg, mut neg) = (0.0, Vec3::ZERO, 0.0 as Real);
        // A lattice offset by an irrational-ish shift so no point sits on r = 0 exactly.
        let shift = Vec3::new(0.31, 0.17, 0.43) * spacing;
        for i in -n..=n {
            for j in -n..=n {
                for l in -n..=n {
                    let x = Vec3::new(i as Real, j as Real, l as Real) * spacing + shift;
                    let r = x.length();
                    let w = k.w(r);
                    sw += w * vol;
                    sg += k.grad(x, r) * vol;
                    neg = neg.min(w);
                }
            }
        }
        (sw, sg, neg)
    }

    fn check_kernel<K: Kernel>(dw_is_derivative_of_w: bool, grad_sum_tol: Real) {
        for &h in &[0.04, 1.0, 2.5] {
            let k = K::new(h);
            assert_eq!(k.support(), h);
            let (sw, sg, neg) = lattice_sums(&k, h / 40.0);
            assert!((sw - 1.0).abs() < 1e-3, "normalisation {sw} for h={h}");
            assert!(
                sg.length() * h < grad_sum_tol,
                "gradient sum {sg} for h={h}"
            );
            assert!(neg >= 0.0, "negative kernel value {neg}");
            // compact support
            assert_eq!(k.w(h), 0.0);
            assert_eq!(k.w(1.5 * h), 0.0);
            assert_eq!(k.dw_dr(1.2 * h), 0.0);
            assert_eq!(k.lap(1.2 * h), 0.0);
            // monotone, non-positive derivative, non-negative Laplacian
            let mut last = k.w_zero();
            for s in 1..100 {
                let r = h * s as Real / 100.0;
                let w = k.w(r);
                assert!(w <= last + 1e-12 * last.abs(), "W not monotone at r={r}");
                last = w;
                assert!(k.dw_dr(r) <= 0.0);
                assert!(k.lap(r) >= 0.0);
                // symmetry of the gradient: grad W(-x) = -grad W(x)
                let x = Vec3::new(0.3, -0.5, 0.8).normalize() * r;
                assert!((k.grad(x, r) + k.grad(-x, r)).length() <= 1e-12 * k.grad(x, r).length());
                // dW/dr matches a central difference of W (except at kinks)
                let e = h * 1e-6;
                if dw_is_derivative_of_w && r > 2.0 * e && r < h - 2.0 * e {
                    let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                    let scale = k.dw_dr(r).abs().max(k.w_zero() / h);
                    assert!(
                        (fd - k.dw_dr(r)).abs() < 1e-4 * scale,
                        "dW/dr mismatch r={r}: fd {fd} vs {}",
                        k.dw_dr(r)
                    );
                }
            }
        }
    }

    #[test]
    fn mueller2003_properties() {
        // poly6 for W, spiky for the gradient: dW/dr is not the derivative of W by design.
        // The spiky gradient does not vanish at r = 0 (a cusp), so lattice quadrature of its
        // sum is only first order: measured 4e-5 at 40 points per support.
        check_kernel::<Mueller2003>(false, 1e-4);
    }

    #[test]
    fn cubic_spline_properties() {
        check_kernel::<CubicSpline>(true, 1e-6);
    }

    #[test]
    fn wendland_c2_properties() {
        check_kernel::<WendlandC2>(true, 1e-6);
    }

    /// The lane forms give the scalar forms' bits, lane by lane, inside and outside the
    /// support (the passes' results must not depend on which form a loop takes).
    fn check_lanes<K: Kernel>() {
        let s = crate::simd::Portable;
        for &h in &[0.04, 1.0] {
            let k = K::new(h);
            for n in 0..130 {
                let r = [0, 1, 2, 3].map(|l| h * (4 * n + l) as Real / 400.0);
                let rl = s.load(r);
                let lanes = [
                    k.w_lanes(s, rl).to_array(),
                    k.dw_dr_lanes(s, rl).to_array(),
                    k.lap_lanes(s, rl).to_array(),
                ];
                for l in 0..4 {
                    let scalar = [k.w(r[l]), k.dw_dr(r[l]), k.lap(r[l])];
                    for (a, b) in lanes.iter().zip(scalar) {
                        assert_eq!(a[l].to_bits(), b.to_bits(), "r = {}, h = {h}", r[l]);
                    }
                }
            }
        }
    }

    #[test]
    fn lane_forms_give_the_scalar_bits() {
        check_lanes::<CubicSpline>();
        check_lanes::<WendlandC2>();
        check_lanes::<Mueller2003>();
    }

    #[test]
    fn names_round_trip() {
        for k in KernelKind::ALL {
            assert_eq!(KernelKind::from_name(k.name()), Some(k));
        }
        assert_eq!(KernelKind::from_name("gaussian"), None);
    }
}
