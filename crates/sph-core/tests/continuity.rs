//! Density by the continuity equation (`DensityMethod::Continuity`): the rate against the
//! exact `drho/dt = -rho div v` of a linear velocity field, and no change at all under uniform
//! translation (Galilean invariance of the `v_i - v_j` form).

mod common;

use common::{cube, zero_g_params};
use sph_core::{DensityMethod, Real, TimeStepping, Vec3};

/// A cube of fluid with `v = alpha (x - c)`: `div v = 3 alpha`, so after one step of `dt` the
/// interior density is `rho0 (1 - 3 alpha dt)` to first order (Monaghan 1992, eq 2.12).
#[test]
fn rate_matches_minus_rho_div_v_of_a_linear_field() {
    for diffusion in [0.0, 0.1] {
        let mut p = zero_g_params(1.0, 0.05, 10.0);
        p.density_method = DensityMethod::Continuity { diffusion };
        let dt = 1e-4;
        p.time_stepping = TimeStepping::Fixed(dt);
        let mut sim = cube(p, 8);
        let alpha = 0.5;
        let pm = sim.particles_mut();
        for i in 0..pm.len() {
            pm.v[i] = pm.x[i] * alpha;
        }
        sim.step().unwrap();
        let p = sim.particles();
        let h = sim.layers().support[0];
        let interior: Vec<usize> = (0..p.len())
            .filter(|&i| p.x[i].abs().max_element() < 8.0 * 0.05 - h - 0.05)
            .collect();
        assert!(interior.len() > 8, "{} interior particles", interior.len());
        let exact = -3.0 * alpha;
        let worst = interior
            .iter()
            .map(|&i| ((p.density[i] - 1.0) / dt - exact).abs() / exact.abs())
            .fold(0.0, Real::max);
        println!(
            "delta {diffusion}: {} interior particles, worst relative rate error {worst:.2e}",
            interior.len()
        );
        // The lattice gradient sum of the cubic spline at 2 spacings is 1.020 (see the
        // hydrostatic tank), and the velocity field is linear: the rate carries that 2 %.
        assert!(worst < 0.03, "rate error {worst}");
    }
}

#[test]
fn uniform_translation_leaves_density_unchanged() {
    let mut p = zero_g_params(1.0, 0.05, 10.0);
    p.density_method = DensityMethod::CONTINUITY;
    let mut sim = cube(p, 6);
    let u = Vec3::new(0.3, -0.2, 0.1);
    sim.particles_mut().v.iter_mut().for_each(|v| *v = u);
    for _ in 0..50 {
        sim.step().unwrap();
    }
    let p = sim.particles();
    assert!(p.density.iter().all(|&r| r == 1.0), "densities changed");
    assert!(p.v.iter().all(|&v| v == u), "velocities changed");
}
