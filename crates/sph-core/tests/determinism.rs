//! Results are bitwise identical for 1, 2 and 4 threads (per-particle sums in a fixed order,
//! reductions in fixed chunks; ARCHITECTURE.md).

use sph_core::Vec3;
use sph_core::cases::martin_moyce::{martin_moyce, martin_moyce_sim};

fn run(threads: usize) -> (Vec<Vec3>, Vec<Vec3>, Vec<f64>, Vec<u32>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = martin_moyce_sim(martin_moyce(12, 0.2), 0.2);
        for _ in 0..150 {
            sim.step().unwrap();
        }
        let p = sim.particles();
        (
            p.x.clone(),
            p.v.clone(),
            p.density.clone(),
            p.id.iter().map(|i| i.0).collect(),
        )
    })
}

#[test]
fn bitwise_identical_for_1_2_4_threads() {
    let one = run(1);
    for t in [2, 4] {
        let other = run(t);
        assert_eq!(one.3, other.3, "particle order differs with {t} threads");
        assert!(
            one.0 == other.0 && one.1 == other.1 && one.2 == other.2,
            "state differs with {t} threads"
        );
    }
}
