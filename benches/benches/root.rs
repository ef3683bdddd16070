//! Criterion benchmarks, one binary: `cargo bench -p sph-benches` (see `benches/README.md`).

mod step;

criterion::criterion_group!(benches, step::passes);
criterion::criterion_main!(benches);
