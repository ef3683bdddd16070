//! The neighbour-list build and the Verlet filter alone: `cargo run --release -p sph-benches
//! --example lists_micro -- [across] [calls]` takes the dam break after a few steps, in grid
//! order, and prints the fastest of `calls` calls of `NeighborLists::build_verlet` (the cell
//! walk of a rebuild, at the default skin, sure pairs first) and of
//! `Neighbors::filter_with_static` on its lists (ms), as the step makes them, so that a
//! change of either can be timed apart from the rest of the step.

use sph_benches::dam_break;
use sph_core::Real;
use sph_core::grid::{NeighborGrid, NeighborLists, Neighbors};
use std::time::Instant;

fn main() {
    let args = sph_benches::integer_args();
    let across = args.first().copied().unwrap_or(sph_benches::ACROSS_120K);
    let calls = args.get(1).copied().unwrap_or(20);
    let mut sim = dam_break(across);
    for _ in 0..3 {
        sim.step().expect("stable");
    }
    let h = sim.layers().support[0];
    let skin = h * sim.params().neighbor_skin;
    let domain = sim.params().domain;
    let bx = &sim.boundary().x;
    let mut grid = NeighborGrid::new(domain, h + skin).expect("grid");
    grid.update(&sim.particles().x);
    // Grid order, as the step keeps the store: the cell walk of a rebuild.
    let x: Vec<_> = grid
        .order()
        .iter()
        .map(|&i| sim.particles().x[i as usize])
        .collect();
    grid.points_reordered();
    let x = &x;
    let mut bgrid = grid.clone();
    bgrid.update(bx);
    let mut best = Real::INFINITY;
    let build = || NeighborLists::build_verlet(&grid, x, |_| 0, &[h], skin, &bgrid, bx);
    let (mut lists, mut walls) = build();
    for _ in 0..calls {
        let t = Instant::now();
        (lists, walls) = build();
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
    }
    println!(
        "build: {} fluid particles, {} candidates kept, fastest of {calls}: {best:.3} ms",
        x.len(),
        lists.built().pair_count() + walls.built().pair_count()
    );
    let candidates = lists.built().pair_count() + walls.built().pair_count();
    let mut best = Real::INFINITY;
    for _ in 0..calls {
        let t = Instant::now();
        Neighbors::filter_with_static(&mut lists, &mut walls, &domain, x, |_| 0, &[h], bx);
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
    }
    let pairs = lists.pair_count() + walls.pair_count();
    println!(
        "filter: {} fluid particles, {candidates} candidates, {pairs} pairs, fastest of {calls}: {best:.3} ms",
        x.len(),
    );
}
