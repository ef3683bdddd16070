//! Hydrostatic tank: pressure against `p = rho0 g (H - z)`
//! (`shared/refdata/analytic_hydrostatic_pysph_tank.csv`, pysph `hydrostatic_tank.py` after
//! Adami, Hu & Adams 2012, J. Comput. Phys. 231:7057, §6).

mod common;

use common::{hydrostatic_tank, interp, read_csv};
use sph_core::{Real, Simulation};

struct Measured {
    rms_pressure: Real,
    mean_density_error: Real,
    max_speed: Real,
}

fn settle_and_measure(sim: &mut Simulation, depth: Real, t_end: Real) -> Measured {
    let (_, rows) = read_csv("analytic_hydrostatic_pysph_tank.csv");
    // The table is for H = 0.9; it is used in the scaled form p/(rho g H) against z/H.
    let zh: Vec<Real> = rows.iter().map(|r| r[0] / 0.9).collect();
    let ph: Vec<Real> = rows.iter().map(|r| r[2]).collect();
    sim.run_until(t_end).unwrap();
    let p = sim.particles();
    let rho0 = sim.params().fluid.rest_density;
    let g = sim.params().gravity.length();
    let n = p.len() as Real;
    let mut sq = 0.0;
    for i in 0..p.len() {
        let exact = interp(&zh, &ph, p.x[i].z / depth);
        let err = p.pressure[i] / (rho0 * g * depth) - exact;
        sq += err * err;
    }
    let mean_density_error = p
        .density
        .iter()
        .map(|r| (r / rho0 - 1.0).abs())
        .sum::<Real>()
        / n;
    let max_speed = p.v.iter().map(|v| v.length()).fold(0.0, Real::max);
    Measured {
        rms_pressure: (sq / n).sqrt(),
        mean_density_error,
        max_speed,
    }
}

#[test]
fn still_tank_matches_hydrostatic_pressure() {
    let depth = 0.9;
    let mut sim = hydrostatic_tank(0.03, 1.0, depth, false);
    let m = settle_and_measure(&mut sim, depth, 8.0);
    let vref = (1.0f64 * depth).sqrt();
    println!(
        "uniform tank: {} particles, RMS pressure error {:.4}, mean density error {:.5}, max speed {:.5} ({:.3} % of sqrt(gH))",
        sim.particles().len(),
        m.rms_pressure,
        m.mean_density_error,
        m.max_speed,
        100.0 * m.max_speed / vref
    );
    assert!(
        m.rms_pressure < 0.02,
        "RMS pressure error {}",
        m.rms_pressure
    );
    assert!(
        m.mean_density_error < 0.01,
        "mean density error {}",
        m.mean_density_error
    );
    assert!(m.max_speed < 0.01 * vref, "spurious speed {}", m.max_speed);
}
