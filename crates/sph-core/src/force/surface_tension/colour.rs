//! The colour field of Müller, Charypar & Gross 2003 (MCG03 §4.4, eqs 15-19) and the pass
//! that computes it (Algorithm 2 line 1, "find the fluid surface").
//!
//! `c_i = sum_j V_j W_ij`, `n_i = grad c_i = sum_j V_j grad W_ij`,
//! `lap c_i = sum_j V_j lap W_ij`, with `V_j = m_j / rho_j` and the two-scale symmetrised
//! kernel `W_ij = (W(r, h_i) + W(r, h_j)) / 2` (and likewise for its gradient and Laplacian),
//! as density (eq 4) and the pressure force (eq 14) use. The sums include `j = i` (the
//! interpolant of `c` evaluated at `x_i`); boundary particles contribute with their Akinci
//! volume, so fluid touching a wall is not taken for a free surface.
//!
//! Surface particles are those with `|n_i| h_i > threshold` (dimensionless; `h_i` the support
//! radius of the particle's layer).
//!
//! The pass runs before density (Algorithm 2 line 1), so `V_j` uses the densities of the
//! previous step (the builder's initial density on the first step).
//!
//! MCG03: Müller, Charypar, Gross 2003, "Particle-based fluid simulation for interactive
//! applications", SCA '03, pp. 154-159.

use crate::StepError;
use crate::domain::Domain;
use crate::grid::Neighbors;
use crate::kernel::{CubicSpline, Kernel, Mueller2003, WendlandC2};
use crate::math::{PI, Real, Vec3};
use crate::particles::{ColumnId, Layer, Particles};
use crate::pass::{Pass, PassOutcome, Stage, StepContext};
use crate::simulation::layer_kernels;
use crate::with_kernel;
use rayon::prelude::*;

/// Name of the colour-field pass in the pipeline and the timing report.
pub const COLOUR_FIELD: &str = "colour field";

/// The derivatives of a kernel's `W` that the colour field needs.
///
/// [`Kernel::dw_dr`] and [`Kernel::lap`] are the pressure and viscosity kernels' functions,
/// which for [`Mueller2003`] are the spiky gradient and the viscosity kernel's Laplacian, and
/// for the other kernels the Brookshaw form `-2 W'/r`. The colour field differentiates `W`
/// itself, so it needs the true gradient and the true Laplacian `lap W = W'' + (2/r) W'`.
pub trait ColourKernel: Kernel {
    /// `dW/dr` of [`Kernel::w`] (for [`Mueller2003`] the poly6 gradient, MCG03 eq 20).
    fn colour_dw_dr(&self, r: Real) -> Real;
    /// True Laplacian `W''(r) + 2 W'(r) / r` of [`Kernel::w`] (finite at `r = 0`).
    fn true_lap(&self, r: Real) -> Real;
    /// `grad W` of [`Kernel::w`] at separation `x`, `r = |x|`.
    #[inline]
    fn colour_grad(&self, x: Vec3, r: Real) -> Vec3 {
        if r <= 0.0 {
            Vec3::ZERO
        } else {
            x * (self.colour_dw_dr(r) / r)
        }
    }
}

impl ColourKernel for Mueller2003 {
    /// poly6: `W' = -6 k r (h^2 - r^2)^2`, `k = 315 / (64 pi h^9)`.
    #[inline]
    fn colour_dw_dr(&self, r: Real) -> Real {
        let h = self.support();
        let d = h * h - r * r;
        if d <= 0.0 {
            return 0.0;
        }
        -6.0 * poly6_k(h) * r * d * d
    }

    /// poly6: `lap W = -6 k (h^2 - r^2)(3 h^2 - 7 r^2)` (MCG03 §4.4 uses
    /// `-945 / (32 pi h^9) (h^2 - r^2)(3 h^2 - 7 r^2)`).
    #[inline]
    fn true_lap(&self, r: Real) -> Real {
        let h = self.support();
        let (h2, r2) = (h * h, r * r);
        if r2 >= h2 {
            return 0.0;
        }
        -6.0 * poly6_k(h) * (h2 - r2) * (3.0 * h2 - 7.0 * r2)
    }
}

fn poly6_k(h: Real) -> Real {
    let h3 = h * h * h;
    315.0 / (64.0 * PI * h3 * h3 * h3)
}

impl ColourKernel for CubicSpline {
    #[inline]
    fn colour_dw_dr(&self, r: Real) -> Real {
        self.dw_dr(r)
    }

