//! The adaptive step (Algorithm 2, all four passes of `sph-wavelet`) against the plain step
//! at the same particle count (issue #4: adaptive <= 1.3 x plain). The adaptive run uses
//! [`sph_wavelet::scenes::no_event_config`], so both time the same particles.

use criterion::{BenchmarkId, Criterion, Throughput};
use sph_wavelet::refine::install;
use sph_wavelet::scenes::{dam_break_column, no_event_config};

/// Particle counts: the paper's Table 2 rows 16k and 120k (cut down under `cfg(test)`).
#[cfg(not(test))]
const SIZES: [usize; 2] = [16_000, 120_000];
#[cfg(test)]
const SIZES: [usize; 2] = [1_000, 2_000];

/// Benchmarks one step, plain and adaptive, at each size.
pub fn refine(c: &mut Criterion) {
    let mut g = c.benchmark_group("refine");
    g.sample_size(10);
    for n in SIZES {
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
        }
    }
    g.finish();
}
