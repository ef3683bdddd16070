//! Air resistance on surface particles (the paper's §5, Algorithm 3 lines 2-4; Algorithm 2
//! line 7; SPEC §4).
//!
//! For a surface particle, `d = -n/|n|` is the unit outward normal (`n = grad c` points into
//! the fluid) and `l = d . v`. When `l > 0` (moving out of the fluid) the particle feels
//! `a_air = -c_air l d`, `c_air` in 1/s (the paper's `AirForce = -(d . v) c` per unit mass).
//!
//! The pass runs after `v += dt a` and integrates `dv/dt = -c_air (d . v) d` exactly over the
//! step with `d` fixed: only the normal component changes, `l -> l exp(-c_air dt)`, i.e.
//!
//! `v <- v - l (1 - exp(-c_air dt)) d`.
//!
//! This equals the explicit update `-dt c_air l d` to first order in `c_air dt` and, unlike
//! it, never reverses the normal velocity however large `c_air dt` is. Inward-moving
//! (`l <= 0`) and interior particles are not touched.

use crate::StepError;
use crate::force::surface_tension::ColourColumns;
use crate::math::Real;
use crate::particles::Particles;
use crate::pass::{Pass, PassOutcome, Stage, StepContext};

/// Name in the pipeline and timing report.
pub const AIR_RESISTANCE: &str = "air resistance";

/// The velocity correction of Algorithm 3, using the normals of this step's colour field.
pub struct AirResistancePass {
    c_air: Real,
    cols: ColourColumns,
}

impl AirResistancePass {
    /// Coefficient `c_air` (1/s), normals from `cols`.
    pub fn new(c_air: Real, cols: ColourColumns) -> Self {
        Self { c_air, cols }
    }

    /// The velocity change `-l (1 - exp(-c_air dt)) d` for velocity `v` and outward normal `d`
    /// (zero when `l = d . v <= 0`).
    #[inline]
    pub fn delta_v(c_air: Real, dt: Real, d: crate::Vec3, v: crate::Vec3) -> crate::Vec3 {
        let l = d.dot(v);
        if l > 0.0 {
            d * (-l * (-(-c_air * dt).exp_m1()))
        } else {
            crate::Vec3::ZERO
        }
    }
}

impl Pass for AirResistancePass {
    fn name(&self) -> &'static str {
        AIR_RESISTANCE
    }

    fn stage(&self) -> Stage {
        Stage::AfterVelocity
    }

    fn run(&mut self, ctx: &StepContext<'_>, p: &mut Particles) -> Result<PassOutcome, StepError> {
        use rayon::prelude::*;
        let (cols, c_air, dt) = (self.cols, self.c_air, ctx.dt);
        let dv: Vec<crate::Vec3> = (0..p.len())
            .into_par_iter()
            .map(|i| match cols.outward_normal(p, i) {
                Some(d) => Self::delta_v(c_air, dt, d, p.v[i]),
                None => crate::Vec3::ZERO,
            })
            .collect();
        p.v.par_iter_mut()
            .zip(dv.par_iter())
            .for_each(|(v, d)| *v += *d);
        Ok(PassOutcome::default())
    }
}
