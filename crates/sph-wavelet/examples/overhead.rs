//! Measures the cost of the adaptive step against a plain step at the same particle count
//! (issue #4 targets: adaptive <= 1.3 x plain, surface + distance <= 15 % of the step).
//!
//! `cargo run --release -p sph-wavelet --example overhead -- [particles] [steps]`
//! (default 120000 particles, 5 timed steps after 2 warm-up steps). The adaptive run uses
//! thresholds that make no event fire, so both runs keep the same particles and the
//! difference is the criteria passes alone; the split/merge decision still runs.

use sph_core::{
    Domain, FluidBlock, Layer, Real, SimParams, Simulation, SimulationBuilder, Solid, Vec3,
};
use sph_wavelet::refine::{AdaptivityConfig, EnergyThreshold, install};

fn scene(n: usize) -> Simulation {
    // A dam-break column with n particles at s = 0.01 m, aspect 1 : 1 : 2.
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
        .unwrap()
}

fn time(sim: &mut Simulation, steps: usize) -> f64 {
    for _ in 0..2 {
        sim.step().unwrap();
    }
    sim.reset_timings();
    let t = std::time::Instant::now();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    t.elapsed().as_secs_f64() / steps as f64
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let n = args.first().copied().unwrap_or(120_000);
    let steps = args.get(1).copied().unwrap_or(5);
    let mut plain = scene(n);
    let tp = time(&mut plain, steps);
    let mut adaptive = scene(n);
    install(
        &mut adaptive,
        AdaptivityConfig {
            energy_split: EnergyThreshold::Absolute(1e30),
            energy_merge: EnergyThreshold::Absolute(0.0),
            dist_split: 0.0,
            dist_merge: 0.05,
            ..AdaptivityConfig::default()
        },
    )
    .unwrap();
    let ta = time(&mut adaptive, steps);
    let share = |names: &[&str]| {
        let t = adaptive.timings();
        let part: f64 = t
            .entries()
            .iter()
            .filter(|e| names.contains(&e.name))
            .map(|e| e.total.as_secs_f64())
            .sum();
        part / t.total().as_secs_f64()
    };
    println!(
        "{} particles, {} threads: plain {:.1} ms/step, adaptive {:.1} ms/step, ratio {:.3}; surface + distance {:.1} % of the adaptive step, wavelet {:.1} %",
        plain.particles().len(),
        rayon::current_num_threads(),
        tp * 1e3,
        ta * 1e3,
        ta / tp,
        100.0 * share(&["surface detection", "distance field"]),
        100.0 * share(&["wavelet energy"]),
    );
    println!("plain:\n{}", plain.timings().table());
    println!("adaptive:\n{}", adaptive.timings().table());
}
