//! Conservation in a closed periodic box without gravity: every pair force of the default
//! (`TwoScaleForm::Conservative`) form is antisymmetric, so total linear momentum is constant to
//! round-off (also with the interface correction of `sph_core::interface`); mass is never
//! touched.

use sph_core::rng::SplitMix64;
use sph_core::{
    Domain, FluidBlock, Layer, NegativePressure, Real, SimParams, SimulationBuilder, Vec3,
};

fn periodic_box(mixed: bool, interface_sweeps: u32) -> sph_core::Simulation {
    let l = 0.2;
    let s = 0.02;
    let d = Domain::new(Vec3::ZERO, Vec3::splat(l)).with_periodic([true; 3]);
    let mut p = SimParams::new(d, s);
    p.gravity = Vec3::ZERO;
    p.fluid.speed_of_sound = 10.0;
    p.fluid.viscosity = 0.5;
    p.fluid.artificial_viscosity = 0.05;
    p.fluid.negative_pressure = NegativePressure::Keep;
    p.interface_sweeps = interface_sweeps;
    let block = |min: Vec3, max: Vec3, layer| FluidBlock {
        min,
        max,
        layer,
        velocity: Vec3::ZERO,
        material: 0,
    };
    let mut b = SimulationBuilder::new(p);
    if mixed {
        b = b
            .fluid_block(block(Vec3::ZERO, Vec3::new(l, l, 0.5 * l), Layer::Large))
            .fluid_block(block(
                Vec3::new(0.0, 0.0, 0.5 * l),
                Vec3::splat(l),
                Layer::Small,
            ));
    } else {
        b = b.fluid_block(block(Vec3::ZERO, Vec3::splat(l), Layer::Large));
    }
    let mut sim = b.jitter(0.1, 3).build().unwrap();
    let mut rng = SplitMix64::new(42);
    for v in &mut sim.particles_mut().v {
        *v = Vec3::new(
            rng.range(-0.5, 0.5),
            rng.range(-0.5, 0.5),
            rng.range(-0.5, 0.5),
        );
    }
    sim
}

/// Masses keyed by particle id: the store is re-sorted every step, so a plain sum would differ
/// by the summation order alone.
fn masses_by_id(sim: &sph_core::Simulation) -> Vec<(u32, u64)> {
    let p = sim.particles();
    let mut v: Vec<(u32, u64)> =
        p.id.iter()
            .zip(&p.mass)
            .map(|(i, m)| (i.0, m.to_bits()))
            .collect();
    v.sort();
    v
}

fn check(mixed: bool, interface_sweeps: u32, steps: usize) {
    let mut sim = periodic_box(mixed, interface_sweeps);
    let m0 = masses_by_id(&sim);
    let p0 = sim.particles().total_momentum();
    let scale: Real = sim
        .particles()
        .mass
        .iter()
        .zip(&sim.particles().v)
        .map(|(m, v)| m * v.length())
        .sum();
    let mut worst: Real = 0.0;
    for _ in 0..steps {
        sim.step().unwrap();
        let dp = (sim.particles().total_momentum() - p0).length() / scale;
        worst = worst.max(dp);
    }
    let n = sim.particles().len();
    println!(
        "mixed = {mixed}, interface sweeps {interface_sweeps}: {n} particles, largest |P - P0| / sum m|v0| over {steps} steps = {worst:.3e}"
    );
    assert_eq!(
        masses_by_id(&sim),
        m0,
        "a particle's mass changed, or a particle was lost"
    );
    // Round-off: each step adds O(n eps) relative error in the force sums.
    assert!(worst < 1e-12, "momentum drift {worst}");
}

#[test]
fn momentum_conserved_to_round_off_one_layer() {
    check(false, 0, 1000);
}

#[test]
fn momentum_conserved_to_round_off_two_layers() {
    check(true, 0, 1000);
}

/// The interface correction (`sph_core::interface`) replaces the pair gradient by the
/// antisymmetric `gradW_ij - (a_i - a_j) W_ij`: still equal and opposite pair forces. 200
/// steps: in this violent stirred box (random 0.5 m/s, jittered lattice) the corrected run
/// overcompresses at step 256 (30.3 % against the 30 % limit) where the uncorrected one runs
/// 1000 steps; the correction is made for near-hydrostatic interfaces (off by default).
#[test]
fn momentum_conserved_to_round_off_with_the_interface_correction() {
    check(true, 10, 200);
}
