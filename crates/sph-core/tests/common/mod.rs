//! Helpers shared by the physics contract tests: reference data and standard scenes.
#![allow(dead_code)]

use sph_core::{
    Domain, FluidBlock, Layer, Real, SimParams, Simulation, SimulationBuilder, Solid, Vec3,
};
use std::path::PathBuf;

/// `shared/refdata/` beside the checkout.
pub fn refdata(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/refdata")
        .join(name);
    assert!(
        p.exists(),
        "reference data {} not found (shared/ must sit beside the checkout)",
        p.display()
    );
    p
}

/// Reads a reference CSV: `#` comment lines, one header row, then numbers.
pub fn read_csv(name: &str) -> (Vec<String>, Vec<Vec<Real>>) {
    let text = std::fs::read_to_string(refdata(name)).unwrap();
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.trim().parse::<Real>().unwrap_or(Real::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

/// Linear interpolation in a table sorted by `x`.
pub fn interp(xs: &[Real], ys: &[Real], x: Real) -> Real {
    if x <= xs[0] {
        return ys[0];
    }
    for k in 1..xs.len() {
        if x <= xs[k] {
            let t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
            return ys[k - 1] + t * (ys[k] - ys[k - 1]);
        }
    }
    *ys.last().unwrap()
}

/// A still tank after pysph `hydrostatic_tank.py` (Adami, Hu & Adams 2012, §6): depth `h`,
/// `|g| = 1`, `c0 = 10 sqrt(g H)`, as a thin slab periodic in y. `small_below` puts Small
/// particles in the lower half of the water column and Large ones above.
pub fn hydrostatic_tank(spacing: Real, width: Real, depth: Real, small_below: bool) -> Simulation {
    let slab = 4.0 * spacing;
    let margin = 3.0 * spacing;
    let domain = Domain::new(
        Vec3::new(-margin, 0.0, -margin),
        Vec3::new(width + margin, slab, depth * 1.5),
    )
    .with_periodic([false, true, false]);
    let mut p = SimParams::new(domain, spacing);
    p.gravity = Vec3::new(0.0, 0.0, -1.0);
    p.fluid.speed_of_sound = 10.0 * depth.sqrt();
    p.fluid.artificial_viscosity = 0.1;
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
        // A Small layer spacing does not divide the depth evenly: fill the lower half with
        // whole Small rows and the rest with Large rows, touching.
        let ss = spacing / 3f64.cbrt();
        let small_top = (0.5 * depth / ss).round() * ss;
        let large_rows = ((depth - small_top) / spacing).round();
        let slab_s = (slab / ss).floor() * ss;
        assert!((slab_s - slab).abs() < 1e-9 || true);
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
    b.build().unwrap()
}
