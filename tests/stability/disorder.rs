//! Disorder: jittered initial positions, fluid inside a wall.

use super::{DamBreak, block, penetration, run_checked, total_energy};
use sph_core::{
    BuildError, DensityMethod, EnergyCheck, EnergyScale, KernelKind, Layer, LeavingDomain,
    NewParticle, Real, RunChecks, Simulation, StepError, Vec3,
};

/// The jittered dam break: every particle moved by up to 20 % of the spacing per axis
/// (seeded), with the solver's run checks `checks` and the density method `density`.
fn jittered(density: DensityMethod, checks: RunChecks) -> (Simulation, Real) {
    let mut p = DamBreak::params(10, KernelKind::default());
    p.density_method = density;
    let mut sim = DamBreak::builder(p).jitter(0.2, 7).build().unwrap();
    sim.set_checks(checks).unwrap();
    let e0 = total_energy(&sim);
    (sim, e0)
}

/// The energy check of the dam-break bound of `cfl_sweep::check_dam_break`: a gain of at most
/// 2 % of `M g H / 2`.
fn energy_bound(sim: &Simulation) -> EnergyCheck {
    let pe0 = sim.particles().total_mass() * super::G * DamBreak::H / 2.0;
    EnergyCheck {
        tolerance: 0.02,
        scale: EnergyScale::Joules(pe0),
    }
}

/// The jittered dam break on summation density (eq 4, the default) must stay within the
/// dam-break bounds of `cfl_sweep::check_dam_break` up to t = 0.15 s (energy margin 2 % of
/// `M g H / 2`: the jittered lattice starts with some elastic energy, which can only be
/// dissipated), or fail detectably.
///
/// It does not stay within them: summation density on the jittered lattice starts with
/// density errors of several per cent, whose pressure blows the column apart (unchecked, the
/// total energy rises by 132 % of `M g H / 2` by t = 0.15 s, speeds reach 5.6 m/s and 45
/// particles leave the domain). Asserted: the solver's energy check (`sph_core::checks`, set
/// to this bound) fails the run with `StepError::EnergyGain`, naming the step, before it is
/// over; and with `LeavingDomain::Fail` (energy check off) the first particle that leaves
/// fails the run with `StepError::LeftDomain`. The cure is the continuity density
/// ([`jittered_dam_break_on_continuity_density_stays_within_bounds`]).
#[test]
fn jittered_dam_break_on_summation_density_is_detected() {
    let (mut sim, _) = jittered(DensityMethod::Summation, RunChecks::default());
    let check = energy_bound(&sim);
    sim.set_checks(RunChecks {
        energy: Some(check),
        ..RunChecks::default()
    })
    .unwrap();
    let (stats, err) = run_checked(&mut sim, 0.15, 5_000, |_, _| {});
    println!("jittered, energy check: {stats:?}, t = {:.4} s", sim.time());
    let e = err.expect("the energy gain must be detected");
    println!("detected: {e}");
    assert!(matches!(e, StepError::EnergyGain { tolerance, .. } if tolerance == 0.02));

    let (mut sim, _) = jittered(
        DensityMethod::Summation,
        RunChecks {
            leaving_domain: LeavingDomain::Fail,
            ..RunChecks::default()
        },
    );
    let (stats, err) = run_checked(&mut sim, 0.15, 5_000, |_, _| {});
    println!(
        "jittered, leaving-domain check: {stats:?}, t = {:.4} s",
        sim.time()
    );
    let e = err.expect("particles leaving the domain must be reported");
    println!("detected: {e}");
    assert!(matches!(e, StepError::LeftDomain { count, .. } if count > 0));
    assert_eq!(stats.removed, 0, "nothing was removed silently before");
}

/// The jittered dam break on the continuity density (`DensityMethod::CONTINUITY`), whose
/// densities start at `rho0` whatever the lattice, so the jitter starts no pressure: it must
/// stay within the dam-break bounds of `cfl_sweep::check_dam_break` (energy margin 2 % of
/// `M g H / 2`) up to t = 0.15 s, with the solver's energy and leaving-domain checks on.
#[test]
fn jittered_dam_break_on_continuity_density_stays_within_bounds() {
    let (mut sim, e0) = jittered(DensityMethod::CONTINUITY, RunChecks::default());
    let check = energy_bound(&sim);
    sim.set_checks(RunChecks {
        energy: Some(check),
        leaving_domain: LeavingDomain::Fail,
        wall_penetration: Some(0.5),
    })
    .unwrap();
    let (stats, err) = run_checked(&mut sim, 0.15, 5_000, |_, _| {});
    let pe0 = check_scale(&check);
    println!(
        "jittered, continuity: {stats:?}; energy gain {:.3} % of M g H / 2",
        100.0 * (stats.max_energy - e0) / pe0
    );
    assert!(err.is_none(), "{}", err.unwrap());
    super::cfl_sweep::check_dam_break(&sim, &stats, e0, 0.02).unwrap();
}

