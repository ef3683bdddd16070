//! Refinement at a material interface (issue #8; `sph_wavelet::criterion::interface`): two
//! fluids at rest, so the velocity's wavelet energy (eqs 9-11) sees nothing and the distance to
//! a free surface (Algorithm 1) has no surface to measure from; only the wavelet transform of
//! the material indicator can find the interface. The particles within two spacings of it are
//! refined, the bulk of each layer stays coarse, and particles of different materials never
//! merge. The paper's claim (abstract, §6): the hybrid criterion "identifies fine-detailed
//! interfaces between different materials anywhere within the fluid".

use sph_core::{
    Domain, FluidBlock, KernelKind, Layer, Material, Real, SimParams, Simulation,
    SimulationBuilder, Vec3,
};
use sph_wavelet::InterfaceThresholds;
use sph_wavelet::criterion::INTERFACE_COLUMN;
use sph_wavelet::refine::{AdaptivityConfig, EnergyThreshold, install};

const S: Real = 0.02;
const HEIGHT: Real = 0.4;

/// A box periodic on every axis, the lower half heavy (1000 kg/m^3) and the upper half light
/// (500), at rest without gravity: interfaces at `z = 0.2` and `z = 0 = 0.4`; continuity
/// density.
fn layered_box() -> Simulation {
    let (lx, ly) = (0.3, 6.0 * S);
    let domain =
        Domain::new(Vec3::ZERO, Vec3::new(lx, ly, HEIGHT)).with_periodic([true, true, true]);
    let mut p = SimParams::new(domain, S);
    p.kernel = KernelKind::WendlandC2;
    p.support_factor = 3.0;
    p.gravity = Vec3::ZERO;
    p.fluid.speed_of_sound = 10.0;
    p.fluid.rest_density = 1000.0;
    // The CLI's density for adaptive and multi-fluid scenes. `MF_DENSITY=summation`: the
    // number-density summation, whose density every split jolts (measured: the still box
    // moves at up to 1.04 m/s, 10 % of c0, after 60 steps; continuity: 0).
    if std::env::var("MF_DENSITY").as_deref() != Ok("summation") {
        p.density_method = sph_core::DensityMethod::CONTINUITY;
    }
    let fluid = |name: &str, rest_density| Material {
        name: name.into(),
        rest_density,
        viscosity: 0.0,
        surface_tension: 0.0,
        colour: [0, 0, 0],
    };
    p.materials = vec![fluid("heavy", 1000.0), fluid("light", 500.0)];
    let block = |z0: Real, z1: Real, material| FluidBlock {
        min: Vec3::new(0.0, 0.0, z0),
        max: Vec3::new(lx, ly, z1),
        layer: Layer::Large,
        velocity: Vec3::ZERO,
        material,
    };
    SimulationBuilder::new(p)
        .fluid_block(block(0.0, 0.5 * HEIGHT, 0))
        .fluid_block(block(0.5 * HEIGHT, HEIGHT, 1))
        .build()
        .unwrap()
}

/// Only the interface criterion can fire: energy thresholds no still fluid reaches, no
/// distance refinement.
fn interface_only() -> AdaptivityConfig {
    AdaptivityConfig {
        energy_split: EnergyThreshold::Absolute(1e9),
        energy_merge: EnergyThreshold::Absolute(1e8),
        dist_split: 0.0,
        dist_merge: 1e-9,
        interface: Some(InterfaceThresholds::default()),
        ..AdaptivityConfig::default()
    }
}

/// Distance of height `z` from the nearest interface (`z = 0.2`, or `0 = 0.4` periodic).
fn from_interface(z: Real) -> Real {
    let z = z.rem_euclid(HEIGHT);
    (z - 0.5 * HEIGHT).abs().min(z).min(HEIGHT - z)
}

