//! Extreme parameters (issue #6): viscosity 0 and 1e3 Pa s, stiffness (`c0`) x0.01 and x100,
//! on the small dam break [`DamBreak`] (10 particles across the column, cubic spline) with
//! the default CFL-adaptive step (`lambda = 0.4`, which also takes the viscous limit
//! `0.125 h^2 / nu` and the body-force limit).
//!
//! Each run must end either stable within the dam-break bounds of
//! [`check_dam_break`](super::cfl_sweep::check_dam_break) (energy may only fall, speed below
//! `c0 / 2`, compression below the water-hammer estimate, no particle lost or through a wall)
//! checked after every step, or in a detected `StepError` that names its step
//! ([`run_checked`]). Never an undetected blow-up, never a non-finite value after an `Ok`
//! step.

use super::cfl_sweep::check_dam_break;
use super::{DamBreak, RunStats, run_checked, total_energy};
use sph_core::{
    EnergyCheck, EnergyScale, KernelKind, Real, RunChecks, SimParams, Simulation, StepError,
};

/// Particles across the column.
const ACROSS: usize = 10;
/// Energy margin of [`check_dam_break`]: 2 % of `M g H / 2` (the cubic spline's, see
/// `cfl_sweep::energy_margin`).
const ENERGY_MARGIN: Real = 0.02;

/// How an extreme run ended.
#[derive(Debug)]
enum Outcome {
    /// Ran to the end within every bound.
    Stable(RunStats),
    /// A detected failure: the error, and the step at which a bound was first broken, if any.
    Detected(StepError, Option<u64>),
}

/// Runs `p` to `t_end` with the energy margin `energy_margin`; panics on an undetected bound
/// violation.
fn run(what: &str, p: SimParams, t_end: Real, energy_margin: Real) -> Outcome {
    run_with(what, p, t_end, energy_margin, |_| {})
}

/// [`run`] with `setup` applied to the built simulation (e.g. its run checks).
fn run_with(
    what: &str,
    p: SimParams,
    t_end: Real,
    energy_margin: Real,
    setup: impl FnOnce(&mut Simulation),
) -> Outcome {
    let mut sim = DamBreak::build(p);
    setup(&mut sim);
    let e0 = total_energy(&sim);
    let mut seen = RunStats::default();
    let mut violation: Option<(u64, String)> = None;
    let (stats, err) = run_checked(&mut sim, t_end, 200_000, |sim, r| {
        seen.steps = r.step;
        seen.max_speed = seen.max_speed.max(r.max_speed);
        seen.max_compression = seen.max_compression.max(r.max_compression);
        seen.removed += r.removed;
        seen.max_energy = seen.max_energy.max(total_energy(sim));
        if violation.is_none()
            && let Err(why) = check_dam_break(sim, &seen, e0, energy_margin)
        {
            violation = Some((r.step, why));
        }
    });
    let outcome = match (err, violation) {
        (Some(e), v) => Outcome::Detected(e, v.map(|v| v.0)),
        (None, Some((step, why))) => {
            panic!("{what}: undetected blow-up: from step {step}: {why}")
        }
        (None, None) => Outcome::Stable(stats),
    };
    let pe0 = sim.particles().total_mass() * super::G * DamBreak::H / 2.0;
    println!(
        "{what}: {outcome:?} (t = {:.4} s of {t_end} s); largest energy gain {:.3} % of M g H / 2",
        sim.time(),
        100.0 * (seen.max_energy - e0) / pe0
    );
    outcome
}

fn params() -> SimParams {
    DamBreak::params(ACROSS, KernelKind::CubicSpline)
}

/// Inviscid (`mu = 0`, artificial viscosity 0): nothing damps, but nothing may gain energy;
/// run through the impact on the far wall (0.25 s).
///
/// It does gain: without any viscosity the total energy first exceeds the 2 % margin
/// ([`ENERGY_MARGIN`]) at the far-wall impact (step ~720) and gains 16.3 % of `M g H / 2` by
/// 0.25 s, with a largest speed of 4.6 m/s (2.3 `sqrt(2 g H)`) and a mean density error up to
/// 11 % (with the default artificial viscosity 0.02 the same scene gains at most 0.01 %,
/// `cfl_sweep`). Asserted: with the solver's energy check at that margin
/// (`sph_core::checks::EnergyCheck`, tolerance 2 % of `M g H / 2`) the run fails with
/// `StepError::EnergyGain` at the step where the margin is first broken (no step that
/// returned `Ok` broke any bound of `check_dam_break`), so the gain no longer goes undetected.
#[test]
fn zero_viscosity_is_stable_or_detected() {
    let mut p = params();
    p.fluid.viscosity = 0.0;
    p.fluid.artificial_viscosity = 0.0;
    let with_check = |sim: &mut Simulation| {
        let pe0 = sim.particles().total_mass() * super::G * DamBreak::H / 2.0;
        let energy = Some(EnergyCheck {
            tolerance: ENERGY_MARGIN,
            scale: EnergyScale::Joules(pe0),
        });
        sim.set_checks(RunChecks {
            energy,
            ..RunChecks::default()
        })
        .unwrap();
    };
    match run_with("viscosity 0", p, 0.25, ENERGY_MARGIN, with_check) {
        Outcome::Detected(e @ StepError::EnergyGain { .. }, first_broken) => {
            println!("detected: {e}");
            assert_eq!(
                first_broken, None,
                "no step that returned Ok broke a bound: the check fails the first that does"
            );
        }
        other => panic!("the inviscid energy gain must be detected as EnergyGain: {other:?}"),
    }
}

/// `mu = 1e3 Pa s` (`nu = 1 m^2/s`, a million times water's): the viscous limit
/// `0.125 h^2 / nu` (5e-5 s) sets the step; the column must slump as a stable blob or fail
/// detectably. 0.03 s (about 2,400 steps).
#[test]
fn huge_viscosity_is_stable_with_adaptive_dt() {
    let mut p = params();
    p.fluid.viscosity = 1e3;
    match run("viscosity 1e3", p, 0.03, ENERGY_MARGIN) {
        Outcome::Stable(s) => assert!(s.steps > 1000, "the viscous limit sets dt"),
        Outcome::Detected(e, _) => println!("detected: {e}"),
    }
}

/// `c0 x 0.01` (0.2 m/s, below the free-fall speed 2 m/s): the weakly compressible model does
/// not hold (Ma > 1); the column must be caught over-compressing or supersonic, or stay
/// within the bounds.
#[test]
fn soft_fluid_is_detected() {
    let mut p = params();
    p.fluid.speed_of_sound *= 0.01;
    match run("c0 x 0.01", p, 0.25, ENERGY_MARGIN) {
        Outcome::Stable(s) => assert!(s.steps > 0),
        Outcome::Detected(e, v) => {
            println!("detected: {e}; first bound broken at step {v:?}");
            assert!(matches!(
                e,
                StepError::Overcompressed { .. } | StepError::SupersonicParticle { .. }
            ));
        }
    }
}

/// `c0 x 100` (2,000 m/s): the CFL step shrinks 100-fold (2e-6 s); 0.01 s (about 5,000
/// steps) of the collapse, which must stay within the bounds.
#[test]
fn stiff_fluid_is_stable_with_adaptive_dt() {
    let mut p = params();
    p.fluid.speed_of_sound *= 100.0;
    match run("c0 x 100", p, 0.01, ENERGY_MARGIN) {
        Outcome::Stable(s) => assert!(s.steps > 1000, "the CFL limit sets dt"),
        Outcome::Detected(e, _) => println!("detected: {e}"),
    }
}