    /// With `q = r/h`, `k = 8/(pi h^3)`: `(k/h^2)(72 q - 36)` for `q <= 1/2`,
    /// `12 (k/h^2)(1 - q)(2q - 1)/q` for `q < 1`.
    #[inline]
    fn true_lap(&self, r: Real) -> Real {
        let h = self.support();
        let q = r / h;
        let kh2 = 8.0 / (PI * h * h * h * h * h);
        if q <= 0.5 {
            kh2 * (72.0 * q - 36.0)
        } else if q < 1.0 {
            12.0 * kh2 * (1.0 - q) * (2.0 * q - 1.0) / q
        } else {
            0.0
        }
    }
}

impl ColourKernel for WendlandC2 {
    #[inline]
    fn colour_dw_dr(&self, r: Real) -> Real {
        self.dw_dr(r)
    }

    /// With `q = r/h`, `k = 21/(2 pi h^3)`: `-60 (k/h^2) (1 - q)^2 (1 - 2q)`.
    #[inline]
    fn true_lap(&self, r: Real) -> Real {
        let h = self.support();
        let q = r / h;
        if q >= 1.0 {
            return 0.0;
        }
        let kh2 = 21.0 / (2.0 * PI * h * h * h * h * h);
        let d = 1.0 - q;
        -60.0 * kh2 * d * d * (1.0 - 2.0 * q)
    }
}

/// Symmetrised two-scale kernel terms of one fluid pair `(i, j)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PairTerms {
    /// `x_ij = x_i - x_j` (minimum image).
    pub x: Vec3,
    /// `W_ij`.
    pub w: Real,
    /// `grad_i W_ij`.
    pub grad: Vec3,
    /// `lap W_ij` (true Laplacian).
    pub lap: Real,
}

/// Calls `f(j, terms)` for every fluid neighbour `j` of `i`, in the fixed list order, with the
/// symmetrised kernel `(W(r, h_i) + W(r, h_j)) / 2` and its derivatives. The one pair loop of
/// every colour-field quantity.
#[inline]
pub(crate) fn for_each_pair<K: ColourKernel>(
    k: &[K; 2],
    domain: &Domain,
    x: &[Vec3],
    layer: &[Layer],
    nb: &Neighbors,
    i: usize,
    mut f: impl FnMut(usize, &PairTerms),
) {
    let ki = &k[layer[i].index()];
    let xi = x[i];
    for j in nb.of(i) {
        let j = j as usize;
        let kj = &k[layer[j].index()];
        let xij = domain.separation(xi, x[j]);
        let r = xij.length();
        if r <= 0.0 {
            continue;
        }
        let t = PairTerms {
            x: xij,
            w: 0.5 * (ki.w(r) + kj.w(r)),
            grad: xij * (0.5 * (ki.colour_dw_dr(r) + kj.colour_dw_dr(r)) / r),
            lap: 0.5 * (ki.true_lap(r) + kj.true_lap(r)),
        };
        f(j, &t);
    }
}

/// Handles of the per-particle columns of the colour field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ColourColumns {
    /// `c_i` (dimensionless), column `colour`.
    pub colour: ColumnId,
    /// `n_i = grad c` (1/m), columns `colour_grad_x`, `_y`, `_z`; points into the fluid.
    pub grad: [ColumnId; 3],
    /// `lap c_i` (1/m^2), column `colour_laplacian`.
    pub laplacian: ColumnId,
    /// 1 for surface particles, 0 otherwise, column `surface`.
    pub surface: ColumnId,
    /// Curvature `kappa_i` (1/m) of the CSF model, column `curvature` (0 where not computed).
    pub curvature: ColumnId,
}

impl ColourColumns {
    /// Registers the columns (or finds them when already registered).
    pub fn register(p: &mut Particles) -> Self {
        Self {
            colour: p.register_column("colour", 0.0),
            grad: [
                p.register_column("colour_grad_x", 0.0),
                p.register_column("colour_grad_y", 0.0),
                p.register_column("colour_grad_z", 0.0),
            ],
            laplacian: p.register_column("colour_laplacian", 0.0),
            surface: p.register_column("colour_surface", 0.0),
            curvature: p.register_column("curvature", 0.0),
        }
    }

    /// `n_i` of particle `i`.
    #[inline]
    pub fn grad_of(&self, p: &Particles, i: usize) -> Vec3 {
        Vec3::new(
            p.column(self.grad[0])[i],
            p.column(self.grad[1])[i],
            p.column(self.grad[2])[i],
        )
    }

    /// Whether particle `i` was a surface particle in the last colour-field pass.
    #[inline]
    pub fn is_surface(&self, p: &Particles, i: usize) -> bool {
        p.column(self.surface)[i] > 0.5
    }

    /// The unit outward normal `d = -n/|n|` of surface particle `i`, `None` for others.
    #[inline]
    pub fn outward_normal(&self, p: &Particles, i: usize) -> Option<Vec3> {
        if !self.is_surface(p, i) {
            return None;
        }
        let n = self.grad_of(p, i);
        let len = n.length();
        (len > 0.0).then(|| -n / len)
    }
}

