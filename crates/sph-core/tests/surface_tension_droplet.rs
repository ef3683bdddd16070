//! Issue #5, surface tension against references.
//!
//! Nondimensional fluid: rho0 = 1, sigma = 1, zero gravity, cubic spline with support 2.5
//! spacings, clamped negative pressure, c0 = 15 (capillary speed sqrt(sigma/(rho R)) = 1). Both
//! tests use the CSF model ([`SurfaceTensionModel::Brackbill1992`], the default); the paper's
//! [MCG03] model breaks a free drop up (see [`SurfaceTensionModel`]).
mod common;
use common::droplet::{DropSetup, RestingDrop, run_drop, run_drop_pair};
use common::*;
use sph_core::{Real, SimParams, SurfaceTensionConfig, SurfaceTensionModel};
use std::f64::consts::PI;

fn cube_params(spacing: Real, mu: Real) -> SimParams {
    let mut p = zero_g_params(3.0, spacing, 15.0);
    p.support_factor = 2.5;
    p.fluid.viscosity = mu;
    p
}

/// A cube of side 1 (12^3 particles, s = 1/12, mu = 0.3) relaxes towards a sphere.
#[test]
fn cube_relaxes_to_sphere() {
    let mu = 0.3;
    let mut sim = cube(cube_params(1.0 / 12.0, mu), 6);
    let n0 = sim.particles().len();
    SurfaceTensionConfig {
        sigma: 1.0,
        model: SurfaceTensionModel::Brackbill1992,
        ..Default::default()
    }
    .install(&mut sim)
    .unwrap();
    let s0 = support_sphericity(sim.particles());
    let mut ke_peak: Real = 0.0;
    while sim.time() < 2.0 {
        sim.step().unwrap();
        ke_peak = ke_peak.max(sim.particles().kinetic_energy());
    }
    let p = sim.particles();
    let (s1, axes, ke) = (
        support_sphericity(p),
        principal_axis_ratio(p),
        p.kinetic_energy(),
    );
    let c = centroid(p);
    let rmax = p.x.iter().map(|x| (*x - c).length()).fold(0.0, Real::max);
    let r_eq = (3.0 * n0 as Real * (1.0_f64 / 12.0).powi(3) / (4.0 * PI)).cbrt();
    println!(
        "support sphericity {s0:.3} -> {s1:.3}; principal axis ratio {axes:.3}; \
         KE peak {ke_peak:.3e} -> {ke:.3e}; r_max {rmax:.3} (R_eq {r_eq:.3}); steps {}",
        sim.step_count()
    );
    assert!(s1 > 0.9, "sphericity {s1}");
    assert!(axes > 0.9, "axis ratio {axes}");
    assert!(ke < 0.05 * ke_peak, "KE {ke} vs peak {ke_peak}");
    assert_eq!(p.len(), n0);
    assert!(rmax < 1.3 * r_eq, "a particle left the drop: r_max {rmax}");
}

/// Mode-2 oscillation of a drop (R = 1, relaxed for 1 time unit, particles it shed then removed,
/// then given the velocity `omega eps (-x/2, -y/2, z)`, eps = 0.05) against the Rayleigh
/// period 2 pi / sqrt(8 sigma / (rho R^3)) (`shared/refdata/analytic_droplet_oscillation_
/// frequencies.csv`, row dim 3, mode 2: 2.2214 s for R = 1), with `rho R^3 = 3 M / (4 pi)`
/// from the drop's mass. The period comes from a least-squares fit of a damped cosine to
/// `Q = Izz - (Ixx + Iyy)/2` of the drop's particles over 7 time units (about 3 periods); the
/// fit's decay rate `gamma` gives the undamped period `2 pi / sqrt(omega^2 + gamma^2)` that is
/// compared with the inviscid theory (the artificial viscosity alpha = 1 damps the mode at
/// gamma ~ 0.5 here, which lengthens the period by 1.5 %).
///
/// Measured (`cargo run --release -p sph-core --example droplet -- r_over_s=6,8,10`), undamped
/// period error -7.2 %, -7.0 %, -6.0 % at R/s = 6, 8, 10; damped period -5.8 %, -6.1 %, -5.5 %.
/// The CI resolution is R/s = 6 (912 particles). The inner pressure (particles within R/2,
/// second half) is 2.46 against 2 sigma/R = 2.00: it measures the summation density of a
/// disordered interior more than the surface force (with c0 = 15, `dp = c0^2 drho`, so a
/// density bias of 0.2 % is 0.45 in pressure), hence the loose bound.
#[test]
fn droplet_period_and_laplace_pressure() {
    let csv = read_csv("analytic_droplet_oscillation_frequencies.csv");
    let row = csv
        .1
        .iter()
        .find(|r| r[0] == 3.0 && r[1] == 2.0 && r[2] == 1.0 && r[3] == 1.0 && r[5] == 0.0)
        .expect("3-D mode-2 row for R = sigma = rho = 1");
    let setup = DropSetup::standard(6.0);
    let r = run_drop(&setup);
    // The analytic period for the drop's mass-equivalent radius, checked against the table.
    let r_mass = (3.0 * r.mass / (4.0 * PI)).cbrt();
    assert!((r.analytic / r_mass.powf(1.5) - row[7]).abs() < 1e-6 * row[7]);
    let laplace = 2.0 / r.r_eff;
    let fit = r.fit.expect("a damped cosine fits Q");
    println!(
        "R/s 6: N {}, fit {fit:?}: period {:?} (error {:?}), undamped {:?} (error {:?}) vs \
         Rayleigh {:.4}; crossings {:?}; inner pressure {:.3} vs 2 sigma/R {laplace:.3}; \
         shed {}, escaped {}",
        r.n,
        r.period(),
        r.error(),
        r.period_undamped(),
        r.error_undamped(),
        r.analytic,
        r.crossings,
        r.inner_pressure,
        r.shed,
        r.escaped
    );
    // A clean oscillation: the residual is small against the amplitude (measured 0.01).
    assert!(
        fit.rms < 0.1 * fit.amplitude,
        "fit rms {} vs amplitude {}",
        fit.rms,
        fit.amplitude
    );
    // Issue #5 bound: within 15 %.
    let err = r.error_undamped().unwrap();
    assert!(
        err.abs() < 0.15,
        "undamped period {:?} vs {}: {err}",
        r.period_undamped(),
        r.analytic
    );
    let p_err = (r.inner_pressure - laplace).abs() / laplace;
    assert!(
        p_err < 0.35,
        "inner pressure {} vs {laplace}",
        r.inner_pressure
    );
    assert_eq!(r.escaped, 0);
}