#[test]
fn interface_is_refined_and_bulk_stays_coarse() {
    let mut sim = layered_box();
    install(&mut sim, interface_only()).unwrap();
    let m0 = [0u16, 1].map(|k| {
        let p = sim.particles();
        (0..p.len())
            .filter(|&i| p.material[i] == k)
            .map(|i| p.mass[i])
            .sum::<Real>()
    });
    // Twice the blend (20 steps) and the minimum age (20): every split has completed.
    let (mut splits, mut merges) = (0, 0);
    for _ in 0..60 {
        let r = sim.step().unwrap();
        splits += r.refinement.splits;
        merges += r.refinement.merges;
    }
    let p = sim.particles();
    let near: Vec<usize> = (0..p.len())
        .filter(|&i| from_interface(p.x[i].z) < 2.0 * S)
        .collect();
    let h_large = sim.layers().support[0];
    let bulk: Vec<usize> = (0..p.len())
        .filter(|&i| from_interface(p.x[i].z) > h_large)
        .collect();
    let small = |v: &[usize]| v.iter().filter(|&&i| p.layer[i] == Layer::Small).count();
    let near_fraction = small(&near) as Real / near.len() as Real;
    let bulk_coarse = 1.0 - small(&bulk) as Real / bulk.len() as Real;
    let chi = p.column(p.find_column(INTERFACE_COLUMN).unwrap());
    let chi_bulk = bulk.iter().map(|&i| chi[i]).fold(0.0, Real::max);
    println!(
        "layered box 1:2, {} particles after 60 steps ({splits} splits, {merges} merges): within 2 spacings of the interface {:.3} Small ({} of {}); beyond h_L = {h_large:.3} m {:.4} Large ({} particles); largest chi in the bulk {chi_bulk:.2e}; max |v| {:.2e} m/s",
        p.len(),
        near_fraction,
        small(&near),
        near.len(),
        bulk_coarse,
        bulk.len(),
        p.v.iter().map(|v| v.length()).fold(0.0, Real::max),
    );
    // Mass per material is conserved: no particle changed material.
    for k in [0u16, 1] {
        let m: Real = (0..p.len())
            .filter(|&i| p.material[i] == k)
            .map(|i| p.mass[i])
            .sum();
        assert!(
            (m / m0[k as usize] - 1.0).abs() < 1e-12,
            "material {k}: {m}"
        );
    }
    assert!(splits > 0);
    assert!(near_fraction > 0.95, "near {near_fraction}");
    assert!(bulk_coarse > 0.99, "bulk {bulk_coarse}");
    assert_eq!(chi_bulk, 0.0, "the indicator is exactly 0 in the bulk");
}

/// Particles of different materials never merge: Small particles of both materials, mixed
/// along a plane, with every criterion asking for a merge.
#[test]
fn different_materials_never_merge() {
    let mut sim = layered_box();
    // Everything Small at the start: split every Large particle at once.
    let config = AdaptivityConfig {
        energy_split: EnergyThreshold::Absolute(1e9),
        energy_merge: EnergyThreshold::Absolute(1e8),
        dist_split: 0.0,
        dist_merge: 1e-9,
        min_age: 0,
        blend_steps: 1,
        merge_whole_neighborhood: false,
        ..AdaptivityConfig::default()
    };
    {
        use sph_core::refine::{EventSettings, Events, apply_events};
        let p = sim.particles_mut();
        let events = Events {
            splits: (0..p.len()).collect(),
            merges: Vec::new(),
            ..Events::default()
        };
        let settings = EventSettings {
            split_count: 3,
            split_radius: 0.4 * S,
            weighting: Default::default(),
            seed: 1,
            step: 0,
            blend_steps: 1,
            remove_empty: true,
        };
        let d = Domain::new(Vec3::ZERO, Vec3::new(0.3, 6.0 * S, HEIGHT))
            .with_periodic([true, true, true]);
        apply_events(p, &d, &events, &settings, &mut Vec::new());
    }
    install(&mut sim, config).unwrap();
    let mut merges = 0;
    for _ in 0..3 {
        merges += sim.step().unwrap().refinement.merges;
    }
    let p = sim.particles();
    println!("{merges} merges; {:?} per layer", p.count_per_layer());
    assert!(merges > 0, "the set-up asks for merges");
    // Every merged (Large) particle has the Large mass of its own material: n Small particles
    // of its kind, never a mix (a mix of 1000 and 500 kg/m^3 particles has another mass).
    for i in (0..p.len()).filter(|&i| p.layer[i] == Layer::Large) {
        let m = sim.params().particle_mass(p.material[i], Layer::Large);
        assert!(
            (p.mass[i] / m - 1.0).abs() < 1e-12,
            "mixed merge: {}",
            p.mass[i]
        );
    }
}
