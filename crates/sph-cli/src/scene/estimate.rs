//! Particle counts and memory of a scene, computed from its geometry without building it, so
//! a scene that would not fit is rejected before any allocation.

use super::{FluidRegion, FluidShape, SolidRegion};
use sph_core::{Domain, Layer, Real, SimParams, Solid, Vec3};

/// What a scene will allocate.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Fluid particles per region, in [`super::Scene::fluid`] order.
    pub per_region: Vec<u64>,
    /// Fluid particles per layer `[large, small]`.
    pub per_layer: [u64; 2],
    /// Boundary particles (approximate).
    pub boundary: u64,
    /// Cells of the neighbour grid.
    pub grid_cells: u64,
    /// Bytes for particles, neighbour lists, grids and one output frame (approximate).
    pub bytes: u64,
}

impl Estimate {
    /// All fluid particles.
    pub fn fluid(&self) -> u64 {
        self.per_layer[0] + self.per_layer[1]
    }
}

/// Number of lattice points `SimulationBuilder::lattice` puts in a box.
pub(crate) fn lattice_count(min: Vec3, max: Vec3, s: Real) -> u64 {
    let n = ((max - min) / s + Vec3::splat(1e-9))
        .floor()
        .max(Vec3::ZERO);
    // Saturating: an absurd scene gives u64::MAX rather than wrapping.
    let p = n.x * n.y * n.z;
    if p >= u64::MAX as Real {
        u64::MAX
    } else {
        p as u64
    }
}

/// Fluid particles of one region.
pub(crate) fn region_count(region: &FluidRegion, s: Real) -> u64 {
    let (min, max) = region.shape.bounds();
    let bbox = lattice_count(min, max, s);
    match region.shape {
        FluidShape::Box { .. } => bbox,
        FluidShape::Sphere { radius, .. } if bbox > 20_000_000 => {
            (4.0 / 3.0 * std::f64::consts::PI * (radius / s).powi(3)) as u64
        }
        FluidShape::Sphere { .. } => {
            let n = ((max - min) / s + Vec3::splat(1e-9)).floor();
            let (nx, ny, nz) = (n.x as u64, n.y as u64, n.z as u64);
            let mut count = 0;
            for k in 0..nz {
                for j in 0..ny {
                    for i in 0..nx {
                        let x = min + (Vec3::new(i as Real, j as Real, k as Real) + 0.5) * s;
                        count += u64::from(region.shape.contains(x));
                    }
                }
            }
            count
        }
    }
}

/// Boundary particles of one solid at spacing `s` with walls `t` thick (approximate).
fn solid_count(solid: &Solid, domain: &Domain, s: Real, t: Real) -> u64 {
    let clamp_periodic = |mut lo: Vec3, mut hi: Vec3| {
        for k in 0..3 {
            if domain.periodic[k] {
                lo[k] = domain.min[k];
                hi[k] = domain.max[k];
            }
        }
        (lo, hi)
    };
    match *solid {
        Solid::Tank { min, max, open_top } => {
            let (lo, hi) = clamp_periodic(min - Vec3::splat(t), max + Vec3::splat(t));
            let (ilo, mut ihi) = clamp_periodic(min, max);
            if open_top {
                ihi.z = hi.z;
            }
            lattice_count(lo, hi, s).saturating_sub(lattice_count(ilo, ihi, s))
        }
        Solid::Block { min, max } => {
            let (lo, hi) = clamp_periodic(min, max);
            let inner = lattice_count(lo + Vec3::splat(t), hi - Vec3::splat(t), s);
            lattice_count(lo, hi, s).saturating_sub(inner)
        }
    }
}

/// Estimates counts and memory. `extra_columns` is the number of per-particle columns the
/// optional passes add, `output_columns` the number of float32 values per point written.
pub(crate) fn estimate(
    params: &SimParams,
    fluid: &[FluidRegion],
    solids: &[SolidRegion],
    extra_columns: u64,
    output_columns: u64,
    refinement_growth: u64,
) -> Estimate {
    let layers = params.layers();
    let per_region: Vec<u64> = fluid
        .iter()
        .map(|r| region_count(r, layers.spacing[r.layer.index()]))
        .collect();
    let mut per_layer = [0u64; 2];
    for (r, n) in fluid.iter().zip(&per_region) {
        per_layer[r.layer.index()] = per_layer[r.layer.index()].saturating_add(*n);
    }
    let sb = if fluid.iter().any(|r| r.layer == Layer::Small) {
        layers.spacing[1]
    } else {
        layers.spacing[0]
    };
    let t = (layers.max_support() / sb).ceil() * sb;
    let boundary = solids
        .iter()
        .map(|s| solid_count(&s.solid, &params.domain, sb, t))
        .fold(0u64, u64::saturating_add);
    let cells = (params.domain.size() / layers.max_support()).ceil();
    let grid_cells =
        (cells.x.max(1.0) * cells.y.max(1.0) * cells.z.max(1.0)).min(u64::MAX as Real) as u64;
    // Neighbours within the support on a cubic lattice: 4/3 pi (h/s)^3.
    let neighbours = (4.0 / 3.0 * std::f64::consts::PI * params.support_factor.powi(3)) as u64;
    // Columns: x, v, a (24 B each), mass, density, pressure (8 B), layer, material, id.
    let per_fluid = 3 * 24 + 3 * 8 + 1 + 2 + 4 + 8 * extra_columns
        // fluid and boundary neighbour lists (u32), offsets, grid order and keys
        + 4 * neighbours * 3 / 2 + 8 + 20
        // the step's temporaries (keep mask, sort buffers) and one output frame
        + 16 + 4 * output_columns;
    let per_boundary = 24 + 8 + 20;
    // With adaptivity every Large particle may split into `n` Small ones (and, while a split
    // blends, parent and children coexist), so the bytes allow for that growth.
    let bytes = per_layer[0]
        .saturating_mul(refinement_growth)
        .saturating_add(per_layer[1])
        .saturating_mul(per_fluid)
        .saturating_add(boundary.saturating_mul(per_boundary))
        .saturating_add(grid_cells.saturating_mul(16));
    Estimate {
        per_region,
        per_layer,
        boundary,
        grid_cells,
        bytes,
    }
}

/// Total memory of this machine in bytes (`MemTotal` of `/proc/meminfo`), or 16 GiB where that
/// cannot be read.
pub fn system_memory() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("MemTotal:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        })
        .map_or(16 << 30, |kb| kb * 1024)
}

/// `12345678` → `11.8 MiB`.
pub fn human_bytes(b: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = b as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{b} B")
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}