fn check_scale(c: &EnergyCheck) -> Real {
    match c.scale {
        EnergyScale::Joules(j) => j,
        EnergyScale::Free => unreachable!("set in joules"),
    }
}

/// A fluid block reaching into the tank floor is refused by the builder, which names the
/// block, the solid and how many particles lie inside.
#[test]
fn fluid_inside_a_wall_is_refused_at_build() {
    let p = DamBreak::params(10, KernelKind::default());
    let s = p.spacing;
    let slab = p.domain.max.y;
    let err = DamBreak::builder(p)
        .fluid_block(block(
            Vec3::new(0.2, 0.0, -2.0 * s),
            Vec3::new(0.3, slab, 0.05),
        ))
        .build()
        .err()
        .expect("overlap must be refused");
    match err {
        BuildError::FluidOverlapsSolid {
            block,
            solid,
            count,
        } => {
            assert_eq!((block, solid), (1, 0));
            assert_eq!(count, 10 * 4 * 2, "two rows of 10 x 4 below the floor");
        }
        other => panic!("{other}"),
    }
}

/// A particle pushed into the tank floor after building (between the first and second wall
/// layers, 1 spacing below the face, under the column): it must be expelled into the fluid
/// or reported; here it must not leave the domain silently, nor the run go unstable. Bound:
/// within 0.1 s it is back above the floor face minus half a spacing, and the run stays
/// finite and error-free.
#[test]
fn particle_pushed_into_a_wall_is_expelled_or_reported() {
    let p = DamBreak::params(10, KernelKind::default());
    let s = p.spacing;
    let mut sim = DamBreak::build(p);
    let mass = sim.layers().mass[0];
    let id = sim.particles_mut().push(NewParticle {
        x: Vec3::new(0.05, 0.5 * s, -s),
        v: Vec3::ZERO,
        mass,
        layer: Layer::Large,
        material: 0,
        density: 1000.0,
    });
    let (tmin, tmax) = DamBreak::tank(sim.params());
    let (stats, err) = run_checked(&mut sim, 0.1, 5_000, |_, _| {});
    let p = sim.particles();
    let at = p.index_of(id).map(|i| p.x[i]);
    println!("pushed: {stats:?}, err {err:?}, particle now at {at:?}");
    if let Some(e) = err {
        // Reported: fine, as long as it names the step (checked by run_checked).
        println!("reported: {e}");
        return;
    }
    assert_eq!(
        stats.removed, 0,
        "the particle (or another) left the domain silently"
    );
    let x = at.expect("still present");
    assert!(x.z > -0.5 * s, "still inside the wall at {x:?}");
    assert!(penetration(&sim, tmin, tmax, true) < 0.5 * s);
}

/// The same particle pushed one spacing into the floor, with the wall-penetration check on at
/// the CLI's default (half a spacing, where the first wall layer sits): the first step fails
/// with `StepError::WallPenetration` naming that particle, the tank, and a depth of about one
/// spacing; a particle at the face (a quarter spacing in) passes.
#[test]
fn particle_inside_a_wall_is_reported_by_the_penetration_check() {
    for (depth, caught) in [(1.0, true), (0.25, false)] {
        let mut p = DamBreak::params(10, KernelKind::default());
        // Out of the way: a particle among the wall particles is over-compressed too.
        p.max_compression = 10.0;
        let s = p.spacing;
        let mut sim = DamBreak::build(p);
        let mass = sim.layers().mass[0];
        let id = sim.particles_mut().push(NewParticle {
            x: Vec3::new(0.05, 0.5 * s, -depth * s),
            v: Vec3::ZERO,
            mass,
            layer: Layer::Large,
            material: 0,
            density: 1000.0,
        });
        sim.set_checks(RunChecks {
            wall_penetration: Some(0.5),
            ..RunChecks::default()
        })
        .unwrap();
        match sim.step() {
            Err(e @ StepError::WallPenetration { .. }) if caught => {
                println!("reported: {e}");
                let StepError::WallPenetration {
                    id: got,
                    depth: d,
                    limit,
                    solid,
                    step,
                    ..
                } = e
                else {
                    unreachable!()
                };
                assert_eq!((got, solid, step), (id, 0, 1));
                assert!((limit - 0.5 * s).abs() < 1e-12);
                assert!((d - s).abs() < 0.1 * s, "depth {d} m, spacing {s} m");
            }
            Ok(_) if !caught => {}
            other => panic!("pushed {depth} spacings into the floor: {other:?}"),
        }
    }
    let p = DamBreak::params(10, KernelKind::default());
    let mut sim = DamBreak::build(p);
    let bad = sim.set_checks(RunChecks {
        wall_penetration: Some(-1.0),
        ..RunChecks::default()
    });
    assert_eq!(bad.unwrap_err().field, "checks.wall_penetration");
}
