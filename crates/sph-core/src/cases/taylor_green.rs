//! The 2-D Taylor–Green vortex at Re = 100 (`shared/refdata/analytic_taylor_green_2d_Re100.csv`,
//! pysph `taylor_green.py`): `u = U sin(kx) cos(ky)`, `v = -U cos(kx) sin(ky)`, `k = 2 pi / L`,
//! in the periodic square `[0, L]^2`, whose kinetic energy decays as `KE / KE0 = e^{2bt}`,
//! `b = -8 pi^2 nu / L^2`. Here as a thin slab periodic in z too.
//!
//! Without a remedy weakly compressible SPH fails this case: the kinetic energy follows the
//! exact decay to t = 0.05 and then collapses into acoustic noise (mean decay error 69.3 % at
//! 20 particles over `L`, Wendland C2 at a support of 2 spacings). Measured with
//! `cargo run --release -p sph-core --example taylor_green` (20 particles over `L`): a
//! background pressure of 0.5-10 `rho0 U^2` leaves it at 54-67 %, the continuity density at
//! 70.5 %, particle shifting alone (`A = 2`, 4) at 41 % and 24 %, a support of 3 spacings at
//! 42 %, of 4 spacings at 9.3 %. The case therefore runs with the two remedies that together
//! work: Wendland C2 at a support of [`SUPPORT_FACTOR`] = 4 spacings (the `h = 2 s` smoothing
//! length of the delta-SPH Taylor–Green runs, more neighbours and so less summation error on
//! the strained lattice) and particle shifting ([`SHIFTING`], Lind et al. 2012,
//! [`crate::shifting`]), which keeps the lattice regular where the vortex strains it:
//! 1.65 % at 16, 2.8 % at 20, 7.0 % at 30 particles over `L` (see the bench test for the
//! numbers `sph bench accuracy` measures).

use super::{Table, TableError, interp};
use crate::shifting::{ShiftingConfig, ShiftingPass};
use crate::{
    Domain, FluidBlock, KernelKind, Layer, NegativePressure, Real, SimParams, Simulation,
    SimulationBuilder, StepError, Vec3,
};

/// The reference table's file name in `shared/refdata/`.
pub const REFERENCE: &str = "analytic_taylor_green_2d_Re100.csv";

/// Side `L` of the periodic square (m), as in the reference.
pub const L: Real = 1.0;
/// Velocity amplitude `U` (m/s), as in the reference.
pub const U: Real = 1.0;
/// Reynolds number `U L / nu` of the reference.
pub const RE: Real = 100.0;

/// The Taylor–Green velocity at `x` for amplitude `u` and period `l`.
pub fn velocity(x: Vec3, u: Real, l: Real) -> Vec3 {
    let k = 2.0 * std::f64::consts::PI / l;
    let (sx, cx) = (k * x.x).sin_cos();
    let (sy, cy) = (k * x.y).sin_cos();
    Vec3::new(u * sx * cy, -u * cx * sy, 0.0)
}

/// Support radius of the case's kernel, in spacings.
pub const SUPPORT_FACTOR: Real = 4.0;

/// The case's particle shifting: `A = 4` (Lind et al. 2012 allow 1-6; `A = 2` gives 6.3 %
/// instead of 2.8 % at 20 particles over `L`), at most 0.1 spacing per step.
pub const SHIFTING: ShiftingConfig = ShiftingConfig {
    coefficient: 4.0,
    max_shift: 0.1,
    // A periodic box has no free surface.
    free_surface_divergence: 0.0,
};

/// Parameters with `across` particles over `L`: water density, `mu = rho0 U L / Re`,
/// `c0 = 10 U`, no gravity, no artificial viscosity, negative pressure kept (the vortex's
/// pressure is below the background at its centres), Wendland C2 at [`SUPPORT_FACTOR`]
/// spacings. The slab is two supports thick, as the periodic z axis needs.
pub fn params(across: usize) -> SimParams {
    let s = L / across as Real;
    let mut p = SimParams::new(Domain::new(Vec3::ZERO, Vec3::splat(L)), s);
    p.kernel = KernelKind::WendlandC2;
    p.support_factor = SUPPORT_FACTOR;
    let slab = (2.0 * p.support_factor).ceil().max(4.0) * s;
    p.domain = Domain::new(Vec3::ZERO, Vec3::new(L, L, slab)).with_periodic([true, true, true]);
    p.gravity = Vec3::ZERO;
    p.fluid.speed_of_sound = 10.0 * U;
    p.fluid.viscosity = p.fluid.rest_density * U * L / RE;
    p.fluid.artificial_viscosity = 0.0;
    p.fluid.negative_pressure = NegativePressure::Keep;
    p
}

/// The vortex on the lattice of `p` (from [`params`], possibly edited), filling the domain,
/// with the particle shifting [`SHIFTING`].
pub fn vortex(p: SimParams) -> Simulation {
    let mut sim = unshifted_vortex(p);
    sim.add_pass(Box::new(
        ShiftingPass::new(SHIFTING).expect("the case's shifting is valid"),
    ));
    sim
}

/// [`vortex`] without particle shifting.
pub fn unshifted_vortex(p: SimParams) -> Simulation {
    let max = p.domain.max;
    let mut sim = SimulationBuilder::new(p)
        .fluid_block(FluidBlock {
            min: Vec3::ZERO,
            max,
            layer: Layer::Large,
            velocity: Vec3::ZERO,
            material: 0,
        })
        .build()
        .expect("Taylor-Green slab builds");
    let parts = sim.particles_mut();
    for i in 0..parts.len() {
        parts.v[i] = velocity(parts.x[i], U, L);
    }
    sim
}

/// Kinetic energy `sum m |v|^2 / 2` (J).
pub fn kinetic_energy(sim: &Simulation) -> Real {
    let p = sim.particles();
    crate::reduce::sum_idx(p.len(), |i| 0.5 * p.mass[i] * p.v[i].length_squared())
}

/// Runs the vortex to `t_end` and returns `samples + 1` samples `(t, KE / KE0)`, the first at
/// the start.
pub fn decay_history(
    sim: &mut Simulation,
    t_end: Real,
    samples: usize,
) -> Result<Vec<(Real, Real)>, StepError> {
    let ke0 = kinetic_energy(sim);
    let t0 = sim.time();
    let mut out = vec![(t0, 1.0)];
    for k in 1..=samples {
        sim.run_until(t0 + (t_end - t0) * k as Real / samples as Real)?;
        out.push((sim.time(), kinetic_energy(sim) / ke0));
    }
    Ok(out)
}

/// Mean relative error `|KE/KE0 - e^{2bt}| / e^{2bt}` of a decay history (after its first
/// sample) against the reference table (columns `t`, `KE_over_KE0`).
pub fn decay_error(history: &[(Real, Real)], reference: &Table) -> Result<Real, TableError> {
    let (ts, ke) = (reference.column("t")?, reference.column("KE_over_KE0")?);
    let rest = &history[1..];
    Ok(rest
        .iter()
        .map(|(t, e)| {
            let r = interp(&ts, &ke, *t);
            (e - r).abs() / r
        })
        .sum::<Real>()
        / rest.len() as Real)
}
