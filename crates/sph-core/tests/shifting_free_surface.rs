//! Particle shifting at a free surface (`sph_core::shifting`): on the Martin & Moyce (1952)
//! dam break (Phil. Trans. R. Soc. A 244:312, `n^2 = 2`, `a = 2.25 in`,
//! `shared/refdata/martin_moyce_1952_surge_front_n2_2_a2.25in_table.csv`), shifting with the
//! free-surface threshold keeps the surge front and the surface layer of the unshifted run;
//! shifting every particle (threshold 0) pushes the surface outwards.

mod common;

use common::reference;
use sph_core::Real;
use sph_core::cases::martin_moyce::{
    REFERENCE, martin_moyce, martin_moyce_sim, surge_error, surge_history,
};
use sph_core::shifting::{ShiftingConfig, ShiftingPass};

/// Surge error to `T = 3`, and the fluid volume `sum m / rho` over the initial volume.
fn run(shifting: Option<Real>) -> Result<(Real, Real), sph_core::StepError> {
    let tank = 0.3;
    let mut sim = martin_moyce_sim(martin_moyce(20, tank), tank);
    if let Some(t) = shifting {
        let c = ShiftingConfig {
            free_surface_divergence: t,
            ..ShiftingConfig::default()
        };
        sim.add_pass(Box::new(ShiftingPass::new(c).unwrap()));
    }
    let v0: Real = volume(&sim);
    let h = surge_history(&mut sim, 3.0, 30)?;
    let err = surge_error(&h, &reference(REFERENCE), 3.0).unwrap();
    Ok((err, volume(&sim) / v0))
}

fn volume(sim: &sph_core::Simulation) -> Real {
    let p = sim.particles();
    p.mass.iter().zip(&p.density).map(|(m, r)| m / r).sum()
}

/// Measured (20 across, `A = 2`, to `T = 3`): unshifted 8.72 % front error, volume 1.018 of
/// the initial; threshold 2.75 8.67 %, 1.028; threshold 2.9 7.65 %, 1.021; every particle
/// shifted: faster than sound (detected) at t = 0.066 s, the surface layer pushed out into
/// the air.
#[test]
fn shifting_keeps_the_free_surface_where_it_is() {
    let (e0, v0) = run(None).expect("the unshifted dam break is stable");
    let guarded = ShiftingConfig::default().free_surface_divergence;
    let (e, v) = run(Some(guarded)).expect("shifting with the free-surface threshold is stable");
    println!(
        "unshifted: front error {:.2} %, volume {v0:.4}; shifted except at the free surface: {:.2} %, {v:.4}",
        100.0 * e0,
        100.0 * e
    );
    assert!(
        e < 0.10,
        "front error {e} (the unshifted run's bound is 0.10)"
    );
    assert!(
        (v - v0).abs() < 0.02,
        "fluid volume {v} of the initial against {v0} unshifted: the surface moved"
    );
    // For the record (not a property of the code under test): without the threshold.
    println!("every particle shifted: {:?}", run(Some(0.0)));
}
