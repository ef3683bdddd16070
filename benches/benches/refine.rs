//! The adaptive step (Algorithm 2, all four passes of `sph-wavelet`) against the plain step
//! at the same particle count (issue #4: adaptive <= 1.3 x plain), and the paper's Table 2
//! columns within it (issue #6): "surface tracking" and "split-merge", timed from the
//! step's own per-pass timings (`sph bench table2` prints the same columns). The adaptive
//! run uses [`sph_wavelet::scenes::no_event_config`], so both time the same particles.

use criterion::{BenchmarkId, Criterion, Throughput};
use sph_core::Simulation;
use sph_wavelet::refine::install;
use sph_wavelet::scenes::{
    SPLIT_MERGE_PASS, SURFACE_TRACKING_PASSES, dam_break_column, no_event_config,
};
use std::time::Duration;

/// Particle counts: the paper's Table 2 rows 16k and 120k (cut down in a smoke run,
/// [`sph_benches::smoke_run`]).
fn sizes() -> [usize; 2] {
    if sph_benches::smoke_run() {
        [1_000, 2_000]
    } else {
        [16_000, 120_000]
    }
}

/// Benchmarks one step, plain and adaptive, at each size.
pub fn refine(c: &mut Criterion) {
    let mut g = c.benchmark_group("refine");
    g.sample_size(10);
    for n in sizes() {
        for adaptive in [false, true] {
            let mut sim = dam_break_column(n);
            if adaptive {
                install(&mut sim, no_event_config()).expect("valid config");
            }
            sim.step().expect("warm-up step");
            g.throughput(Throughput::Elements(sim.particles().len() as u64));
            let name = if adaptive {
                "adaptive step"
            } else {
                "plain step"
            };
            g.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| sim.step().expect("stable step"))
            });
            if adaptive {
                for (column, passes) in [
                    ("surface tracking", &SURFACE_TRACKING_PASSES[..]),
                    ("split-merge", &[SPLIT_MERGE_PASS][..]),
                ] {
                    g.bench_with_input(BenchmarkId::new(column, n), &n, |b, _| {
                        b.iter_custom(|iters| passes_time(&mut sim, passes, iters))
                    });
                }
            }
        }
    }
    g.finish();
}

/// Time spent in `passes` over `iters` full steps, from the step's per-pass timings.
fn passes_time(sim: &mut Simulation, passes: &[&str], iters: u64) -> Duration {
    sim.reset_timings();
    for _ in 0..iters {
        sim.step().expect("stable step");
    }
    sim.timings()
        .entries()
        .iter()
        .filter(|e| passes.contains(&e.name))
        .map(|e| e.total)
        .sum()
}
