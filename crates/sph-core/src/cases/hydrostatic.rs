//! The still tank of pysph `hydrostatic_tank.py` (Adami, Hu & Adams 2012, J. Comput. Phys.
//! 231:7057, §6): pressure against `p = rho0 g (H - z)`
//! (`shared/refdata/analytic_hydrostatic_pysph_tank.csv`).

use super::{Table, TableError, interp};
use crate::{
    Domain, FluidBlock, KernelKind, Layer, Real, SimParams, Simulation, SimulationBuilder, Solid,
    Vec3,
};

/// The reference table's file name in `shared/refdata/`.
pub const REFERENCE: &str = "analytic_hydrostatic_pysph_tank.csv";

/// Depth of the reference table's tank (m); the table is used in its scaled form
/// `p / (rho0 g H)` against `z / H`.
const TABLE_DEPTH: Real = 0.9;

/// Parameters of the tank: depth `depth`, `|g| = 1`, `c0 = 10 sqrt(g H)`,
/// Re = sqrt(gH) H / nu = 100, no artificial viscosity, gravity ramped in over `2 sqrt(H/g)`
/// (pysph's `tdamp`), a thin slab periodic in y, `width` wide.
///
/// Kernel: Wendland C2 with a support of 3 spacings. With the default cubic spline at 2
/// spacings the lattice gradient sum `-sum V x_z dW/dz` is 1.020 instead of 1, which shows as
/// a uniform 2 % pressure deficit here (measured: RMS 2.16 %, bias -2.0 %, max speed 0.35 %
/// of sqrt(gH)); at 2.2 spacings the sum is 1.0016 but the lattice rearranges under load
/// (RMS 3.3 %, max speed 2.7 %). Wendland C2 at 3 spacings: sum 0.9975, no rearrangement.
///
/// `small_below`: the tank of [`tank_with`] with Small particles below, whose slab and width
/// are snapped by [`tank_extent`]; `width` must then be the snapped one.
pub fn tank_params(spacing: Real, width: Real, depth: Real, small_below: bool) -> SimParams {
    let support_factor = 3.0;
    let (slab, width) = tank_extent(spacing, width, small_below);
    // Room for walls one Large support thick at the Small spacing.
    let margin = 4.0 * spacing;
    let domain = Domain::new(
        Vec3::new(-margin, 0.0, -margin),
        Vec3::new(width + margin, slab, depth * 1.4 + margin),
    )
    .with_periodic([false, true, false]);
    let mut p = SimParams::new(domain, spacing);
    p.support_factor = support_factor;
    p.kernel = KernelKind::WendlandC2;
    p.gravity = Vec3::new(0.0, 0.0, -1.0);
    let vref = depth.sqrt();
    p.fluid.speed_of_sound = 10.0 * vref;
    p.fluid.viscosity = p.fluid.rest_density * vref * depth / 100.0;
    p.fluid.artificial_viscosity = 0.0;
    p.gravity_ramp = 2.0 * depth.sqrt();
    p
}

/// Slab (periodic y) and width of the tank. Both lattices must tile the slab and the tank
/// with whole cells, or a lattice is under-dense by the missing fraction of a column and its
/// layer settles lower (with 6 Large spacings the Small layer had 8 columns in 8.65
/// spacings: 7.5 % short, which showed as a -5.4 % pressure bias). With Small particles
/// the slab is 13 Small spacings (= 9.014 Large ones: `3^(1/3) ~ 13/9` to 0.15 %) and the
/// width a whole number of slabs; else the slab is 6 spacings (2 supports) and the width
/// as given.
pub fn tank_extent(spacing: Real, width: Real, small_below: bool) -> (Real, Real) {
    if small_below {
        let unit = 13.0 * spacing / 3f64.cbrt();
        (unit, (width / unit).round().max(1.0) * unit)
    } else {
        (6.0 * spacing, width)
    }
}