/// Algorithm 2 line 1: colour field, its gradient and Laplacian, surface flags and (for the
/// CSF model) curvature, written to [`ColourColumns`].
pub struct ColourFieldPass {
    cols: ColourColumns,
    threshold: Real,
    curvature: bool,
}

impl ColourFieldPass {
    /// A pass writing to `cols`, flagging `|n| h > threshold`, computing the curvature
    /// `kappa = -div(n/|n|)` when `curvature` is set.
    pub fn new(cols: ColourColumns, threshold: Real, curvature: bool) -> Self {
        Self {
            cols,
            threshold,
            curvature,
        }
    }
}

impl Pass for ColourFieldPass {
    fn name(&self) -> &'static str {
        COLOUR_FIELD
    }

    fn stage(&self) -> Stage {
        Stage::BeforeDensity
    }

    fn run(&mut self, ctx: &StepContext<'_>, p: &mut Particles) -> Result<PassOutcome, StepError> {
        with_kernel!(ctx.params.kernel, K => {
            let k = layer_kernels::<K>(ctx.layers);
            colour_field(&k, ctx, self.threshold, self.curvature, &self.cols, p);
        });
        Ok(PassOutcome::default())
    }
}

/// Per-particle results of the first sum.
#[derive(Clone, Copy)]
struct Sums {
    c: Real,
    n: Vec3,
    lap: Real,
}

fn colour_field<K: ColourKernel>(
    k: &[K; 2],
    ctx: &StepContext<'_>,
    threshold: Real,
    curvature: bool,
    cols: &ColourColumns,
    p: &mut Particles,
) {
    let nb = ctx
        .neighbors
        .expect("the colour field runs before any pass that adds or removes particles");
    let bnb = ctx
        .boundary_neighbors
        .expect("boundary lists are valid whenever fluid lists are");
    let domain = &ctx.params.domain;
    let boundary = ctx.boundary;
    let (x, mass, rho, layer) = (&p.x, &p.mass, &p.density, &p.layer);
    let vol = |j: usize| mass[j] / rho[j];
    let sums: Vec<Sums> = (0..p.len())
        .into_par_iter()
        .map(|i| {
            let ki = &k[layer[i].index()];
            let vi = vol(i);
            let mut s = Sums {
                c: vi * ki.w_zero(),
                n: Vec3::ZERO,
                lap: vi * ki.true_lap(0.0),
            };
            for_each_pair(k, domain, x, layer, nb, i, |j, t| {
                let vj = vol(j);
                s.c += vj * t.w;
                s.n += t.grad * vj;
                s.lap += vj * t.lap;
            });
            for b in bnb.of(i) {
                let b = b as usize;
                let xib = domain.separation(x[i], boundary.x[b]);
                let r = xib.length();
                let vb = boundary.volume[b];
                s.c += vb * ki.w(r);
                s.n += ki.colour_grad(xib, r) * vb;
                s.lap += vb * ki.true_lap(r);
            }
            s
        })
        .collect();
    let surface: Vec<bool> = sums
        .par_iter()
        .zip(layer.par_iter())
        .map(|(s, l)| s.n.length() * ctx.layers.support_of(*l) > threshold)
        .collect();
    let kappa: Vec<Real> = if curvature {
        // Half the particle's spacing, from its volume at its material's rest density.
        let rho0: Vec<Real> = (0..ctx.params.material_count())
            .map(|k| ctx.params.material_fluid(k as u16).rest_density)
            .collect();
        let material = &p.material;
        let depth0 = |i: usize| 0.5 * (mass[i] / rho0[material[i] as usize]).cbrt();
        curvature_sums(k, domain, x, layer, nb, &vol, &depth0, &sums, &surface)
    } else {
        vec![0.0; p.len()]
    };
    for (i, s) in sums.iter().enumerate() {
        p.column_mut(cols.colour)[i] = s.c;
        for a in 0..3 {
            p.column_mut(cols.grad[a])[i] = s.n[a];
        }
        p.column_mut(cols.laplacian)[i] = s.lap;
        p.column_mut(cols.surface)[i] = if surface[i] { 1.0 } else { 0.0 };
        p.column_mut(cols.curvature)[i] = kappa[i];
    }
}

