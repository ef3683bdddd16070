//! Per-pass timing table of the dam break: `cargo run --release -p sph-benches --example
//! pass_table -- [across] [steps] [warmup]` (threads from `RAYON_NUM_THREADS`; `LAYERS=2`:
//! the top of the column in Small particles, `sph_benches::dam_break_two_layers`).
//!
//! Prints the per-pass table of `Simulation::timings`, ms per step, particle-steps per second,
//! bytes per particle and a digest of the final state (equal digests: bitwise equal runs).

use sph_benches::{dam_break_from_env, state_digest};
use std::time::Instant;

fn main() {
    let args = sph_benches::integer_args();
    let across = args.first().copied().unwrap_or(sph_benches::ACROSS_12K);
    let steps = args.get(1).copied().unwrap_or(50);
    let warmup = args.get(2).copied().unwrap_or(5);
    let mut sim = dam_break_from_env(across);
    // SKIN: Verlet skin as a fraction of the support (unset: the default; 0: lists every step).
    if let Ok(s) = std::env::var("SKIN") {
        sim.set_neighbor_skin(s.parse().expect("SKIN"))
            .expect("valid skin");
    }
    let skin = sim.params().neighbor_skin;
    for _ in 0..warmup {
        sim.step().expect("stable");
    }
    sim.reset_timings();
    let rebuilds0 = sim.neighbor_rebuilds();
    let cpu0 = cpu_ns();
    let t = Instant::now();
    for _ in 0..steps {
        sim.step().expect("stable");
    }
    let wall = t.elapsed().as_secs_f64();
    let cpu = (cpu_ns() - cpu0) as f64 * 1e-9;
    let n = sim.particles().len();
    let nb = sim.boundary().len();
    println!(
        "fluid {n}, boundary {nb}, threads {}, {steps} steps after {warmup}, skin {skin} h, {} list rebuilds, {:.1} fluid neighbours per particle",
        rayon::current_num_threads(),
        sim.neighbor_rebuilds() - rebuilds0,
        sim.neighbor_lists().pair_count() as f64 / n as f64
    );
    print!("{}", sim.timings().table());
    println!(
        "ms/step {:.3}  cpu ms/step {:.3}  Mparticle-steps/s {:.3}  bytes/fluid particle {:.0}  (fluid+boundary {:.0})  digest {:016x}",
        1e3 * wall / steps as f64,
        1e3 * cpu / steps as f64,
        n as f64 * steps as f64 / wall / 1e6,
        sim.memory_bytes() as f64 / n as f64,
        sim.memory_bytes() as f64 / (n + nb) as f64,
        state_digest(&sim)
    );
    let parts = sim
        .memory_parts()
        .map(|(name, b)| format!("{name} {:.0}", b as f64 / n as f64));
    println!(
        "bytes/fluid particle by part: {}; wide fluid lists {:.2} %",
        parts.join(", "),
        100.0 * sim.neighbor_lists().built().wide_share()
    );
}

/// CPU time of every thread of this process (ns), from `/proc/self/task/*/schedstat`; unlike
/// wall time it does not count the time other processes on a loaded machine hold the cores.
fn cpu_ns() -> u64 {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return 0;
    };
    dir.filter_map(|e| e.ok())
        .filter_map(|e| std::fs::read_to_string(e.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
        .sum()
}
