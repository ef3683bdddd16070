//! Issue #5, air resistance (the paper's §5, Algorithm 3): particles moving out through the
//! surface lose exactly `l (1 - exp(-c_air dt))` of their outward normal speed in one step;
//! inward-moving and interior particles are untouched; a splash with `c_air > 0` throws fewer
//! particles above a given height.
mod common;
use common::*;
use sph_core::{
    AirResistancePass, Domain, FluidBlock, Layer, Real, SimParams, Simulation, SimulationBuilder,
    Solid, SurfaceTensionConfig, SurfaceTensionModel, TimeStepping, Vec3,
};

fn with_velocity_field(c_air: Real) -> Simulation {
    let mut params = zero_g_params(1.0, 0.1, 10.0);
    params.time_stepping = TimeStepping::Fixed(2e-3);
    let mut sim = cube(params, 3);
    // A velocity field with outward, inward and tangential parts at the surface.
    for (x, v) in sim
        .particles_mut()
        .x
        .clone()
        .iter()
        .zip(sim.particles_mut().v.iter_mut())
    {
        *v = Vec3::new(x.x, -0.5 * x.y, 0.3 * x.z + 0.2 * x.x);
    }
    SurfaceTensionConfig {
        sigma: 0.0,
        threshold: 0.5,
        air_resistance: c_air,
        model: SurfaceTensionModel::Mueller2003,
    }
    .install(&mut sim)
    .unwrap();
    sim
}

#[test]
fn one_step_slows_exactly_the_outward_surface_particles() {
    let c_air = 40.0;
    let mut with = with_velocity_field(c_air);
    let mut without = with_velocity_field(0.0);
    let dt = with.step().unwrap().dt;
    without.step().unwrap();
    let (pa, pb) = (with.particles(), without.particles());
    let cols = sph_core::surface_tension::ColourColumns::register(&mut pa.clone());
    let (mut slowed, mut inward, mut interior) = (0, 0, 0);
    for i in 0..pa.len() {
        assert_eq!(pa.id[i], pb.id[i]);
        // Same forces in both runs: `without` holds v after v += dt a.
        let v = pb.v[i];
        match cols.outward_normal(pa, i) {
            Some(d) if d.dot(v) > 0.0 => {
                let l = d.dot(v);
                let expected = v - d * (l * (1.0 - (-c_air * dt).exp()));
                assert!(
                    (pa.v[i] - expected).length() <= 1e-14 * v.length(),
                    "particle {i}: {} vs {expected}",
                    pa.v[i]
                );
                // The normal component decayed by exp(-c_air dt), the tangential one not.
                let l_after = d.dot(pa.v[i]);
                assert!((l_after - l * (-c_air * dt).exp()).abs() < 1e-14 * l.abs().max(1.0));
                slowed += 1;
            }
            Some(_) => {
                assert_eq!(pa.v[i], v, "inward-moving surface particle {i} changed");
                inward += 1;
            }
            None => {
                assert_eq!(pa.v[i], v, "interior particle {i} changed");
                interior += 1;
            }
        }
    }
    println!("slowed {slowed}, inward surface {inward}, interior {interior}");
    assert!(slowed > 20 && inward > 20 && interior > 0);
    // First order in c_air dt it is the explicit force -c_air l d.
    let d = Vec3::Z;
    let v = Vec3::new(0.3, 0.0, 2.0);
    let dv = AirResistancePass::delta_v(1e-3, 1e-3, d, v);
    assert!((dv.z + 1e-6 * 2.0).abs() < 1e-12 && dv.x == 0.0);
    assert_eq!(AirResistancePass::delta_v(5.0, 1e-3, d, -v), Vec3::ZERO);
}

/// A dam break (water column 0.05 x 0.05 x 0.10 m, s = 6.25 mm, 1024 particles) runs up the
/// far wall of a 0.2 m tank; counts the distinct particles that ever rise above 0.12 m.
fn splash_count(c_air: Real) -> usize {
    let s = 0.00625;
    let mut params = SimParams::new(
        Domain::new(Vec3::new(-0.03, -0.03, -0.03), Vec3::new(0.23, 0.08, 0.4)),
        s,
    );
    // c0 = 10 sqrt(g H) for the 0.1 m column (the usual weakly compressible choice).
    params.fluid.speed_of_sound = 10.0 * (9.81_f64 * 0.1).sqrt();
    let mut sim = SimulationBuilder::new(params)
        .fluid_block(FluidBlock {
            min: Vec3::ZERO,
            max: Vec3::new(0.05, 0.05, 0.1),
            layer: Layer::Large,
            velocity: Vec3::ZERO,
            material: 0,
        })
        .solid(Solid::Tank {
            min: Vec3::ZERO,
            max: Vec3::new(0.2, 0.05, 0.3),
            open_top: true,
        })
        .build()
        .unwrap();
    SurfaceTensionConfig {
        sigma: 0.0,
        threshold: 0.5,
        air_resistance: c_air,
        model: SurfaceTensionModel::Mueller2003,
    }
    .install(&mut sim)
    .unwrap();
    let mut above = std::collections::BTreeSet::new();
    while sim.time() < 0.3 {
        sim.step().unwrap();
        let p = sim.particles();
        for i in 0..p.len() {
            if p.x[i].z > 0.12 {
                above.insert(p.id[i]);
            }
        }
    }
    above.len()
}

#[test]
fn splash_with_air_resistance_throws_fewer_particles_high() {
    let without = splash_count(0.0);
    let with = splash_count(20.0);
    println!("particles ever above 0.12 m: c_air = 0: {without}, c_air = 20 1/s: {with}");
    assert!(without > 0, "the splash must reach the height at all");
    assert!(with < without, "{with} >= {without}");
}