/// The tank of [`tank_params`] (possibly edited) filled to `depth`. `small_below` fills the
/// lower half of the column with Small particles and the upper half with Large ones.
pub fn tank_with(p: SimParams, width: Real, depth: Real, small_below: bool) -> Simulation {
    let spacing = p.spacing;
    let slab = p.domain.max.y;
    let ss = spacing / 3f64.cbrt();
    let mut b = SimulationBuilder::new(p).solid(Solid::Tank {
        min: Vec3::ZERO,
        max: Vec3::new(width, slab, depth * 1.4),
        open_top: true,
    });
    let block = |min: Vec3, max: Vec3, layer| FluidBlock {
        min,
        max,
        layer,
        velocity: Vec3::ZERO,
        material: 0,
    };
    if small_below {
        // Whole Small rows fill the lower half; Large rows the rest, touching.
        let small_top = (0.5 * depth / ss).round() * ss;
        let large_rows = ((depth - small_top) / spacing).round();
        b = b
            .fluid_block(block(
                Vec3::ZERO,
                Vec3::new(width, slab, small_top),
                Layer::Small,
            ))
            .fluid_block(block(
                Vec3::new(0.0, 0.0, small_top),
                Vec3::new(width, slab, small_top + large_rows * spacing),
                Layer::Large,
            ));
    } else {
        b = b.fluid_block(block(
            Vec3::ZERO,
            Vec3::new(width, slab, depth),
            Layer::Large,
        ));
    }
    b.build().expect("hydrostatic tank builds")
}

/// The tank of [`tank_params`] as built by [`tank_with`].
/// `width` is snapped by [`tank_extent`].
pub fn hydrostatic_tank(spacing: Real, width: Real, depth: Real, small_below: bool) -> Simulation {
    let width = tank_extent(spacing, width, small_below).1;
    tank_with(
        tank_params(spacing, width, depth, small_below),
        width,
        depth,
        small_below,
    )
}

/// Errors of a settled tank against the hydrostatic profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PressureError {
    /// RMS of `(p - p_exact) / (rho0 g H)`.
    pub rms_pressure: Real,
    /// Mean of `(p - p_exact) / (rho0 g H)`.
    pub bias: Real,
    /// Mean `|rho - rho_exact| / rho0`, with `rho_exact` from Tait's equation (eq 13) at the
    /// exact pressure: the hydrostatic compression itself (up to 1 % at the floor) is not an
    /// error.
    pub mean_density_error: Real,
    /// Mean `|rho - rho0| / rho0`, for the record.
    pub mean_density_deviation: Real,
    /// Largest particle speed (m/s).
    pub max_speed: Real,
}

/// Pressure error of the particles selected by `pick` in a tank of depth `depth`, against the
/// reference table `reference` (columns `z`, `p_over_rhogH`).
pub fn pressure_error(
    sim: &Simulation,
    depth: Real,
    reference: &Table,
    pick: impl Fn(usize) -> bool,
) -> Result<PressureError, TableError> {
    let zh: Vec<Real> = reference
        .column("z")?
        .iter()
        .map(|z| z / TABLE_DEPTH)
        .collect();
    let ph = reference.column("p_over_rhogH")?;
    let p = sim.particles();
    let rho0 = sim.params().fluid.rest_density;
    let g = sim.params().gravity.length();
    let idx: Vec<usize> = (0..p.len()).filter(|&i| pick(i)).collect();
    let n = idx.len() as Real;
    let exact_p = |i: usize| interp(&zh, &ph, p.x[i].z / depth) * rho0 * g * depth;
    let stiffness = sim.params().fluid.stiffness();
    let exact_rho = |i: usize| rho0 * (1.0 + exact_p(i) / stiffness).powf(1.0 / 7.0);
    let err: Vec<Real> = idx
        .iter()
        .map(|&i| (p.pressure[i] - exact_p(i)) / (rho0 * g * depth))
        .collect();
    Ok(PressureError {
        rms_pressure: (err.iter().map(|e| e * e).sum::<Real>() / n).sqrt(),
        bias: err.iter().sum::<Real>() / n,
        mean_density_error: idx
            .iter()
            .map(|&i| (p.density[i] - exact_rho(i)).abs() / rho0)
            .sum::<Real>()
            / n,
        mean_density_deviation: idx
            .iter()
            .map(|&i| (p.density[i] / rho0 - 1.0).abs())
            .sum::<Real>()
            / n,
        max_speed: idx.iter().map(|&i| p.v[i].length()).fold(0.0, Real::max),
    })
}
