//! The state after a failed step. `Simulation::step` documents: "On error the state is the
//! partially advanced one and must not be written out as a valid frame"; `error.rs` says a
//! failing step "leaves the state as it was after the last good step's output was taken, and
//! is never silently written out". What both promise, and these tests check: a failed step is
//! not counted and moves no clock; an error raised before advection (CFL, supersonic) leaves
//! the store bitwise unchanged and finite; and a caller that ignores an error and keeps
//! stepping gets the error again, never an `Ok` report over a non-finite store.

use super::{DamBreak, assert_finite_state, failed_step};
use sph_core::{KernelKind, Real, StepError, TimeStepping, Vec3};

/// A NaN velocity put into the store between steps: the next step fails with `NonFinite`
/// naming that step (the viscosity of its neighbours sees it), and so does every further try.
#[test]
fn injected_nan_is_reported_and_stays_reported() {
    let mut sim = DamBreak::build(DamBreak::params(10, KernelKind::default()));
    for _ in 0..5 {
        sim.step().unwrap();
    }
    sim.particles_mut().v[17] = Vec3::new(Real::NAN, 0.0, 0.0);
    for attempt in 0..3 {
        match sim.step() {
            Err(e @ StepError::NonFinite { .. }) => assert_eq!(failed_step(&e), 6, "{e}"),
            other => panic!("attempt {attempt}: expected NonFinite at step 6, got {other:?}"),
        }
        assert_eq!(sim.step_count(), 5);
    }
}

/// An extra force that writes a NaN into one particle's acceleration: the step fails with
/// `NonFinite` naming the acceleration and that particle (before, the largest magnitude
/// skipped the NaN, and the step reported the velocity it made instead).
#[test]
fn a_nan_acceleration_is_reported_as_the_acceleration() {
    struct NanForce;
    impl sph_core::Force for NanForce {
        fn name(&self) -> &'static str {
            "nan force"
        }
        fn apply(
            &mut self,
            _: &sph_core::StepContext<'_>,
            _: &mut sph_core::Particles,
            acc: &mut [Vec3],
        ) {
            acc[23].y = Real::NAN;
        }
    }
    let mut sim = DamBreak::build(DamBreak::params(10, KernelKind::default()));
    sim.step().unwrap();
    let id = sim.particles().id[23];
    sim.add_force(Box::new(NanForce));
    match sim.step() {
        Err(StepError::NonFinite {
            quantity, id: got, ..
        }) => {
            assert_eq!(quantity, "acceleration");
            assert_eq!(got, id);
        }
        other => panic!("expected NonFinite acceleration, got {other:?}"),
    }
}

/// A physical blow-up (fixed step at `C0 = 3`, limit out of the way, see `cfl_sweep`): the
/// error comes within 20 steps, and five more calls to `step` never return `Ok` with a
/// non-finite store, nor panic.
#[test]
fn blown_up_run_never_returns_ok_with_non_finite_state() {
    let mut p = DamBreak::params(10, KernelKind::default());
    p.time_stepping = TimeStepping::Fixed(3.0 * p.spacing / p.fluid.speed_of_sound);
    p.cfl_limit = 1000.0;
    let mut sim = DamBreak::build(p);
    let mut first = None;
    for _ in 0..20 {
        if let Err(e) = sim.step() {
            first = Some(e);
            break;
        }
    }
    let first = first.expect("C0 = 3 blows up within 20 steps");
    println!("first error: {first}");
    let good_steps = sim.step_count();
    assert_eq!(failed_step(&first), good_steps + 1);
    if matches!(first, StepError::SupersonicParticle { .. }) {
        // Raised before anything moved: the store is the last good step's.
        assert_finite_state(&sim, "after a SupersonicParticle error");
    }
    for attempt in 0..5 {
        match sim.step() {
            Ok(_) => {
                assert_finite_state(&sim, "an Ok step after an error");
            }
            Err(e) => {
                assert_eq!(
                    failed_step(&e),
                    sim.step_count() + 1,
                    "attempt {attempt}: {e}"
                );
            }
        }
    }
}

/// A CFL violation is raised before any pass runs: the store, time and step count are
/// bitwise those of the last good step.
#[test]
fn cfl_violation_leaves_the_state_untouched() {
    let mut p = DamBreak::params(10, KernelKind::default());
    p.time_stepping = TimeStepping::Fixed(2.0 * p.spacing / p.fluid.speed_of_sound);
    let mut sim = DamBreak::build(p);
    let (x, v, t) = (
        sim.particles().x.clone(),
        sim.particles().v.clone(),
        sim.time(),
    );
    assert!(matches!(
        sim.step(),
        Err(StepError::CflViolation { step: 1, .. })
    ));
    assert_eq!(sim.particles().x, x);
    assert_eq!(sim.particles().v, v);
    assert_eq!(sim.time(), t);
    assert_finite_state(&sim, "after a CFL violation");
}

/// A continuity density (`DensityMethod::CONTINUITY`) that falls through zero is reported as
/// `NonPositiveDensity`, naming the first such particle in store order, not carried on as a
/// negative density (whose pressure and `1 / rho` terms mean nothing). The top particle of
/// the column is given a density of `1e-6 rho0` and 1 m/s upwards, away from its
/// neighbours: the continuity equation (its volume `m / rho` in its neighbours' sums is then
/// a million times too large) drives it or a neighbour below zero within a step, which a
/// summation density (eq 4, always at least `m_i W(0)`) cannot do.
#[test]
fn collapsed_continuity_density_is_reported() {
    let mut p = DamBreak::params(10, KernelKind::default());
    p.density_method = sph_core::DensityMethod::CONTINUITY;
    let rho0 = p.fluid.rest_density;
    let mut sim = DamBreak::build(p);
    for _ in 0..5 {
        sim.step().unwrap();
    }
    let z = &sim.particles().x;
    let top = (0..z.len())
        .max_by(|&a, &b| z[a].z.total_cmp(&z[b].z))
        .unwrap();
    sim.particles_mut().density[top] = 1e-6 * rho0;
    sim.particles_mut().v[top] = Vec3::new(0.0, 0.0, 1.0);
    let e = sim.step().expect_err("a collapsed density fails the step");
    println!("{e}");
    let StepError::NonPositiveDensity {
        id, density, rest, ..
    } = e
    else {
        panic!("expected NonPositiveDensity, got {e:?}");
    };
    assert_eq!(failed_step(&e), 6, "{e}");
    assert_eq!(sim.step_count(), 5, "a failed step is not counted");
    let p = sim.particles();
    let first = p.density.iter().position(|&r| r <= 0.0);
    assert_eq!(first.map(|i| p.id[i]), Some(id), "the first in store order");
    assert!(density <= 0.0 && rest == rho0, "{density} {rest}");
    // Not written out as a flow: every step after it fails too.
    assert!(sim.step().is_err());
}
