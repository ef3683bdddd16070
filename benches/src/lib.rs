//! Scenes shared by the criterion benchmarks and the `pass_table` example.
//!
//! The benchmark scene is the default dam break (`scenes/dam_break.toml`): a 0.4 × 0.4 × 0.6 m
//! column at the left wall of an open 1.6 × 0.4 × 0.8 m tank, cubic spline with support
//! 2 × spacing, `c0 = 10 sqrt(2 g H)`, artificial viscosity 0.05, Adami walls one support
//! thick. Only the spacing changes with the size: `across` particles over the 0.4 m column
//! width.

use sph_core::{
    Domain, FluidBlock, Layer, Real, SimParams, Simulation, SimulationBuilder, Solid, Vec3,
};

/// Whether the benchmark binary runs as a smoke test: `cargo bench` passes `--bench` to it
/// (criterion's own test for its measuring mode); `cargo test --benches` does not. Cargo
/// builds bench targets with `cfg(test)` under `cargo bench` too, so `cfg(test)` cannot tell
/// the two apart (it made `cargo bench` time only the smoke sizes).
pub fn smoke_run() -> bool {
    !std::env::args().any(|a| a == "--bench")
}

/// The examples' positional arguments, all integers (a clear panic on any other).
pub fn integer_args() -> Vec<usize> {
    std::env::args()
        .skip(1)
        .map(|a| {
            a.parse()
                .unwrap_or_else(|_| panic!("expected integer arguments, got {a:?}"))
        })
        .collect()
}

/// Column width (m).
const WIDTH: Real = 0.4;
/// Column height (m).
const HEIGHT: Real = 0.6;

/// Particles across the column for about 16,000 fluid particles (22 × 22 × 33 = 15,972).
pub const ACROSS_16K: usize = 22;
/// Particles across the column for about 120,000 fluid particles (43 × 43 × 64 = 118,336).
pub const ACROSS_120K: usize = 43;
/// Particles across the column for about 960,000 fluid particles (86 × 86 × 129 = 954,084).
pub const ACROSS_960K: usize = 86;
/// The shipped default scene (20 × 20 × 30 = 12,000 at 2 cm).
pub const ACROSS_12K: usize = 20;

/// Parameters of the dam break with `across` particles over the column width.
pub fn dam_break_params(across: usize) -> SimParams {
    let s = WIDTH / across as Real;
    let domain = Domain::new(Vec3::splat(-0.1), Vec3::new(1.7, 0.5, 0.9));
    let mut p = SimParams::new(domain, s);
    p.fluid.speed_of_sound = 10.0 * (2.0 * 9.81 * HEIGHT).sqrt();
    p.fluid.viscosity = 0.0;
    p.fluid.artificial_viscosity = 0.05;
    p
}

/// The dam break with `across` particles over the column width (see the crate docs).
pub fn dam_break(across: usize) -> Simulation {
    dam_break_with(dam_break_params(across))
}

/// The dam break scene built from `params` (from [`dam_break_params`], possibly edited).
pub fn dam_break_with(params: SimParams) -> Simulation {
    dam_break_layers(params, 0.0)
}

/// The examples' scene: [`dam_break_two_layers`] with `LAYERS=2` in the environment,
/// else [`dam_break`].
pub fn dam_break_from_env(across: usize) -> Simulation {
    match std::env::var("LAYERS").as_deref() {
        Ok("2") => dam_break_two_layers(across),
        _ => dam_break(across),
    }
}

/// The dam break with its top two Large spacings in Small particles (spacing `s / cbrt(n)`,
/// mass `m / n`, `n` the default `split_count`), as the distance criterion refines a column
/// at rest: both layers' kernels in every pair loop (the passes' general form).
pub fn dam_break_two_layers(across: usize) -> Simulation {
    let params = dam_break_params(across);
    let band = 2.0 * params.spacing;
    dam_break_layers(params, band)
}

/// The dam break whose top `small_band` metres of the column are Small particles.
fn dam_break_layers(params: SimParams, small_band: Real) -> Simulation {
    let block = |min_z: Real, max_z: Real, layer| FluidBlock {
        min: Vec3::new(0.0, 0.0, min_z),
        max: Vec3::new(WIDTH, WIDTH, max_z),
        layer,
        velocity: Vec3::ZERO,
        material: 0,
    };
    let top = HEIGHT - small_band;
    let mut b = SimulationBuilder::new(params).fluid_block(block(0.0, top, Layer::Large));
    if small_band > 0.0 {
        b = b.fluid_block(block(top, HEIGHT, Layer::Small));
    }
    b.solid(Solid::Tank {
        min: Vec3::ZERO,
        max: Vec3::new(1.6, WIDTH, 0.8),
        open_top: true,
    })
    .build()
    .expect("the dam break builds")
}

/// FNV-1a over the bits of positions, velocities, densities and pressures, in store order,
/// plus the id order: equal digests mean a bitwise equal state.
pub fn state_digest(sim: &Simulation) -> u64 {
    let p = sim.particles();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        h ^= x;
        h = h.wrapping_mul(0x0100_0000_01b3);
    };
    for i in 0..p.len() {
        for k in 0..3 {
            eat(p.x[i][k].to_bits());
            eat(p.v[i][k].to_bits());
        }
        eat(p.density[i].to_bits());
        eat(p.pressure[i].to_bits());
        eat(p.id[i].0 as u64);
    }
    h
}
