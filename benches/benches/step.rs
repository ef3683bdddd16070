//! Per-pass benchmarks on the dam break (issue #2): neighbour rebuild, density pass, force
//! pass and one full step, at about 16,000 and 120,000 fluid particles, as particle-steps per
//! second (`Throughput::Elements` = fluid particles). Under `cfg(test)` (`cargo test
//! --benches`) the scene is cut to a few hundred particles so the benches only smoke-run.

use criterion::{BenchmarkId, Criterion, Throughput};
use sph_benches::dam_break;
use std::time::Duration;

/// (label, particles across the column).
#[cfg(not(test))]
const SIZES: [(&str, usize); 2] = [
    ("16k", sph_benches::ACROSS_16K),
    ("120k", sph_benches::ACROSS_120K),
];
#[cfg(test)]
const SIZES: [(&str, usize); 1] = [("smoke", 6)];

/// Steps taken before measuring, so the column has started to move.
const WARMUP_STEPS: usize = if cfg!(test) { 2 } else { 20 };

/// The four benches of one size.
pub fn passes(c: &mut Criterion) {
    for (label, across) in SIZES {
        let mut sim = dam_break(across);
        for _ in 0..WARMUP_STEPS {
            sim.step().expect("the dam break is stable");
        }
        let n = sim.particles().len();
        eprintln!(
            "dam break {label}: {n} fluid, {} boundary particles, {:.0} bytes per fluid particle",
            sim.boundary().len(),
            sim.memory_bytes() as f64 / n as f64
        );
        let mut g = c.benchmark_group(format!("dam_break_{label}"));
        g.throughput(Throughput::Elements(n as u64));
        if !cfg!(test) {
            g.sample_size(10)
                .warm_up_time(Duration::from_secs(2))
                .measurement_time(Duration::from_secs(8));
        }
        g.bench_function(BenchmarkId::from_parameter("neighbour_search"), |b| {
            b.iter(|| sim.bench_neighbor_search())
        });
        g.bench_function(BenchmarkId::from_parameter("density"), |b| {
            b.iter(|| sim.bench_density())
        });
        g.bench_function(BenchmarkId::from_parameter("forces"), |b| {
            b.iter(|| sim.bench_forces())
        });
        g.bench_function(BenchmarkId::from_parameter("step"), |b| {
            b.iter(|| sim.step().expect("the dam break is stable"))
        });
        // The same step with Verlet lists of skin 0.1 h (rebuilt when a particle has moved
        // 0.05 h): round-off differs from the plain step (see `set_neighbor_skin`).
        let mut skin = dam_break(across);
        let h = skin.layers().support[0];
        skin.set_neighbor_skin(0.1 * h).expect("valid skin");
        for _ in 0..WARMUP_STEPS {
            skin.step().expect("the dam break is stable");
        }
        g.bench_function(BenchmarkId::from_parameter("step_skin_0.1h"), |b| {
            b.iter(|| skin.step().expect("the dam break is stable"))
        });
        g.finish();
    }
}