/// Curvature of the free surface seen from surface particle `i`.
///
/// First `kappa_i = -div n^_i` (Brackbill, Kothe, Zemach 1992; the SPH form of Morris 2000,
/// Int. J. Numer. Meth. Fluids 33, eq 27):
/// `div n^_i = sum_j V_j (n^_j - n^_i) . grad W_ij / sum_j V_j W_ij`, over `j = i` and the
/// surface neighbours only (interior normals are noise), the denominator correcting for the
/// neighbours left out.
///
/// That is the curvature of the level set of `c` through `x_i`, and the surface particles
/// lie *inside* the liquid, at a depth `d_i` below the free surface: on a sphere of radius
/// `R` the level set through a particle at `r = R - d_i` has `kappa = 2 / r`, not `2 / R`.
/// In a two-phase CSF the smoothed interface straddles the surface and the two sides' errors
/// cancel; with only liquid particles every sample is inside, so the estimate is too large by
/// `1 + d/R`, an error of first order in `s/R` (measured on relaxed drops,
/// `examples/droplet.rs`: `kappa r / 2` = 1.012, 1.005, 1.001 at `R/s` = 6, 8, 10, while the
/// `|n|`-weighted depth is 0.85 `s`, so `kappa` was 16.5 %, 11.7 %, 9.6 % above `2/R`). The
/// returned curvature is moved to the surface, exactly for a sphere (both principal radii
/// grow by `d`): `kappa_s = kappa / (1 + kappa d / 2)`, with `d_i` the reach of the
/// particle's neighbours along the outward normal `-n^_i` plus `depth0(i)` (half the
/// particle's spacing: the surface lies half a spacing beyond the outermost particles). The
/// denominator is kept at least 1/2 (it only matters for concave radii below `d`, features
/// the particles do not resolve).
#[allow(clippy::too_many_arguments)]
fn curvature_sums<K: ColourKernel>(
    k: &[K; 2],
    domain: &Domain,
    x: &[Vec3],
    layer: &[Layer],
    nb: &Neighbors,
    vol: &(impl Fn(usize) -> Real + Sync),
    depth0: &(impl Fn(usize) -> Real + Sync),
    sums: &[Sums],
    surface: &[bool],
) -> Vec<Real> {
    let unit = |i: usize| sums[i].n.normalize_or_zero();
    (0..x.len())
        .into_par_iter()
        .map(|i| {
            if !surface[i] {
                return 0.0;
            }
            let ni = unit(i);
            let mut div = 0.0;
            let mut shepard = vol(i) * k[layer[i].index()].w_zero();
            // Farthest neighbour along the outward normal -n^_i: (x_j - x_i) . (-n^_i).
            let mut reach: Real = 0.0;
            for_each_pair(k, domain, x, layer, nb, i, |j, t| {
                reach = reach.max(t.x.dot(ni));
                if surface[j] {
                    let vj = vol(j);
                    div += vj * (unit(j) - ni).dot(t.grad);
                    shepard += vj * t.w;
                }
            });
            let kappa = -div / shepard;
            let depth = reach + depth0(i);
            kappa / (1.0 + 0.5 * kappa * depth).max(0.5)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The true Laplacian against a central second difference of `W` in 3-D,
    /// `lap W = W'' + 2 W'/r`, and `colour_dw_dr` against a first difference.
    fn check<K: ColourKernel>() {
        for &h in &[0.04, 1.0] {
            let k = K::new(h);
            for s in 1..200 {
                let r = h * s as Real / 200.0;
                let e = h * 1e-4;
                if (r - 0.5 * h).abs() < 3.0 * e || r > h - 3.0 * e {
                    continue; // kinks of the cubic spline's second derivative
                }
                let (wm, w0, wp) = (k.w(r - e), k.w(r), k.w(r + e));
                let d1 = (wp - wm) / (2.0 * e);
                let d2 = (wp - 2.0 * w0 + wm) / (e * e);
                let scale = k.w_zero() / (h * h);
                assert!(
                    (k.colour_dw_dr(r) - d1).abs() < 1e-5 * scale * h,
                    "W' at r={r}, h={h}: {} vs {d1}",
                    k.colour_dw_dr(r)
                );
                assert!(
                    (k.true_lap(r) - (d2 + 2.0 * d1 / r)).abs() < 1e-4 * scale,
                    "lap W at r={r}, h={h}: {} vs {}",
                    k.true_lap(r),
                    d2 + 2.0 * d1 / r
                );
            }
            // Integral of the Laplacian over the support vanishes (W and W' vanish at h).
            let n = 4000;
            let dr = h / n as Real;
            let integral: Real = (0..n)
                .map(|s| {
                    let r = (s as Real + 0.5) * dr;
                    4.0 * PI * r * r * k.true_lap(r) * dr
                })
                .sum();
            assert!(
                integral.abs() < 1e-5 * k.w_zero() * h,
                "int lap W = {integral}"
            );
        }
    }

    #[test]
    fn true_laplacian_matches_finite_differences() {
        check::<Mueller2003>();
        check::<CubicSpline>();
        check::<WendlandC2>();
    }
}
