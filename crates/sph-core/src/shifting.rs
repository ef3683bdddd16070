//! Particle shifting (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231:1499, §3.2,
//! eqs 19-25): a remedy for the particle clumping of the tensile instability, which ruins the
//! Taylor–Green vortex ([`crate::cases::taylor_green`]) without one.
//!
//! After the velocity update, before advection, every particle is moved down the gradient of
//! the particle concentration `C`, Fick's law (Lind et al. eq 22):
//!
//! `dr_i = -D grad C_i`, `D = A h_i |v_i| dt` (eq 23),
//!
//! `grad C_i = sum_j V_j (1 + R (W_ij / W(s_i))^4) grad W_ij` (eq 25 with the tensile term of
//! Monaghan 2000, J. Comput. Phys. 159:290, `R = 0.2`),
//!
//! `h_i` the smoothing length (half the support radius here: Lind's kernels have support `2h`),
//! `s_i` the lattice spacing of the particle's layer, `V_j = m_j / rho_j` (wall particles take
//! part with their lattice volumes, so the fluid is not shifted into a wall), `grad W_ij` the
//! symmetrised two-scale gradient `(grad W(h_i) + grad W(h_j)) / 2` of eq 14. A shift is capped
//! at [`ShiftingConfig::max_shift`] spacings.
//!
//! The velocity is then carried to the new position by the first-order Taylor correction of
//! Lind et al. eq 26, `v_i += (dr_i . grad) v_i` with `grad v_i = sum_j V_j (v_j - v_i) (x)
//! grad W_ij`, and with the continuity density (which does not follow the positions) the
//! density likewise, `rho_i += dr_i . sum_j V_j (rho_j - rho_i) grad W_ij`. With summation
//! density the next density pass sees the new positions.
//!
//! **Free surfaces.** At a free surface the truncated kernel makes `grad C` point into the
//! fluid, and the shift would push the surface particles outwards (Lind et al. §3.3 restrict it
//! there). A particle whose divergence of position `div r_i = -sum_j V_j x_ij . grad W_ij`
//! (3 in the bulk of a 3-D fluid, walls included; about half that on a flat surface) is below
//! [`ShiftingConfig::free_surface_divergence`] is not shifted: the free-surface threshold of
//! the DualSPHysics shifting (2.75 in 3-D), so the surface layer and the layer under it keep
//! their positions while the bulk, walls included, is regularised.
//!
//! Install it before any pass that splits or merges (a step whose lists a pass before it has
//! invalidated is not shifted).

use crate::StepError;
use crate::domain::Domain;
use crate::grid::Pairs;
use crate::kernel::Kernel;
use crate::math::{Real, Vec3};
use crate::params::ParamError;
use crate::particles::Particles;
use crate::pass::{Pass, PassOutcome, Stage, StepContext};
use crate::with_kernel;
use rayon::prelude::*;

/// Name in the pipeline and timing report.
pub const PARTICLE_SHIFTING: &str = "particle shifting";

/// The tensile-correction weight `R` of the concentration gradient (Monaghan 2000).
const TENSILE_R: Real = 0.2;

/// Parameters of the shifting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShiftingConfig {
    /// The dimensionless diffusion coefficient `A` of `D = A h |v| dt` (Lind et al. eq 23:
    /// between 1 and 6; they use 2).
    pub coefficient: Real,
    /// The largest shift in one step, in spacings of the particle's layer.
    pub max_shift: Real,
    /// Particles with a divergence of position `div r` below this are at a free surface and
    /// are not shifted (`[0, 3)`; 0 shifts every particle).
    pub free_surface_divergence: Real,
}

impl Default for ShiftingConfig {
    /// `A = 2` (Lind et al.), shifts of at most 0.1 spacing per step, none where
    /// `div r < 2.75` (the free surface).
    fn default() -> Self {
        Self {
            coefficient: 2.0,
            max_shift: 0.1,
            free_surface_divergence: 2.75,
        }
    }
}

impl ShiftingConfig {
    /// Checks the fields: `coefficient` in `(0, 10]`, `max_shift` in `(0, 0.5]`,
    /// `free_surface_divergence` in `[0, 3)`.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(self.coefficient > 0.0 && self.coefficient <= 10.0) {
            return Err(ParamError::new(
                "shifting.coefficient",
                self.coefficient,
                "must be in (0, 10] (Lind et al. 2012 use 2)",
            ));
        }
        if !(self.max_shift > 0.0 && self.max_shift <= 0.5) {
            return Err(ParamError::new(
                "shifting.max_shift",
                self.max_shift,
                "must be in (0, 0.5] spacings",
            ));
        }
        let t = self.free_surface_divergence;
        if !(0.0..3.0).contains(&t) {
            return Err(ParamError::new(
                "shifting.free_surface_divergence",
                t,
                "must be in [0, 3) (div r is 3 in the bulk of a 3-D fluid; DualSPHysics uses 2.75)",
            ));
        }
        Ok(())
    }
}

/// The shifting pass (`Stage::AfterVelocity`).
pub struct ShiftingPass {
    config: ShiftingConfig,
}

