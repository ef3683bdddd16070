//! The Verlet filter alone: `cargo run --release -p sph-benches --example filter_micro --
//! [across] [calls]` builds the dam break's lists with the default skin after a few steps and
//! prints the fastest of `calls` calls of `NeighborLists::filter_with_static` (ms), so that a
//! change of the filter can be timed apart from the rest of the step.

use sph_benches::dam_break;
use sph_core::Real;
use sph_core::grid::{NeighborGrid, NeighborLists};
use std::time::Instant;

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integer arguments"))
        .collect();
    let across = args.first().copied().unwrap_or(sph_benches::ACROSS_120K);
    let calls = args.get(1).copied().unwrap_or(20);
    let mut sim = dam_break(across);
    for _ in 0..3 {
        sim.step().expect("stable");
    }
    let h = sim.layers().support[0];
    let wide = [h * (1.0 + sim.params().neighbor_skin)];
    let domain = sim.params().domain;
    let x = &sim.particles().x;
    let bx = &sim.boundary().x;
    let mut grid = NeighborGrid::new(domain, wide[0]).expect("grid");
    grid.update(x);
    let mut bgrid = grid.clone();
    bgrid.update(bx);
    let (lists, walls) = NeighborLists::build_with_static(&grid, x, |_| 0, &wide, &bgrid, bx);
    let mut best = Real::INFINITY;
    let (mut f, mut b) = Default::default();
    for _ in 0..calls {
        let t = Instant::now();
        NeighborLists::filter_with_static(
            &lists,
            &walls,
            &domain,
            x,
            |_| 0,
            &[h],
            bx,
            &mut f,
            &mut b,
        );
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
    }
    let pairs = f.pair_count() + b.pair_count();
    println!(
        "filter: {} fluid particles, {} candidates, {pairs} pairs, fastest of {calls}: {best:.3} ms",
        x.len(),
        lists.pair_count() + walls.pair_count()
    );
}
