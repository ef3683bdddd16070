//! Issue #4 payoff: on the Martin & Moyce (1952) dam break (`n^2 = 2`, `a = 2.25 in`), an
//! adaptive run whose Small particles have the resolution of a uniform fine run should get
//! the surge front within 1.5 x the fine run's error in at most half its wall time.
//!
//! `cargo run --release -p sph-wavelet --example payoff -- [across] [t_max] [energy] [interval]
//! [dist_split] [dist_merge]` (default 10 Large particles across the column, `T = t sqrt(2g/a)
//! <= 3`; `energy` 0 splits by the distance to the surface only, 1 (default) also above the
//! 90th energy percentile; `interval`: evaluate the criteria and refine every this many steps,
//! default 1; `dist_split`, `dist_merge`: the distance thresholds in Large spacings, default 2
//! and 4).
//!
//! - coarse: Large only, spacing `s_L = a / across`;
//! - fine: uniform at the Small spacing `s_L / cbrt(n)`; with `n = 8` children per split
//!   that is exactly `s_L / 2`, so the fine lattice tiles the same periodic slab (4 `s_L`);
//! - adaptive: starts all Large with walls sampled at the Small spacing, splits within
//!   `2 s_L` of the surface or above the 90th energy percentile, merges deeper than `4 s_L`
//!   (the thresholds of `martin_moyce_adaptivity`, or those given).
//!
//! The scenes are `sph_wavelet::scenes::martin_moyce_*`, the error measure
//! `sph_core::cases::martin_moyce` (as in sph-core's `dam_break` test and `sph bench`).

use sph_core::cases::martin_moyce::{REFERENCE, surge_error, surge_history};
use sph_core::cases::{REFDATA_DIR, Table};
use sph_core::{Real, Simulation};
use sph_wavelet::scenes::{
    martin_moyce_adaptive, martin_moyce_adaptivity, martin_moyce_coarse_fine, martin_moyce_scene,
};

struct Row {
    name: &'static str,
    start: usize,
    end: [usize; 2],
    peak: usize,
    seconds: f64,
    error: Real,
    steps: u64,
    /// Per-pass (name, total ms).
    passes: Vec<(&'static str, f64)>,
}

fn run(name: &'static str, mut sim: Simulation, t_max: Real, reference: &Table) -> Row {
    let start = sim.particles().len();
    let t = std::time::Instant::now();
    let mut peak = start;
    let mut history = vec![(0.0, 1.0)];
    // surge_history in slices so the peak particle count is seen.
    for k in 1..=30 {
        let part = surge_history(&mut sim, t_max * k as Real / 30.0, 1).expect("stable");
        history.push(part[1]);
        peak = peak.max(sim.particles().len());
    }
    Row {
        name,
        start,
        end: sim.particles().count_per_layer(),
        peak,
        seconds: t.elapsed().as_secs_f64(),
        error: surge_error(&history, reference, t_max).expect("reference columns"),
        steps: sim.step_count(),
        passes: sim
            .timings()
            .entries()
            .iter()
            .map(|e| (e.name, e.total.as_secs_f64() * 1e3))
            .collect(),
    }
}

fn main() {
    let args: Vec<Real> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let across = args.first().copied().unwrap_or(10.0) as usize;
    let t_max = args.get(1).copied().unwrap_or(3.0);
    let text = std::fs::read_to_string(format!("{REFDATA_DIR}/{REFERENCE}"))
        .expect("shared/refdata beside the checkout");
    let reference = Table::parse(&text).expect("reference table");
    let (coarse, fine) = martin_moyce_coarse_fine(across);
    let (s_l, s_s) = (coarse.spacing, fine.spacing);
    let mut rows = vec![run(
        "coarse",
        martin_moyce_scene(coarse.clone(), s_l),
        t_max,
        &reference,
    )];
    rows.push(run(
        "fine",
        martin_moyce_scene(fine, s_s),
        t_max,
        &reference,
    ));
    let by_energy = args.get(2).is_none_or(|e| *e != 0.0);
    let interval = args.get(3).copied().unwrap_or(1.0) as u32;
    let mut config = martin_moyce_adaptivity(s_l, by_energy, interval);
    if let Some(&d) = args.get(4) {
        config.dist_split = d * s_l;
    }
    if let Some(&d) = args.get(5) {
        config.dist_merge = d * s_l;
    }
    let sim = martin_moyce_adaptive(coarse, config).expect("valid adaptivity");
    rows.push(run("adaptive", sim, t_max, &reference));
    println!(
        "Martin & Moyce, {across} Large across a (s_L = {:.2} mm, s_S = {:.2} mm), T <= {t_max}, {} threads, dist_split {:.1} s_L, dist_merge {:.1} s_L",
        s_l * 1e3,
        s_s * 1e3,
        rayon::current_num_threads(),
        config.dist_split / s_l,
        config.dist_merge / s_l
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
    for r in &rows {
        println!("\n{}: {} steps, ms per step by pass", r.name, r.steps);
        for (name, ms) in &r.passes {
            println!("  {name:<24} {:>9.3}", ms / r.steps.max(1) as f64);
        }
    }
    let (fine, adaptive) = (&rows[1], &rows[2]);
    println!(
        "adaptive / fine: error {:.2} (target <= 1.5), wall time {:.2} (target <= 0.5)",
        adaptive.error / fine.error,
        adaptive.seconds / fine.seconds
    );
}