/// The resting drops of issue #8: the CI set-up at R/s = 6, 2 time units after the relaxation.
fn resting() -> DropSetup {
    DropSetup {
        t_end: 2.0,
        ..DropSetup::standard(6.0)
    }
}

/// Prints a resting drop of [`run_drop_pair`] and asserts it against the Young–Laplace jump
/// `2 sigma / R` (R its measured radius) within the bound of
/// [`droplet_period_and_laplace_pressure`], with no particle escaped. Returns the measured
/// inner pressure.
fn check_laplace(d: &RestingDrop) -> Real {
    let laplace = 2.0 * d.sigma / d.r_eff;
    let p_err = (d.inner_pressure - laplace) / laplace;
    println!(
        "sigma {}, rho0 {}: N {}, R_eff {:.4}, rho_core {:.5}, inner pressure {:.4} vs \
         2 sigma/R {laplace:.4} ({:+.1} %), escaped {}",
        d.sigma,
        d.rho0,
        d.n,
        d.r_eff,
        d.rho_core,
        d.inner_pressure,
        100.0 * p_err,
        d.escaped
    );
    assert!(p_err.abs() < 0.35, "{d:?}: inner pressure vs {laplace}");
    assert_eq!(d.escaped, 0, "{d:?}");
    d.inner_pressure
}

/// Issue #8: each material's own surface tension. Two resting drops (R = 1, R/s = 6, the set-up
/// of [`droplet_period_and_laplace_pressure`] without the perturbation) of two materials of
/// the same density, sigma = 1 and 0.5 (the ratio of water's 0.0728 N/m to 0.0364), in one
/// scene, against the Young–Laplace law `dp = 2 sigma / R` (Young 1805, Laplace 1806; for
/// each drop its measured radius): the inner pressure of each within the single-material
/// test's bound, and the ratio of the two within a measured tolerance of `sigma_a / sigma_b`.
///
/// Measured (this test, 912 particles a drop, 2 time units at rest after the relaxation, mean
/// over the second): sigma 1: 2.451 against 2.001 (+22.5 %), sigma 0.5: 1.196 against 0.999
/// (+19.7 %), ratio 2.050 against 2.004 (+2.3 %). The bias of each (the interior summation
/// density, see above) grows with sigma, so the ratio is much closer than either pressure.
#[test]
fn two_materials_laplace_pressure_scales_with_sigma() {
    let drops = run_drop_pair(&resting(), [1.0, 0.5], [1.0, 1.0]);
    let dp = [check_laplace(&drops[0]), check_laplace(&drops[1])];
    let ratio = dp[0] / dp[1];
    let expected = (drops[0].sigma / drops[0].r_eff) / (drops[1].sigma / drops[1].r_eff);
    println!("pressure ratio {ratio:.4} vs Laplace {expected:.4}");
    // Measured +2.3 %; with one coefficient for both drops it would be 1.
    assert!(
        (ratio - expected).abs() < 0.1 * expected,
        "ratio {ratio} vs {expected}"
    );
}

/// Issue #8: the CSF acceleration `2 sigma kappa n / rho0_k` takes each material's own rest
/// density (`brackbill1992.rs`). Two resting drops of the same sigma = 1 and densities 1 and
/// 0.5 (otherwise as [`two_materials_laplace_pressure_scales_with_sigma`]): both against
/// `2 sigma / R` within the single-material bound, and the light drop's jump within 10 % of
/// the heavy one's.
///
/// Measured: density 1: 2.451 against 2.001 (+22.5 %), density 0.5: 2.493 against 2.008
/// (+24.2 %), ratio light/heavy 1.017. Dividing by the scene's reference density 1 instead
/// (the code before issue #8's per-material coefficient) gives the light drop 1.226 (-38.7 %)
/// and the ratio 0.500: this test fails then.
#[test]
fn two_densities_laplace_pressure_independent_of_density() {
    let drops = run_drop_pair(&resting(), [1.0, 1.0], [1.0, 0.5]);
    let ratio = check_laplace(&drops[1]) / check_laplace(&drops[0]);
    println!("pressure ratio light/heavy {ratio:.4}");
    assert!((ratio - 1.0).abs() < 0.1, "ratio {ratio}");
}
