//! Stability stress suite (issue #6): every case ends either in a run that stays within the
//! bounds stated in its doc comment, or in a detected failure (`Err(StepError::..)` naming the
//! step) within a bounded number of steps. No case may hang, and no step that returned `Ok`
//! may leave a non-finite value in the particle store.
//!
//! Shared here: the scenes, a run loop that checks the store after every step, and the
//! physical measures the bounds are stated in (mechanical energy, wall penetration).

mod cfl_sweep;
mod disorder;
mod extreme;
mod failed_step;
mod impact;
mod long_run;
mod refinement_storm;

use sph_core::{
    Domain, FluidBlock, KernelKind, Layer, Real, SimParams, Simulation, SimulationBuilder, Solid,
    StepError, StepReport, Vec3,
};

/// Standard gravity (m/s^2), the default of [`SimParams::new`].
pub const G: Real = 9.81;

/// Panics unless every position, velocity, density and pressure in the store is finite.
pub fn assert_finite_state(sim: &Simulation, what: &str) {
    let p = sim.particles();
    for i in 0..p.len() {
        assert!(
            p.x[i].is_finite()
                && p.v[i].is_finite()
                && p.density[i].is_finite()
                && p.pressure[i].is_finite(),
            "{what}: particle {:?} holds a non-finite value after step {} \
             (x {:?}, v {:?}, rho {}, p {})",
            p.id[i],
            sim.step_count(),
            p.x[i],
            p.v[i],
            p.density[i],
            p.pressure[i]
        );
    }
}

/// Kinetic, gravitational and elastic energy: what a dissipative fluid can only lose (J);
/// the quantity the solver's energy check monitors ([`sph_core::energy`]).
pub fn total_energy(sim: &Simulation) -> Real {
    sim.energy().total()
}

/// Elastic energy stored by Tait's equation (eq 13) in the compressed particles (J).
pub fn elastic_energy(sim: &Simulation) -> Real {
    sim.energy().elastic
}

/// Largest distance by which a fluid particle lies outside the box `[min, max]` on the
/// non-periodic axes (0 when all are inside): the deepest `Solid::depth` of that tank.
/// `open_top` ignores the +z face.
pub fn penetration(sim: &Simulation, min: Vec3, max: Vec3, open_top: bool) -> Real {
    let tank = Solid::Tank { min, max, open_top };
    let periodic = sim.params().domain.periodic;
    sim.particles()
        .x
        .iter()
        .map(|&x| tank.depth(x, periodic))
        .fold(0.0, Real::max)
}

/// Extremes of a run, from the step reports.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunStats {
    /// Steps taken.
    pub steps: u64,
    /// Largest `StepReport::max_speed` (m/s).
    pub max_speed: Real,
    /// Largest `StepReport::mean_density_error`.
    pub max_mean_density_error: Real,
    /// Largest `StepReport::max_compression`.
    pub max_compression: Real,
    /// Particles removed by the domain check.
    pub removed: usize,
    /// Largest [`total_energy`] seen after a step (J).
    pub max_energy: Real,
}

impl RunStats {
    fn record(&mut self, r: &StepReport, energy: Real) {
        self.steps = r.step;
        self.max_speed = self.max_speed.max(r.max_speed);
        self.max_mean_density_error = self.max_mean_density_error.max(r.mean_density_error);
        self.max_compression = self.max_compression.max(r.max_compression);
        self.removed += r.removed;
        self.max_energy = self.max_energy.max(energy);
    }
}

/// Steps until the simulated time reaches `t_end` or `max_steps` steps are taken, checking
/// after every `Ok` step that the store is finite and that the report names the right step;
/// `each` sees every report. Returns the stats so far and the first error, if any.
pub fn run_checked(
    sim: &mut Simulation,
    t_end: Real,
    max_steps: u64,
    mut each: impl FnMut(&Simulation, &StepReport),
) -> (RunStats, Option<StepError>) {
    let mut stats = RunStats {
        max_energy: total_energy(sim),
        ..RunStats::default()
    };
    let start = sim.step_count();
    while sim.time() < t_end - 1e-12 && sim.step_count() - start < max_steps {
        let before = sim.step_count();
        match sim.step() {
            Ok(r) => {
                assert_eq!(r.step, before + 1, "report names the step just taken");
                assert_finite_state(sim, "after an Ok step");
                stats.record(&r, total_energy(sim));
                each(sim, &r);
            }
            Err(e) => {
                assert_eq!(
                    failed_step(&e),
                    before + 1,
                    "the error names the failing step: {e}"
                );
                assert_eq!(sim.step_count(), before, "a failed step is not counted");
                return (stats, Some(e));
            }
        }
    }
    (stats, None)
}

/// The step number an error names.
pub fn failed_step(e: &StepError) -> u64 {
    e.step()
}

/// A fluid block of Large particles at rest.
pub fn block(min: Vec3, max: Vec3) -> FluidBlock {
    FluidBlock {
        min,
        max,
        layer: Layer::Large,
        velocity: Vec3::ZERO,
        material: 0,
    }
}

/// The small dam break of the suite, after Martin & Moyce (1952) `n^2 = 2`: a column `A` wide
/// and `2A` high at the left wall of an open tank `4A` long, as a slab 4 spacings thick,
/// periodic in y. `c0 = 10 sqrt(2 g H)` (SPEC §1).
pub struct DamBreak;

impl DamBreak {
    /// Column width (m).
    pub const A: Real = 0.1;
    /// Column height `H = 2A` (m).
    pub const H: Real = 2.0 * Self::A;
    /// Tank length (m).
    pub const L: Real = 4.0 * Self::A;

    /// Free-fall speed from the column top, `sqrt(2 g H)` (m/s).
    pub fn v_ref() -> Real {
        (2.0 * G * Self::H).sqrt()
    }

    /// Parameters with `across` particles across the column width.
    pub fn params(across: usize, kernel: KernelKind) -> SimParams {
        let s = Self::A / across as Real;
        let slab = 4.0 * s;
        let wall = 3.0 * s;
        let domain = Domain::new(
            Vec3::new(-wall, 0.0, -wall),
            Vec3::new(Self::L + wall, slab, 3.0 * Self::A),
        )
        .with_periodic([false, true, false]);
        let mut p = SimParams::new(domain, s);
        p.kernel = kernel;
        p.fluid.speed_of_sound = 10.0 * Self::v_ref();
        p.fluid.viscosity = 1e-3;
        p.fluid.artificial_viscosity = 0.02;
        p
    }

    /// Inner box of the tank.
    pub fn tank(p: &SimParams) -> (Vec3, Vec3) {
        (
            Vec3::ZERO,
            Vec3::new(Self::L, p.domain.max.y, 2.5 * Self::A),
        )
    }

    /// The builder for `p` (column and tank), before `build`.
    pub fn builder(p: SimParams) -> SimulationBuilder {
        let slab = p.domain.max.y;
        let (min, max) = Self::tank(&p);
        SimulationBuilder::new(p)
            .fluid_block(block(Vec3::ZERO, Vec3::new(Self::A, slab, Self::H)))
            .solid(Solid::Tank {
                min,
                max,
                open_top: true,
            })
    }

    /// Builds the scene.
    pub fn build(p: SimParams) -> Simulation {
        Self::builder(p).build().expect("dam break builds")
    }
}
