//! Issue #5: the colour field, both surface-tension models and air resistance give bitwise
//! the same particles on 1, 2 and 4 rayon threads (every sum runs in a fixed neighbour-list
//! order inside one particle's task; no reduction depends on the split of the work).
mod common;
use common::*;
use sph_core::{Real, SurfaceTensionConfig, SurfaceTensionModel, Vec3};

/// Bits of positions, velocities and every colour-field column after 40 steps of a cube of
/// 6^3 particles with a velocity field, surface tension and air resistance.
fn run(model: SurfaceTensionModel) -> Vec<u64> {
    // A deliberately rough flow (the converging velocity field compresses the cube by 35 %):
    // this test is about thread independence, so the over-compression check is lifted.
    let mut params = zero_g_params(1.0, 0.1, 10.0);
    params.max_compression = 10.0;
    let mut sim = cube(params, 3);
    let p = sim.particles_mut();
    for (x, v) in p.x.iter().zip(p.v.iter_mut()) {
        *v = Vec3::new(x.x, -0.5 * x.y, 0.3 * x.z + 0.2 * x.x);
    }
    SurfaceTensionConfig {
        sigma: 1.0,
        threshold: 0.5,
        air_resistance: 5.0,
        model,
    }
    .install(&mut sim)
    .unwrap();
    for _ in 0..40 {
        sim.step().unwrap();
    }
    let p = sim.particles();
    let vec_bits = |v: &[Vec3]| -> Vec<u64> {
        v.iter()
            .flat_map(|a| a.to_array().map(Real::to_bits))
            .collect()
    };
    let mut bits = vec_bits(&p.x);
    bits.extend(vec_bits(&p.v));
    for name in [
        "colour",
        "colour_grad_x",
        "colour_grad_y",
        "colour_grad_z",
        "colour_laplacian",
        "colour_surface",
        "curvature",
    ] {
        let col = p.find_column(name).expect(name);
        bits.extend(p.column(col).iter().map(|c| c.to_bits()));
    }
    bits
}

#[test]
fn bitwise_identical_on_1_2_4_threads() {
    for model in SurfaceTensionModel::ALL {
        let on = |n: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
                .install(|| run(model))
        };
        let one = on(1);
        for n in [2, 4] {
            assert!(on(n) == one, "{model}: {n} threads differ from 1");
        }
    }
}
