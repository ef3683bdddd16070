//! Measures the cost of the adaptive step against a plain step at the same particle count
//! (issue #4 targets: adaptive <= 1.3 x plain, surface + distance <= 15 % of the step).
//!
//! `cargo run --release -p sph-wavelet --example overhead -- [particles] [steps]`
//! (default 120000 particles, 5 timed steps after 2 warm-up steps). The adaptive run uses
//! thresholds that make no event fire, so both runs keep the same particles and the
//! difference is the criteria passes alone; the split/merge decision still runs.

use sph_core::Simulation;
use sph_wavelet::refine::install;
use sph_wavelet::scenes::{dam_break_column as scene, no_event_config};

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
    install(&mut adaptive, no_event_config()).unwrap();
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
