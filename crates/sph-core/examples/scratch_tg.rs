use sph_core::cases::{REFDATA_DIR, Table, taylor_green as tg};
fn main() {
    let a: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|x| x.parse().ok())
        .collect();
    let across = a.first().copied().unwrap_or(20);
    let t_end = a.get(1).copied().unwrap_or(50) as f64 / 100.0;
    let text = std::fs::read_to_string(format!("{REFDATA_DIR}/{}", tg::REFERENCE)).unwrap();
    let r = Table::parse(&text).unwrap();
    let mut pr = tg::params(across);
    if std::env::var("CLAMP").is_ok() {
        pr.fluid.negative_pressure = sph_core::NegativePressure::Clamp;
    }
    if let Ok(b) = std::env::var("AV") {
        pr.fluid.artificial_viscosity = b.parse().unwrap();
    }
    if let Ok(b) = std::env::var("C0") {
        pr.fluid.speed_of_sound = b.parse().unwrap();
    }
    if let Ok(b) = std::env::var("MU") {
        pr.fluid.viscosity = b.parse().unwrap();
    }
    if let Ok(b) = std::env::var("SF") {
        pr.support_factor = b.parse().unwrap();
    }
    if std::env::var("CUBIC").is_ok() {
        pr.kernel = sph_core::KernelKind::CubicSpline;
    }
    let mut sim = tg::vortex(pr);
    let t = std::time::Instant::now();
    let ke0 = tg::kinetic_energy(&sim);
    let mut h = vec![(0.0, 1.0)];
    for k in 1..=10 {
        let r = sim.run_until(t_end * k as f64 / 10.0).unwrap().unwrap();
        let e = tg::kinetic_energy(&sim) / ke0;
        h.push((sim.time(), e));
        println!(
            "{:.3} KE {e:.4} ref {:.4} maxv {:.3} dens_err {:.4} comp {:.4} n {}",
            sim.time(),
            (-16.0 * std::f64::consts::PI.powi(2) * 0.01 * sim.time()).exp(),
            r.max_speed,
            r.mean_density_error,
            r.max_compression,
            sim.particles().len()
        );
    }
    println!(
        "{} particles {} steps {:.2}s err {:.4}",
        sim.particles().len(),
        sim.step_count(),
        t.elapsed().as_secs_f64(),
        tg::decay_error(&h, &r).unwrap()
    );
}
