//! Scenes shared by the overhead example and the `refine` benchmark, so both time the same
//! thing.

use crate::refine::{AdaptivityConfig, EnergyThreshold};
use sph_core::{
    Domain, FluidBlock, Layer, Real, SimParams, Simulation, SimulationBuilder, Solid, Vec3,
};

/// A dam-break column of about `n` Large particles at spacing 0.01 m (aspect 1 : 1 : 2) at
/// the left of a tank four columns long, `c0 = 10 sqrt(2 g H)`.
pub fn dam_break_column(n: usize) -> Simulation {
    let s: Real = 0.01;
    let side = ((n as Real / 2.0).cbrt()).round() * s;
    let (lx, ly, lz) = (side, side, 2.0 * side);
    let tank = Vec3::new(4.0 * lx, ly, 1.5 * lz);
    let mut params = SimParams::new(Domain::new(Vec3::splat(-0.05), tank + Vec3::splat(0.05)), s);
    params.fluid.speed_of_sound = 10.0 * (2.0 * 9.81 * lz).sqrt();
    SimulationBuilder::new(params)
        .fluid_block(FluidBlock {
            min: Vec3::ZERO,
            max: Vec3::new(lx, ly, lz),
            layer: Layer::Large,
            velocity: Vec3::ZERO,
            material: 0,
        })
        .solid(Solid::Tank {
            min: Vec3::ZERO,
            max: tank,
            open_top: true,
        })
        .build()
        .expect("the dam-break column builds")
}

/// Thresholds under which no event fires: every pass of the adaptive step runs (the split /
/// merge decision included) on an unchanging particle set, so its cost is the criteria's.
pub fn no_event_config() -> AdaptivityConfig {
    AdaptivityConfig {
        energy_split: EnergyThreshold::Absolute(1e30),
        energy_merge: EnergyThreshold::Absolute(0.0),
        dist_split: 0.0,
        dist_merge: 0.05,
        ..AdaptivityConfig::default()
    }
}
