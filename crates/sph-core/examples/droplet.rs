//! Oscillating drop (issue #5) at resolutions too costly for the CI test: the period of the
//! mode-2 oscillation of a drop stretched 5 % along z against Rayleigh's
//! `omega^2 = 8 sigma / (rho R^3)`, and the pressure inside against Laplace's `2 sigma / R`.
//!
//! `cargo run --release -p sph-core --example droplet -- [r_over_s=8] [mu=0] [alpha=1]
//! [support=2.5] [kernel=wendland_c2] [c0=15] [eps=0.05] [t_end=7] [model=brackbill1992]
//! [negative_pressure=keep]`; several `r_over_s=6,8,10` run one after the other.
#![allow(missing_docs)]

#[path = "../tests/common/mod.rs"]
mod common;

use common::droplet::{DropSetup, run_drop};
use sph_core::{KernelKind, NegativePressure, Real, SurfaceTensionModel};

fn main() {
    let mut resolutions = vec![8.0];
    let mut setup = DropSetup::standard(8.0);
    let mut trace = false;
    for arg in std::env::args().skip(1) {
        let (key, value) = arg
            .split_once('=')
            .unwrap_or_else(|| panic!("{arg}: want key=value"));
        let num = || {
            value
                .parse::<Real>()
                .unwrap_or_else(|_| panic!("{arg}: not a number"))
        };
        match key {
            "r_over_s" => {
                resolutions = value.split(',').map(|v| v.parse().unwrap()).collect();
            }
            "trace" => trace = value == "1",
            "mu" => setup.mu = num(),
            "alpha" => setup.alpha = num(),
            "support" => setup.support_factor = num(),
            "c0" => setup.c0 = num(),
            "eps" => setup.eps = num(),
            "t_relax" => setup.t_relax = num(),
            "t_end" => setup.t_end = num(),
            "kernel" => setup.kernel = KernelKind::from_name(value).expect("kernel name"),
            "model" => setup.model = SurfaceTensionModel::from_name(value).expect("model name"),
            "negative_pressure" => {
                setup.negative_pressure = match value {
                    "keep" => NegativePressure::Keep,
                    "clamp" => NegativePressure::Clamp,
                    _ => panic!("{arg}: keep or clamp"),
                }
            }
            _ => panic!("unknown key {key}"),
        }
    }
    println!("{setup:?}");
    for r_over_s in resolutions {
        setup.r_over_s = r_over_s;
        let t0 = std::time::Instant::now();
        let r = run_drop(&setup);
        let crossings: Vec<String> = r.crossings.iter().map(|c| format!("{c:.3}")).collect();
        let pct = |e: Option<Real>| e.map_or("-".into(), |e| format!("{:+.1} %", 100.0 * e));
        println!(
            "R/s {r_over_s}: N {} steps {} ({:.1} s wall); R nominal {:.4}, measured {:.4} \
             (rho_core {:.4}); Rayleigh period {:.4}",
            r.n,
            r.steps,
            t0.elapsed().as_secs_f64(),
            r.r_nominal,
            r.r_eff,
            r.rho_core,
            r.analytic,
        );
        let st = &r.surface;
        println!(
            "  relaxed surface: {} particles, int |grad c| {:.4}, kappa {:.4} (2/R {:.4}), \
             radius {:.4}, CSF force/area {:.3}, MCG03 force/area {:.3} (2 sigma/R {:.3}), \
             MCG03 kappa -lap c/|n| {:.2}",
            st.count,
            st.normal_integral,
            st.kappa,
            2.0 / (3.0 * r.mass / (4.0 * std::f64::consts::PI)).cbrt(),
            st.radius,
            st.csf_per_area,
            st.mueller_per_area,
            2.0 / (3.0 * r.mass / (4.0 * std::f64::consts::PI)).cbrt(),
            st.mueller_kappa,
        );
        if let Some(f) = r.fit {
            println!(
                "  fit: period {:.4} (error {}), decay rate {:.4}, undamped period {:.4} \
                 (error {}), amplitude {:.5}, offset {:.5}, drift {:.2e}, rms {:.2e}",
                2.0 * std::f64::consts::PI / f.omega,
                pct(r.error()),
                f.gamma,
                r.period_undamped().unwrap(),
                pct(r.error_undamped()),
                f.amplitude,
                f.offset,
                f.drift,
                f.rms,
            );
        }
        println!(
            "  crossings [{}]: period {} (error {}); inner pressure {:.3} vs 2 sigma/R {:.3}; \
             shed in relaxation {}, escaped {} (first at {})",
            crossings.join(", "),
            r.period_crossings
                .map_or("none".into(), |p| format!("{p:.4}")),
            pct(r.error_crossings()),
            r.inner_pressure,
            2.0 / r.r_eff,
            r.shed,
            r.escaped,
            r.first_escape.map_or("-".into(), |t| format!("{t:.2}")),
        );
        if trace {
            for (t, q) in &r.samples {
                println!("  t {t:.3}  Q {q:.6}");
            }
        }
    }
}
