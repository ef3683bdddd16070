//! Violent impacts: two blocks meeting head-on at 20 m/s each, and a column dropped from 1 m
//! onto a thin layer. Both use `c0 = 10 v_max` (SPEC §1) and adaptive steps.

use super::{RunStats, block, elastic_energy, penetration, run_checked, total_energy};
use sph_core::{
    BoundaryModel, Domain, EnergyCheck, EnergyScale, FluidBlock, Layer, LeavingDomain,
    NegativePressure, Real, RunChecks, SimParams, SimulationBuilder, Solid, StepError, Vec3,
};

/// Two 8 x 8 x 8 blocks (spacing 1 cm) in zero gravity, moving at +-20 m/s towards each other
/// across a gap of two spacings, in an open box; run 8 ms (the blocks meet after 0.5 ms; the
/// sheet they squeeze out, measured at up to 2 v, travels ~0.35 m). `c0 = 200 m/s`. Bounds:
/// - linear momentum stays zero to round-off (`|P| < 1e-9 M v`): the pair forces are
///   antisymmetric and nothing external acts;
/// - total energy (kinetic + Tait elastic) never rises by more than 2 % of the initial
///   kinetic energy: only dissipation acts (no gravity, no walls);
/// - compression below twice the acoustic (water-hammer) estimate `dv / c0 = 0.1` of each
///   block being stopped from 20 m/s (see `cfl_sweep::check_dam_break`);
/// - speed below `c0 / 2` (the weakly compressible limit, see `cfl_sweep::check_dam_break`);
/// - no particle leaves the 1.2 m box.
#[test]
fn two_blocks_collide_at_20_m_s() {
    let s = 0.01;
    let v = 20.0;
    let mut p = SimParams::new(Domain::new(Vec3::splat(-0.6), Vec3::splat(0.6)), s);
    p.gravity = Vec3::ZERO;
    p.fluid.speed_of_sound = 10.0 * v;
    p.fluid.negative_pressure = NegativePressure::Clamp;
    let a = 8.0 * s;
    let gap = 2.0 * s;
    let left = FluidBlock {
        velocity: Vec3::new(v, 0.0, 0.0),
        ..block(
            Vec3::new(-gap / 2.0 - a, -a / 2.0, -a / 2.0),
            Vec3::new(-gap / 2.0, a / 2.0, a / 2.0),
        )
    };
    let right = FluidBlock {
        velocity: Vec3::new(-v, 0.0, 0.0),
        ..block(
            Vec3::new(gap / 2.0, -a / 2.0, -a / 2.0),
            Vec3::new(gap / 2.0 + a, a / 2.0, a / 2.0),
        )
    };
    let mut sim = SimulationBuilder::new(p)
        .fluid_block(left)
        .fluid_block(right)
        .build()
        .unwrap();
    let m = sim.particles().total_mass();
    let ke0 = sim.particles().kinetic_energy();
    let e0 = total_energy(&sim);
    let mut max_p: Real = 0.0;
    let (stats, err) = run_checked(&mut sim, 0.008, 5_000, |sim, _| {
        max_p = max_p.max(sim.particles().total_momentum().length());
    });
    println!(
        "blocks: {stats:?}, max |P| {max_p:.3e}, energy {:+.3} % of KE0, elastic now {:.3e} J",
        100.0 * (stats.max_energy - e0) / ke0,
        elastic_energy(&sim)
    );
    assert!(err.is_none(), "impact must run stably: {err:?}");
    assert!(max_p < 1e-9 * m * v, "momentum {max_p}");
    assert_impact_bounds(&stats, e0, ke0, 0.02, v);
    // The blocks did meet: the fluid was compressed well beyond lattice noise.
    assert!(stats.max_compression > 0.02, "no impact happened");
}

