//! The Taylor–Green vortex at Re = 100 ([`sph_core::cases::taylor_green`]) with a chosen
//! remedy for its collapse: prints the decay history and the mean relative error against
//! `shared/refdata/analytic_taylor_green_2d_Re100.csv` (the measure of `sph bench accuracy`).
//!
//! `cargo run --release -p sph-core --example taylor_green -- ACROSS [SUPPORT] [A] [PB]`:
//! particles over `L` (default 20), the support in spacings (default the case's 4), the
//! shifting coefficient (default the case's 4; 0: no shifting) and a background pressure in
//! units of `rho0 U^2` (default 0). `-- 20 2 0` is the case without a remedy.

use sph_core::Domain;
use sph_core::Vec3;
use sph_core::cases::{REFDATA_DIR, Table, taylor_green};
use sph_core::shifting::{ShiftingConfig, ShiftingPass};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("numbers: ACROSS [SUPPORT] [A] [PB]"))
        .collect();
    let arg = |k: usize, default: f64| args.get(k).copied().unwrap_or(default);
    let across = arg(0, 20.0) as usize;
    let (support, a, pb) = (
        arg(1, taylor_green::SUPPORT_FACTOR),
        arg(2, taylor_green::SHIFTING.coefficient),
        arg(3, 0.0),
    );
    let mut p = taylor_green::params(across);
    p.support_factor = support;
    let slab = (2.0 * support).ceil().max(4.0) * p.spacing;
    let l = taylor_green::L;
    p.domain = Domain::new(Vec3::ZERO, Vec3::new(l, l, slab)).with_periodic([true; 3]);
    p.fluid.background_pressure = pb * p.fluid.rest_density * taylor_green::U.powi(2);
    let mut sim = taylor_green::unshifted_vortex(p);
    if a > 0.0 {
        let c = ShiftingConfig {
            coefficient: a,
            ..taylor_green::SHIFTING
        };
        sim.add_pass(Box::new(ShiftingPass::new(c).expect("valid shifting")));
    }
    let text = std::fs::read_to_string(format!("{REFDATA_DIR}/{}", taylor_green::REFERENCE))
        .expect("reference table");
    let reference = Table::parse(&text).expect("reference parses");
    let t = std::time::Instant::now();
    let h = taylor_green::decay_history(&mut sim, 0.5, 10).expect("stable run");
    for (t, e) in &h {
        println!("t {t:.3} KE/KE0 {e:.4}");
    }
    let err = taylor_green::decay_error(&h, &reference).expect("columns");
    println!(
        "across {across}, support {support} spacings, shifting A = {a}, p_b = {pb} rho0 U^2: {} particles, {} steps, {:.1} s, error {:.4}",
        sim.particles().len(),
        sim.step_count(),
        t.elapsed().as_secs_f64(),
        err
    );
}
