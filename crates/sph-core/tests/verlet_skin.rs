//! Verlet lists (`SimParams::neighbor_skin`): results are bitwise identical for 1 and 2
//! threads, and differ from lists rebuilt every step only by round-off (sums in another order).

use sph_core::{Domain, FluidBlock, Layer, SimParams, Simulation, SimulationBuilder, Solid, Vec3};

/// A small dam break in a closed-bottom tank, 10 x 10 x 15 particles.
fn dam_break() -> Simulation {
    let s = 0.02;
    let domain = Domain::new(Vec3::splat(-0.06), Vec3::new(0.66, 0.26, 0.46));
    let mut p = SimParams::new(domain, s);
    p.fluid.speed_of_sound = 10.0 * (2.0 * 9.81 * 0.3f64).sqrt();
    SimulationBuilder::new(p)
        .fluid_block(FluidBlock {
            min: Vec3::ZERO,
            max: Vec3::new(0.2, 0.2, 0.3),
            layer: Layer::Large,
            velocity: Vec3::ZERO,
            material: 0,
        })
        .solid(Solid::Tank {
            min: Vec3::ZERO,
            max: Vec3::new(0.6, 0.2, 0.4),
            open_top: true,
        })
        .build()
        .unwrap()
}

fn run(threads: usize, skin: f64) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>, u64) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = dam_break();
        sim.set_neighbor_skin(skin).unwrap();
        for _ in 0..300 {
            sim.step().unwrap();
        }
        let p = sim.particles();
        (
            p.x.clone(),
            p.v.clone(),
            p.id.iter().map(|i| i.0).collect(),
            sim.neighbor_rebuilds(),
        )
    })
}

#[test]
fn skin_lists_are_thread_count_independent_and_match_rebuilt_lists() {
    let one = run(1, 0.2);
    let two = run(2, 0.2);
    assert_eq!(one.2, two.2, "particle order differs with 2 threads");
    assert!(
        one.0 == two.0 && one.1 == two.1,
        "state differs with 2 threads"
    );
    assert!(one.3 < 150, "{} rebuilds in 300 steps", one.3);
    let exact = run(1, 0.0);
    assert_eq!(exact.3, 300);
    // Same particles (ids), positions equal up to round-off growth over 300 steps.
    let pos = |r: &(Vec<Vec3>, Vec<Vec3>, Vec<u32>, u64)| {
        let mut v: Vec<(u32, Vec3)> = r.2.iter().cloned().zip(r.0.iter().cloned()).collect();
        v.sort_by_key(|e| e.0);
        v
    };
    let (a, b) = (pos(&one), pos(&exact));
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p.1 - q.1).length())
        .fold(0.0, f64::max);
    println!("largest position difference after 300 steps, skin 0.2 h vs none: {worst:e} m");
    // Round-off only: far below the 2 cm spacing.
    assert!(worst < 1e-4, "largest position difference {worst} m");
}
