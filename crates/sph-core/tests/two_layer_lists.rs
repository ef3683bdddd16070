//! The neighbour lists of a two-layer scene are exactly the pairs closer than the larger of
//! the two supports (fluid) and the fluid particle's support (walls), whichever cells the
//! grid takes for the layers present: cells of the Large support for split counts up to 5,
//! of the Small one above (`SHARED_CELL_RATIO` in `simulation.rs`). Checked against brute
//! force after steps that filter Verlet lists and after rebuilds.

use sph_core::{
    Domain, FluidBlock, Layer, Real, SimParams, Simulation, SimulationBuilder, Solid, Vec3,
};

/// A column in a tank, Large below and Small in its top half, jittered.
fn column(split_count: u32) -> Simulation {
    let s = 0.02;
    let domain = Domain::new(Vec3::splat(-0.06), Vec3::new(0.46, 0.26, 0.46));
    let mut p = SimParams::new(domain, s);
    p.split_count = split_count;
    p.fluid.speed_of_sound = 10.0 * (2.0 * 9.81 * 0.3f64).sqrt();
    let block = |min_z: Real, max_z: Real, layer| FluidBlock {
        min: Vec3::new(0.0, 0.0, min_z),
        max: Vec3::new(0.2, 0.2, max_z),
        layer,
        velocity: Vec3::ZERO,
        material: 0,
    };
    SimulationBuilder::new(p)
        .fluid_block(block(0.0, 0.14, Layer::Large))
        .fluid_block(block(0.14, 0.28, Layer::Small))
        .solid(Solid::Tank {
            min: Vec3::ZERO,
            max: Vec3::new(0.4, 0.2, 0.4),
            open_top: true,
        })
        .jitter(0.1, 7)
        .build()
        .unwrap()
}

/// `(x x + y y) + z z`, as the lists' radius test computes it.
fn d2(a: Vec3, b: Vec3) -> Real {
    let d = a - b;
    d.x * d.x + d.y * d.y + d.z * d.z
}

/// Every fluid particle's fluid and wall neighbours, as sorted index sets, from the lists.
fn listed(sim: &Simulation) -> Vec<(Vec<u32>, Vec<u32>)> {
    let (fluid, walls) = (sim.neighbor_lists(), sim.boundary_neighbor_lists());
    (0..sim.particles().len())
        .map(|i| {
            let mut f: Vec<u32> = fluid.of(i).into_iter().collect();
            let mut w: Vec<u32> = walls.of(i).into_iter().collect();
            f.sort_unstable();
            w.sort_unstable();
            (f, w)
        })
        .collect()
}

/// The same by brute force.
fn brute(sim: &Simulation) -> Vec<(Vec<u32>, Vec<u32>)> {
    let (p, b) = (sim.particles(), sim.boundary());
    let h = sim.layers().support;
    (0..p.len())
        .map(|i| {
            let hi = h[p.layer[i].index()];
            let f = (0..p.len())
                .filter(|&j| {
                    let r = hi.max(h[p.layer[j].index()]);
                    j != i && d2(p.x[i], p.x[j]) < r * r
                })
                .map(|j| j as u32)
                .collect();
            let w = (0..b.len())
                .filter(|&j| d2(p.x[i], b.x[j]) < hi * hi)
                .map(|j| j as u32)
                .collect();
            (f, w)
        })
        .collect()
}

fn check(split_count: u32) {
    let mut sim = column(split_count);
    let h = sim.layers().support;
    assert!(h[1] < h[0], "two supports: {h:?}");
    let mut rebuilds = 0;
    for step in 0..60 {
        sim.step().unwrap();
        // The lists of the positions the step ended at.
        sim.bench_neighbor_search();
        if step % 20 == 19 || sim.neighbor_rebuilds() != rebuilds {
            let (got, want) = (listed(&sim), brute(&sim));
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                assert_eq!(g, w, "n = {split_count}, step {step}, particle {i}");
            }
            rebuilds = sim.neighbor_rebuilds();
        }
    }
    assert!(rebuilds >= 2, "n = {split_count}: {rebuilds} rebuilds");
}

#[test]
fn lists_of_shared_large_cells_are_exact() {
    check(3);
}

#[test]
fn lists_of_small_cells_are_exact() {
    check(8);
}