/// A column 10 cm wide and 10 cm high dropped from 1 m onto a layer two spacings (2 cm)
/// deep, in a slab tank periodic in y. The free fall itself is trivial for SPH (a rigid
/// motion), so the column starts one spacing above the layer with the speed of a 1 m fall,
/// `v = sqrt(2 g 1 m) = 4.43 m/s`, and `c0 = 10 v`; run 0.12 s after impact. Bounds:
/// - total energy (kinetic + potential + elastic) never rises above its start by more than
///   2 % of the impact kinetic energy (walls do no work, viscosity dissipates). Holds for the
///   Akinci 2012 walls (measured: no rise at all).
///
///   The default Adami 2012 walls *create* energy in the impact: +7.2 % of KE0 with this
///   2-spacing layer (+1.6 % with a 6-spacing one, so it is the wall, not the fluid; Akinci:
///   0 % in both). Asserted: with the solver's energy check at the bound (2 % of KE0,
///   `sph_core::checks::EnergyCheck`) the Adami run fails with `StepError::EnergyGain` during
///   the impact instead of going on unreported; the Akinci run, with the same check on,
///   completes within every bound.
/// - compression below twice the water-hammer estimate `v / c0 = 0.1`;
/// - speed below `c0 / 2`; no particle leaves the domain or is more than half a spacing
///   through a wall.
#[test]
fn column_dropped_from_1_m_onto_thin_layer() {
    let (stats, err) = drop_column(BoundaryModel::Akinci2012);
    assert!(err.is_none(), "drop must run stably: {err:?}");
    assert!(stats.max_compression > 0.02, "no impact happened");
    let (stats, err) = drop_column(BoundaryModel::Adami2012);
    match err {
        Some(e @ StepError::EnergyGain { .. }) => {
            println!("Adami 2012 walls, detected: {e}");
            assert!(stats.max_compression > 0.02, "detected during the impact");
        }
        other => panic!("the Adami walls' energy gain must be detected: {other:?}"),
    }
}

/// The drop with the walls of `model` and the energy check at 2 % of the impact's kinetic
/// energy; asserts the bounds on every step that returned `Ok`, returns the stats and the
/// error that ended the run, if any.
fn drop_column(model: BoundaryModel) -> (RunStats, Option<StepError>) {
    const ENERGY_MARGIN: Real = 0.02;
    let s = 0.01;
    let v = (2.0 * super::G * 1.0).sqrt();
    let (w, slab) = (0.5, 4.0 * s);
    let wall = 3.0 * s;
    let domain = Domain::new(Vec3::new(-wall, 0.0, -wall), Vec3::new(w + wall, slab, 1.2))
        .with_periodic([false, true, false]);
    let mut p = SimParams::new(domain, s);
    p.fluid.speed_of_sound = 10.0 * v;
    p.fluid.viscosity = 1e-3;
    p.boundary_model = model;
    let (tmin, tmax) = (Vec3::ZERO, Vec3::new(w, slab, 1.1));
    let layer = 2.0 * s;
    let column = FluidBlock {
        velocity: Vec3::new(0.0, 0.0, -v),
        layer: Layer::Large,
        ..block(
            Vec3::new(0.2, 0.0, layer + s),
            Vec3::new(0.3, slab, layer + s + 0.1),
        )
    };
    let mut sim = SimulationBuilder::new(p)
        .fluid_block(block(Vec3::ZERO, Vec3::new(w, slab, layer)))
        .fluid_block(column)
        .solid(Solid::Tank {
            min: tmin,
            max: tmax,
            open_top: true,
        })
        .build()
        .unwrap();
    let ke0 = sim.particles().kinetic_energy();
    let e0 = total_energy(&sim);
    sim.set_checks(RunChecks {
        energy: Some(EnergyCheck {
            tolerance: ENERGY_MARGIN,
            scale: EnergyScale::Joules(ke0),
        }),
        leaving_domain: LeavingDomain::Fail,
        wall_penetration: Some(0.5),
    })
    .unwrap();
    let mut max_pen: Real = 0.0;
    let (stats, err): (RunStats, _) = run_checked(&mut sim, 0.12, 20_000, |sim, _| {
        max_pen = max_pen.max(penetration(sim, tmin, tmax, true));
    });
    println!(
        "drop ({model:?}): {} particles, {stats:?}, energy {:+.3} % of KE0, penetration {max_pen:.4}",
        sim.particles().len(),
        100.0 * (stats.max_energy - e0) / ke0
    );
    assert_impact_bounds(&stats, e0, ke0, ENERGY_MARGIN, v);
    assert!(max_pen < 0.5 * s, "penetration {max_pen}");
    (stats, err)
}

/// The bounds every impact keeps: total energy at most its start plus `margin` of the impact's
/// kinetic energy, compression below 20 %, speeds below half of c0 = 10 v, no particle lost.
fn assert_impact_bounds(stats: &RunStats, e0: f64, ke0: f64, margin: f64, v: f64) {
    assert!(
        stats.max_energy <= e0 + margin * ke0,
        "energy rose by {:.3} % of KE0",
        100.0 * (stats.max_energy - e0) / ke0
    );
    assert!(
        stats.max_compression < 0.2,
        "compression {}",
        stats.max_compression
    );
    assert!(
        stats.max_speed < 0.5 * 10.0 * v,
        "speed {}",
        stats.max_speed
    );
    assert_eq!(stats.removed, 0);
}
