mod common;
use common::*;
use sph_core::*;
use std::f64::consts::PI;

fn run_drop(nr: Real, model: SurfaceTensionModel, keep: bool, c0: Real, t_end: Real) {
    let s = 1.0 / nr;
    let mut params = zero_g_params(3.0, s, c0);
    if keep { params.fluid.negative_pressure = NegativePressure::Keep; }
    params.fluid.artificial_viscosity = std::env::var("ALPHA").ok().and_then(|v| v.parse().ok()).unwrap_or(0.02);
    params.support_factor = std::env::var("SF").ok().and_then(|v| v.parse().ok()).unwrap_or(2.0);
    params.fluid.viscosity = std::env::var("MU").ok().and_then(|v| v.parse().ok()).unwrap_or(0.0);
    let thr: Real = std::env::var("THR").ok().and_then(|v| v.parse().ok()).unwrap_or(0.5);
    let mut sim = stretched_drop(params, 1.0, std::env::var("EPS").ok().and_then(|v| v.parse().ok()).unwrap_or(0.05));
    let n = sim.particles().len();
    let r_eff = (3.0 * n as Real * s.powi(3) / (4.0 * PI)).cbrt();
    let omega = (8.0 / r_eff.powi(3)).sqrt();
    let period = 2.0 * PI / omega;
    SurfaceTensionConfig { sigma: 1.0, threshold: thr, air_resistance: 0.0, model }.install(&mut sim).unwrap();
    let (mut ts, mut qs) = (vec![], vec![]);
    let t0 = std::time::Instant::now();
    let mut steps = 0;
    while sim.time() < t_end {
        if let Err(e) = sim.step() { println!("  ERROR {e}"); break; }
        steps += 1;
        let m = second_moments(sim.particles());
        ts.push(sim.time());
        qs.push(m[2][2] - 0.5 * (m[0][0] + m[1][1]));
        if steps % 50 == 1 {
            let p = sim.particles();
            let cols = p.find_column("surface").unwrap();
            let gx = p.find_column("colour_grad_x").unwrap(); let gy = p.find_column("colour_grad_y").unwrap(); let gz = p.find_column("colour_grad_z").unwrap();
            let k = p.find_column("curvature").unwrap();
            let h = sim.layers().support[0];
            let nh: Vec<Real> = (0..p.len()).map(|i| Vec3::new(p.column(gx)[i],p.column(gy)[i],p.column(gz)[i]).length()*h).collect();
            let mut hist = [0usize; 12];
            for v in &nh { hist[((v*4.0) as usize).min(11)] += 1; }
            let c = centroid(p);
            let interior: Vec<usize> = (0..p.len()).filter(|&i| (p.x[i]-c).length() < 0.5).collect();
            let pin = interior.iter().map(|&i| p.pressure[i]).sum::<Real>() / interior.len().max(1) as Real;
            let surf: Vec<usize> = (0..p.len()).filter(|&i| p.column(cols)[i] > 0.5).collect();
            let kap = surf.iter().map(|&i| p.column(k)[i]).sum::<Real>() / surf.len().max(1) as Real;
            let rmax = p.x.iter().map(|x| (*x-c).length()).fold(0.0, Real::max);
            let f = (0..p.len()).max_by(|&a,&b| p.v[a].length().partial_cmp(&p.v[b].length()).unwrap()).unwrap();
            let nb = sim.neighbor_lists().of(f).len();
            let vr = p.v[f].dot((p.x[f]-c).normalize());
            println!("    fastest v {:.3} v_r {:.3} |n|h {:.3} kappa {:.3} rho {:.3} r {:.3} surf {} nb {} a {:.3}", p.v[f].length(), vr, nh[f], p.column(k)[f], p.density[f], (p.x[f]-c).length(), p.column(cols)[f], nb, p.a[f].length());
            println!("  t {:.3} KE {:.3e} p_in {:.3} nsurf {} mean kappa {:.3} rmax {:.3} rho[min,max] {:.3} {:.3} |n|h hist(0.25 bins) {:?}", sim.time(), p.kinetic_energy(), pin, surf.len(), kap, rmax,
              p.density.iter().cloned().fold(9e9, Real::min), p.density.iter().cloned().fold(0.0, Real::max), hist);
        }
    }
    let zc = zero_crossings(&ts, &qs);
    let p = sim.particles();
    let surf = p.column(p.find_column("surface").unwrap()).iter().filter(|v| **v > 0.5).count();
    println!("nr {nr} {model} keep {keep} c0 {c0}: n {n} R {r_eff:.4} analytic period {period:.4}; steps {steps} wall {:?}; surface {surf}; KE {:.3e}", t0.elapsed(), p.kinetic_energy());
    println!("  zero crossings {:?}", zc.iter().map(|z| (z*1000.0).round()/1000.0).collect::<Vec<_>>());
    if zc.len() >= 3 { println!("  period from crossings 0-2 {:.4} ratio {:.3}", zc[2]-zc[0], (zc[2]-zc[0])/period); }
    if zc.len() >= 5 { println!("  period from crossings 2-4 {:.4} ratio {:.3}", zc[4]-zc[2], (zc[4]-zc[2])/period); }
    let amp: Vec<_> = qs.iter().step_by(qs.len()/40).map(|q| (q*1e4).round()/1e4).collect();
    println!("  q {:?}", amp);
}

#[test]
fn explore() {
    let nr: Real = std::env::var("NR").ok().and_then(|v| v.parse().ok()).unwrap_or(6.0);
    let c0: Real = std::env::var("C0").ok().and_then(|v| v.parse().ok()).unwrap_or(15.0);
    let t_end: Real = std::env::var("TEND").ok().and_then(|v| v.parse().ok()).unwrap_or(5.0);
    let keep = std::env::var("KEEP").is_ok();
    for m in SurfaceTensionModel::ALL {
        if std::env::var("MODEL").map(|x| x == m.name()).unwrap_or(true) {
            run_drop(nr, m, keep, c0, t_end);
        }
    }
}
