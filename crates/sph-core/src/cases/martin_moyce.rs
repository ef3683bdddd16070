//! The Martin & Moyce (1952) dam break, `n^2 = 2`, `a = 2.25 in` (Phil. Trans. R. Soc. A
//! 244:312): the surge front `Z = x/a` against `T = t sqrt(2g/a)`, compared with their
//! tabulated front (`shared/refdata/martin_moyce_1952_surge_front_n2_2_a2.25in_table.csv`).

use super::{Table, TableError, interp};
use crate::{
    Domain, FluidBlock, Layer, Real, SimParams, Simulation, SimulationBuilder, Solid, StepError,
    Vec3,
};

/// Column width of Martin & Moyce (1952), `a = 2.25 in` (m).
pub const MM_A: Real = 0.05715;

/// The reference table's file name in `shared/refdata/`.
pub const REFERENCE: &str = "martin_moyce_1952_surge_front_n2_2_a2.25in_table.csv";

/// Parameters of the dam break, `n^2 = 2`: a column `a` wide and `2a` high at the left wall of
/// an open tank `tank_len` long, as a thin slab periodic in y (4 spacings thick), `across`
/// particles across the column width. `c0 = 10 sqrt(2 g H)`, `mu = 1e-3`, artificial
/// viscosity 0.02, the default cubic spline.
pub fn martin_moyce(across: usize, tank_len: Real) -> SimParams {
    let s = MM_A / across as Real;
    let slab = 4.0 * s;
    let wall = 3.0 * s;
    let domain = Domain::new(
        Vec3::new(-wall, 0.0, -wall),
        Vec3::new(tank_len + wall, slab, 3.0 * MM_A),
    )
    .with_periodic([false, true, false]);
    let mut p = SimParams::new(domain, s);
    p.fluid.speed_of_sound = 10.0 * (2.0 * 9.81 * 2.0 * MM_A).sqrt();
    p.fluid.viscosity = 1e-3;
    p.fluid.artificial_viscosity = 0.02;
    p
}

/// Builds the Martin & Moyce scene from its parameters.
pub fn martin_moyce_sim(p: SimParams, tank_len: Real) -> Simulation {
    martin_moyce_builder(p, tank_len)
        .build()
        .expect("Martin & Moyce scene builds")
}

/// The Martin & Moyce column and tank, for callers that set more on the builder.
pub fn martin_moyce_builder(p: SimParams, tank_len: Real) -> SimulationBuilder {
    let slab = p.domain.max.y;
    SimulationBuilder::new(p)
        .fluid_block(FluidBlock {
            min: Vec3::ZERO,
            max: Vec3::new(MM_A, slab, 2.0 * MM_A),
            layer: Layer::Large,
            velocity: Vec3::ZERO,
            material: 0,
        })
        .solid(Solid::Tank {
            min: Vec3::ZERO,
            max: Vec3::new(tank_len, slab, 2.5 * MM_A),
            open_top: true,
        })
}

/// The surge front: the largest x of a fluid particle with at least `min_neighbors` fluid
/// particles within the largest support, so isolated droplets ahead of the front do not count.
///
/// Counted on a grid of its own: the step's neighbour lists are stale after a split or merge
/// (the store changed after they were built; the adaptive front read 0 then).
pub fn surge_front(sim: &Simulation, min_neighbors: usize) -> Real {
    let p = sim.particles();
    let d = &sim.params().domain;
    let h = sim.layers().max_support();
    let mut grid = crate::grid::NeighborGrid::new(*d, h).expect("grid over the domain");
    grid.update(&p.x);
    (0..p.len())
        .filter(|&i| {
            let mut n = 0;
            grid.for_each_candidate(p.x[i], |j| {
                let j = j as usize;
                n += (j != i && d.separation(p.x[i], p.x[j]).length_squared() < h * h) as usize;
            });
            n >= min_neighbors
        })
        .map(|i| p.x[i].x)
        .fold(0.0, Real::max)
}

/// `T = t sqrt(2g/a)` per second of simulated time.
pub fn time_scale() -> Real {
    (2.0 * 9.81 / MM_A).sqrt()
}

/// Runs a dam break on to `T = t_max` and returns `samples` more `(T, Z = front/a)` samples
/// after the one at the start, evenly spaced in `T`: `(0, 1)` if the run starts at rest.
pub fn surge_history(
    sim: &mut Simulation,
    t_max: Real,
    samples: usize,
) -> Result<Vec<(Real, Real)>, StepError> {
    let scale = time_scale();
    let mut out = vec![if sim.step_count() == 0 {
        (0.0, 1.0)
    } else {
        (sim.time() * scale, surge_front(sim, 5) / MM_A)
    }];
    let t0 = sim.time() * scale;
    for k in 1..=samples {
        let t = (t0 + (t_max - t0) * k as Real / samples as Real) / scale;
        sim.run_until(t)?;
        out.push((sim.time() * scale, surge_front(sim, 5) / MM_A));
    }
    Ok(out)
}

/// Mean relative error `|Z - Z_ref| / Z_ref` of a simulated surge history against the
/// tabulated front `reference` (columns `T`, `Z`) over its points with `T <= t_max`.
pub fn surge_error(
    history: &[(Real, Real)],
    reference: &Table,
    t_max: Real,
) -> Result<Real, TableError> {
    let (t_ref, z_ref) = (reference.column("T")?, reference.column("Z")?);
    let ts: Vec<Real> = history.iter().map(|h| h.0).collect();
    let zs: Vec<Real> = history.iter().map(|h| h.1).collect();
    let pts: Vec<(Real, Real)> = t_ref
        .into_iter()
        .zip(z_ref)
        .filter(|(t, _)| *t <= t_max)
        .collect();
    Ok(pts
        .iter()
        .map(|(t, z)| (interp(&ts, &zs, *t) - z).abs() / z)
        .sum::<Real>()
        / pts.len() as Real)
}
