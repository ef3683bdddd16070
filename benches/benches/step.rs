//! Per-pass benchmarks on the dam break (issue #2): neighbour rebuild, density pass, force
//! pass and one full step, at about 16,000 and 120,000 fluid particles, as particle-steps per
//! second (`Throughput::Elements` = fluid particles). In a smoke run (`cargo test
//! --benches`, [`sph_benches::smoke_run`]) the scene is cut to a few hundred particles.

use criterion::{BenchmarkId, Criterion, Throughput};
use sph_benches::dam_break;
use std::time::Duration;

/// (label, particles across the column): 16k and 120k, or a few hundred particles in a smoke
/// run ([`sph_benches::smoke_run`]).
fn sizes() -> Vec<(&'static str, usize)> {
    if sph_benches::smoke_run() {
        vec![("smoke", 6)]
    } else {
        vec![
            ("16k", sph_benches::ACROSS_16K),
            ("120k", sph_benches::ACROSS_120K),
        ]
    }
}

/// Steps taken before measuring, so the column has started to move.
fn warmup_steps() -> usize {
    if sph_benches::smoke_run() { 2 } else { 20 }
}

/// The benches of one size: each pass on the default simulation (Verlet lists of skin
/// 0.2 h, `SimParams::neighbor_skin`), the full neighbour rebuild on lists without a skin
/// (on the skin simulation a repeated search only filters), and a full step of each.
pub fn passes(c: &mut Criterion) {
    for (label, across) in sizes() {
        let mut sim = dam_break(across);
        let mut exact = dam_break(across);
        exact.set_neighbor_skin(0.0).expect("valid skin");
        for _ in 0..warmup_steps() {
            sim.step().expect("the dam break is stable");
            exact.step().expect("the dam break is stable");
        }
        let n = sim.particles().len();
        eprintln!(
            "dam break {label}: {n} fluid, {} boundary particles, {:.0} bytes per fluid particle ({:.0} without a skin)",
            sim.boundary().len(),
            sim.memory_bytes() as f64 / n as f64,
            exact.memory_bytes() as f64 / n as f64
        );
        let mut g = c.benchmark_group(format!("dam_break_{label}"));
        g.throughput(Throughput::Elements(n as u64));
        if !sph_benches::smoke_run() {
            g.sample_size(10)
                .warm_up_time(Duration::from_secs(2))
                .measurement_time(Duration::from_secs(8));
        }
        g.bench_function(BenchmarkId::from_parameter("neighbour_rebuild"), |b| {
            b.iter(|| exact.bench_neighbor_search())
        });
        g.bench_function(BenchmarkId::from_parameter("neighbour_filter"), |b| {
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
        g.bench_function(BenchmarkId::from_parameter("step_no_skin"), |b| {
            b.iter(|| exact.step().expect("the dam break is stable"))
        });
        g.finish();
    }
}
