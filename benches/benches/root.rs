//! Criterion benchmarks of the solver passes.
use criterion::{criterion_group, criterion_main};

mod refine;

criterion_group!(benches, refine::refine);
criterion_main!(benches);
