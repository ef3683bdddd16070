//! Criterion benchmarks, one binary: `cargo bench -p sph-benches` (see `benches/README.md`).

mod refine;
mod step;

criterion::criterion_group!(benches, step::passes, refine::refine);
criterion::criterion_main!(benches);
