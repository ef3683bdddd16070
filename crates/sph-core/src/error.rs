//! Errors a step can return. What state a failed step leaves is documented on
//! [`crate::Simulation::step`]; it is never to be written out as a valid frame.

use crate::math::Real;
use crate::particles::ParticleId;

/// Why a step failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepError {
    /// A quantity became NaN or infinite.
    #[error("non-finite {quantity} at particle {id} in step {step} (t = {time} s)")]
    NonFinite {
        /// Which quantity (`acceleration`, `velocity`, `position`, `density`).
        quantity: &'static str,
        /// The first particle, in store order, that has it.
        id: ParticleId,
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: Real,
    },
    /// A fixed time step exceeded the CFL bound.
    #[error(
        "time step {dt} s violates the CFL bound in step {step} (t = {time} s): dt (c0 + |v|max) / s = {cfl:.3} > limit {limit} (fastest particle {id} at {speed:.3} m/s); use a smaller dt or adaptive stepping"
    )]
    CflViolation {
        /// The step (s).
        dt: Real,
        /// Measured CFL number.
        cfl: Real,
        /// The limit.
        limit: Real,
        /// Fastest particle.
        id: ParticleId,
        /// Its speed (m/s).
        speed: Real,
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: Real,
    },
    /// A particle carries a material index the parameters do not have (an edit through
    /// [`crate::Simulation::particles_mut`]; the builder checks its blocks).
    #[error(
        "particle {id} has material {material}, but the scene has {count} materials (indices 0 .. {count}) in step {step}"
    )]
    UnknownMaterial {
        /// The first such particle in store order.
        id: ParticleId,
        /// Its material index.
        material: u16,
        /// Number of materials.
        count: usize,
        /// Step number.
        step: u64,
    },
    /// A particle was compressed beyond the weakly compressible model's range: a violent
    /// impact at too low a speed of sound, or a blow-up.
    #[error(
        "particle {id} is compressed by {:.1} % (limit {:.0} %) in step {step} (t = {time} s): the run is unstable or the speed of sound is too low for this flow (raise fluid.speed_of_sound or reduce the time step)",
        100.0 * compression,
        100.0 * limit
    )]
    Overcompressed {
        /// The particle.
        id: ParticleId,
        /// `rho / rho0 - 1`.
        compression: Real,
        /// The limit, [`crate::SimParams::max_compression`].
        limit: Real,
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: Real,
    },
    /// A particle's density fell to zero or below. Summation density (eq 4) cannot, so this is
    /// the evolved density of [`crate::DensityMethod`]'s continuity form: the particle left
    /// its neighbours (or a wall) faster than one step resolves, and its pressure and every
    /// force that divides by its density are meaningless from here on.
    #[error(
        "particle {id} has density {density:.4e} kg/m^3 (must stay > 0; rest density {rest} kg/m^3) in step {step} (t = {time} s): the continuity density collapsed, the particle separated from its neighbours or a wall faster than the time step resolves (reduce the time step or CFL number; a particle escaping through a wall also ends here)"
    )]
    NonPositiveDensity {
        /// The first such particle in store order.
        id: ParticleId,
        /// Its density (kg/m^3).
        density: Real,
        /// Its material's rest density (kg/m^3).
        rest: Real,
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: Real,
    },
    /// A particle moved faster than the numerical speed of sound: the weakly compressible
    /// model no longer holds, and the run has blown up.
    #[error(
        "particle {id} reached {speed:.3} m/s, above the speed of sound c0 = {c0} m/s, in step {step} (t = {time} s): the run is unstable (raise fluid.speed_of_sound or reduce the time step)"
    )]
    SupersonicParticle {
        /// The particle.
        id: ParticleId,
        /// Its speed (m/s).
        speed: Real,
        /// Speed of sound (m/s).
        c0: Real,
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: Real,
    },
    /// The energy of a closed system rose above its start by more than the tolerance of the
    /// enabled [`crate::checks::EnergyCheck`]: the run creates energy (an unstable or
    /// under-resolved impact, a start far from rest density, no dissipation).
    #[error(
        "the fluid's energy (kinetic + potential + elastic) rose from {start:.6e} J to {now:.6e} J in step {step} (t = {time} s): a gain of {:.2} % of the reference energy {scale:.6e} J, above the tolerance {:.2} % (checks.energy_gain): the run creates energy (in the first steps: a start whose summation density is far from the rest density, e.g. a jittered lattice, for which fluid.density = \"continuity\" starts at rest; later: an unstable impact, which more viscosity or a smaller step cures), or the scene is not closed and the check should be off",
        100.0 * (now - start) / scale,
        100.0 * tolerance
    )]
    EnergyGain {
        /// Energy at the baseline, less what left the domain since (J).
        start: Real,
        /// Energy after this step (J).
        now: Real,
        /// The reference energy the tolerance is a fraction of (J).
        scale: Real,
        /// The allowed gain, a fraction of `scale`.
        tolerance: Real,
        /// Step number.
        step: u64,
        /// Simulated time at the end of the step (s).
        time: Real,
    },
    /// Particles left the domain with [`crate::checks::LeavingDomain::Fail`].
    #[error(
        "{count} particle(s) left the domain in step {step} (t = {time} s), the first {id} at {position:?}: enlarge the domain, close the tank, or set checks.leaving_domain = \"remove\" to remove and count them"
    )]
    LeftDomain {
        /// The first leaving particle in store order.
        id: ParticleId,
        /// Its position after advection (m).
        position: [Real; 3],
        /// How many left in this step.
        count: usize,
        /// Step number.
        step: u64,
        /// Simulated time at the end of the step (s).
        time: Real,
    },
    /// A fluid particle went deeper into a wall or obstacle than the wall-penetration check
    /// allows ([`crate::checks::RunChecks::wall_penetration`]).
    #[error(
        "particle {id} is {depth:.3e} m inside solid {solid} in step {step} (t = {time} s), more than the allowed {limit:.3e} m: the walls did not hold the fluid (too large a time step, too soft a fluid, or too fast an impact); use a smaller dt or CFL number, or a stiffer fluid"
    )]
    WallPenetration {
        /// The first such particle in store order.
        id: ParticleId,
        /// Its position after advection (m).
        position: [Real; 3],
        /// How deep it is inside the solid (m).
        depth: Real,
        /// The allowed depth (m).
        limit: Real,
        /// Index of the solid, in the order the scene (or the builder) gave them.
        solid: usize,
        /// Step number.
        step: u64,
        /// Simulated time at the end of the step (s).
        time: Real,
    },
}

impl StepError {
    /// The number of the step that failed.
    pub fn step(&self) -> u64 {
        match *self {
            StepError::NonFinite { step, .. }
            | StepError::CflViolation { step, .. }
            | StepError::Overcompressed { step, .. }
            | StepError::NonPositiveDensity { step, .. }
            | StepError::SupersonicParticle { step, .. }
            | StepError::UnknownMaterial { step, .. }
            | StepError::EnergyGain { step, .. }
            | StepError::LeftDomain { step, .. }
            | StepError::WallPenetration { step, .. } => step,
        }
    }
}