impl ShiftingPass {
    /// A validated pass.
    pub fn new(config: ShiftingConfig) -> Result<Self, ParamError> {
        config.validate()?;
        Ok(Self { config })
    }
}

/// Per particle: the shift, the velocity change and the density change.
type Shift = (Vec3, Vec3, Real);

impl Pass for ShiftingPass {
    fn name(&self) -> &'static str {
        PARTICLE_SHIFTING
    }

    fn stage(&self) -> Stage {
        Stage::AfterVelocity
    }

    fn run(&mut self, ctx: &StepContext<'_>, p: &mut Particles) -> Result<PassOutcome, StepError> {
        let (Some(nb), Some(bnb)) = (ctx.neighbors, ctx.boundary_neighbors) else {
            return Ok(PassOutcome::default());
        };
        let continuity = ctx.params.density_method != crate::DensityMethod::Summation;
        let layers = ctx.layers;
        let shifts: Vec<Shift> = with_kernel!(ctx.params.kernel, K => {
            let k = [K::new(layers.support[0]), K::new(layers.support[1])];
            let w_s = [k[0].w(layers.spacing[0]), k[1].w(layers.spacing[1])];
            let domain = &ctx.params.domain;
            (0..p.len())
                .into_par_iter()
                .map(|i| {
                    let l = p.layer[i].index();
                    let grads = Gradients::of(i, &k, w_s[l], domain, nb.of(i), bnb.of(i), ctx.boundary, p);
                    let h = 0.5 * layers.support[l];
                    if grads.divergence < self.config.free_surface_divergence {
                        return (Vec3::ZERO, Vec3::ZERO, 0.0);
                    }
                    let d = self.config.coefficient * h * p.v[i].length() * ctx.dt;
                    let mut dr = grads.concentration * -d;
                    let cap = self.config.max_shift * layers.spacing[l];
                    let len = dr.length();
                    if len > cap {
                        dr *= cap / len;
                    }
                    let dv = grads.velocity.apply(dr);
                    let drho = if continuity { dr.dot(grads.density) } else { 0.0 };
                    (dr, dv, drho)
                })
                .collect()
        });
        p.x.par_iter_mut()
            .zip(p.v.par_iter_mut())
            .zip(p.density.par_iter_mut())
            .zip(shifts.par_iter())
            .for_each(|(((x, v), rho), (dr, dv, drho))| {
                *x += *dr;
                *v += *dv;
                *rho += *drho;
            });
        Ok(PassOutcome::default())
    }
}

/// `sum_j V_j (v_j - v_i) (x) grad W_ij` as three rows.
#[derive(Clone, Copy, Default)]
struct VelocityGradient([Vec3; 3]);

impl VelocityGradient {
    /// `(dr . grad) v`.
    fn apply(&self, dr: Vec3) -> Vec3 {
        Vec3::new(self.0[0].dot(dr), self.0[1].dot(dr), self.0[2].dot(dr))
    }
}

/// The sums of particle `i`: concentration, velocity and density gradients, and the
/// divergence of position.
struct Gradients {
    concentration: Vec3,
    divergence: Real,
    velocity: VelocityGradient,
    density: Vec3,
}

impl Gradients {
    #[allow(clippy::too_many_arguments)]
    fn of<K: Kernel>(
        i: usize,
        k: &[K; 2],
        w_s: Real,
        domain: &Domain,
        fluid: Pairs<'_>,
        walls: Pairs<'_>,
        boundary: &crate::Boundary,
        p: &Particles,
    ) -> Self {
        let (xi, li) = (p.x[i], p.layer[i].index());
        let pair = |xj: Vec3, lj: usize| -> Option<(Vec3, Vec3, Real)> {
            let d = domain.separation(xi, xj);
            let r = d.length();
            let h = k[li].support().max(k[lj].support());
            if r >= h || r <= 0.0 {
                return None;
            }
            let grad = (k[li].grad(d, r) + k[lj].grad(d, r)) * 0.5;
            let w = 0.5 * (k[li].w(r) + k[lj].w(r));
            Some((d, grad, w))
        };
        let tensile = |w: Real| 1.0 + TENSILE_R * (w / w_s).powi(4);
        let mut c = Vec3::ZERO;
        let mut gv = VelocityGradient::default();
        let mut grho = Vec3::ZERO;
        let mut div = 0.0;
        for j in fluid {
            let j = j as usize;
            if let Some((d, g, w)) = pair(p.x[j], p.layer[j].index()) {
                let vj = p.mass[j] / p.density[j];
                c += g * (vj * tensile(w));
                div -= vj * d.dot(g);
                let dv = (p.v[j] - p.v[i]) * vj;
                for (row, dvk) in gv.0.iter_mut().zip([dv.x, dv.y, dv.z]) {
                    *row += g * dvk;
                }
                grho += g * (vj * (p.density[j] - p.density[i]));
            }
        }
        for b in walls {
            let b = b as usize;
            if let Some((d, g, w)) = pair(boundary.x[b], li) {
                c += g * (boundary.volume[b] * tensile(w));
                div -= boundary.volume[b] * d.dot(g);
            }
        }
        Self {
            concentration: c,
            divergence: div,
            velocity: gv,
            density: grho,
        }
    }
}
