//! Issue #4 payoff: on the Martin & Moyce (1952) dam break (`n^2 = 2`, `a = 2.25 in`), an
//! adaptive run whose Small particles have the resolution of a uniform fine run should get
//! the surge front within 1.5 x the fine run's error in at most half its wall time.
//!
//! `cargo run --release -p sph-wavelet --example payoff -- [across] [t_max] [energy]`
//! (default 10 Large particles across the column, `T = t sqrt(2g/a) <= 3`; `energy` 0 splits
//! by the distance to the surface only, 1 (default) also above the 90th energy percentile).
//!
//! - coarse: Large only, spacing `s_L = a / across`;
//! - fine: uniform at the Small spacing `s_L / cbrt(n)`; with `n = 8` children per split
//!   that is exactly `s_L / 2`, so the fine lattice tiles the same periodic slab (4 `s_L`);
//! - all three evolve density by the continuity equation (`DensityMethod::CONTINUITY`);
//! - adaptive: starts all Large with walls sampled at the Small spacing, splits within
//!   `2 s_L` of the surface or above the 90th energy percentile, merges deeper than `4 s_L`.
//!
//! The scene and the error measure are the solver's own test helpers
//! (`crates/sph-core/tests/common/mod.rs`: `martin_moyce`, `surge_history`, `surge_error`).

#[path = "../../sph-core/tests/common/mod.rs"]
mod common;

use common::{martin_moyce, martin_moyce_builder, surge_error, surge_history};
use sph_core::{DensityMethod, Real, SimParams, Simulation};
use sph_wavelet::refine::{AdaptivityConfig, install};

const TANK: Real = 0.3;

fn build(p: SimParams, boundary_spacing: Real) -> Simulation {
    martin_moyce_builder(p, TANK)
        .boundary_spacing(boundary_spacing)
        .build()
        .expect("Martin & Moyce scene builds")
}

struct Row {
    name: &'static str,
    start: usize,
    end: [usize; 2],
    peak: usize,
    seconds: f64,
    error: Real,
}

fn run(name: &'static str, mut sim: Simulation, t_max: Real) -> Row {
    let start = sim.particles().len();
    let t = std::time::Instant::now();
    let mut peak = start;
    let mut history = vec![(0.0, 1.0)];
    // surge_history in slices so the peak particle count is seen.
    for k in 1..=30 {
        let part = surge_history(&mut sim, t_max * k as Real / 30.0, 1);
        history.push(part[1]);
        peak = peak.max(sim.particles().len());
    }
    Row {
        name,
        start,
        end: sim.particles().count_per_layer(),
        peak,
        seconds: t.elapsed().as_secs_f64(),
        error: surge_error(&history, t_max),
    }
}

fn main() {
    let args: Vec<Real> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let across = args.first().copied().unwrap_or(10.0) as usize;
    let t_max = args.get(1).copied().unwrap_or(3.0);
    let mut coarse = martin_moyce(across, TANK);
    coarse.split_count = 8;
    // All three evolve density (the adaptive default: summation jolts the pressure at every
    // split or merge, see `DensityMethod`), so they differ in resolution only.
    coarse.density_method = DensityMethod::CONTINUITY;
    let s_l = coarse.spacing;
    let s_s = coarse.layers().spacing[1];
    let mut fine = coarse.clone();
    fine.spacing = s_s;
    let mut rows = vec![run("coarse", build(coarse.clone(), s_l), t_max)];
    rows.push(run("fine", build(fine, s_s), t_max));
    let mut sim = build(coarse, s_s);
    let by_energy = args.get(2).is_none_or(|e| *e != 0.0);
    let mut config = AdaptivityConfig {
        dist_split: 2.0 * s_l,
        dist_merge: 4.0 * s_l,
        ..AdaptivityConfig::default()
    };
    if !by_energy {
        config.energy_split = sph_wavelet::EnergyThreshold::Absolute(1e30);
        config.energy_merge = sph_wavelet::EnergyThreshold::Absolute(1e29);
    }
    install(&mut sim, config).expect("valid adaptivity");
    rows.push(run("adaptive", sim, t_max));
    println!(
        "Martin & Moyce, {across} Large across a (s_L = {:.2} mm, s_S = {:.2} mm), T <= {t_max}, {} threads",
        s_l * 1e3,
        s_s * 1e3,
        rayon::current_num_threads()
    );
    println!(
        "| run | particles at start | [large, small] at end | peak | wall s | mean rel. front error |"
    );
    println!("|---|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} | {:?} | {} | {:.1} | {:.2} % |",
            r.name,
            r.start,
            r.end,
            r.peak,
            r.seconds,
            100.0 * r.error
        );
    }
    let (fine, adaptive) = (&rows[1], &rows[2]);
    println!(
        "adaptive / fine: error {:.2} (target <= 1.5), wall time {:.2} (target <= 0.5)",
        adaptive.error / fine.error,
        adaptive.seconds / fine.seconds
    );
}
