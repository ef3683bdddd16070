//! The oscillating-drop measurement of issue #5, shared by `tests/surface_tension_droplet.rs`
//! and `examples/droplet.rs` (which runs the finer resolutions).
//!
//! Nondimensional fluid: `rho = 1`, `sigma = 1`, `R = 1`, zero gravity. The Rayleigh (1879) /
//! Lamb (1932, §275) mode-2 frequency of an inviscid drop is `omega^2 = 8 sigma / (rho R^3)`
//! (`shared/refdata/analytic_droplet_oscillation_frequencies.csv`, row dim 3, mode 2,
//! rho_out 0: period 2.2214 s).

use super::*;
use sph_core::{KernelKind, NegativePressure, SurfaceTensionConfig, SurfaceTensionModel};
use std::f64::consts::PI;

/// Everything one drop run is set up with.
#[derive(Clone, Copy, Debug)]
pub struct DropSetup {
    /// Particles per radius `R / s`.
    pub r_over_s: Real,
    /// Dynamic viscosity `mu` (nondimensional).
    pub mu: Real,
    /// Monaghan artificial viscosity `alpha`.
    pub alpha: Real,
    /// Support radius over spacing.
    pub support_factor: Real,
    /// Kernel.
    pub kernel: KernelKind,
    /// Speed of sound `c0`.
    pub c0: Real,
    /// Amplitude of the mode-2 perturbation: after relaxation the drop gets the velocity
    /// `omega eps (-x/2, -y/2, z)`, which stretches it to about `z (1 + eps)`.
    pub eps: Real,
    /// Relaxation time before the perturbation (velocities damped with time scale 0.05).
    pub t_relax: Real,
    /// Simulated time.
    pub t_end: Real,
    /// Surface-tension model.
    pub model: SurfaceTensionModel,
    /// Treatment of negative pressure.
    pub negative_pressure: NegativePressure,
}

impl DropSetup {
    /// The set-up of the CI test at `r_over_s` particles per radius.
    pub fn standard(r_over_s: Real) -> Self {
        Self {
            r_over_s,
            mu: 0.0,
            alpha: 0.2,
            support_factor: 2.5,
            kernel: KernelKind::CubicSpline,
            c0: 15.0,
            eps: 0.05,
            t_relax: 1.0,
            t_end: 4.0,
            model: SurfaceTensionModel::Brackbill1992,
            negative_pressure: NegativePressure::Clamp,
        }
    }
}

/// What one drop run measured.
#[derive(Clone, Debug)]
pub struct DropResult {
    /// Particles of the drop (after the relaxation).
    pub n: usize,
    /// Volume-equivalent radius `(3 N s^3 / (4 pi))^(1/3)`.
    pub r_eff: Real,
    /// Rayleigh mode-2 period for `r_eff`.
    pub analytic: Real,
    /// Zero crossings of `Q = Izz - (Ixx + Iyy) / 2`.
    pub crossings: Vec<Real>,
    /// Period from the crossings: `2 (t_last - t_first) / (count - 1)`, `None` below 3.
    pub period: Option<Real>,
    /// Time-mean pressure of the particles within `R/2` of the centroid, over the second half.
    pub inner_pressure: Real,
    /// Particles farther than `1.3 R` from the centroid after the relaxation, removed.
    pub shed: usize,
    /// Particles farther than `1.5 R` from the centroid at the end.
    pub escaped: usize,
    /// Steps taken.
    pub steps: u64,
    /// `(t, Q)` about every 0.05 time units.
    pub samples: Vec<(Real, Real)>,
}

impl DropResult {
    /// Relative period error, `None` without a period.
    pub fn error(&self) -> Option<Real> {
        self.period
            .map(|p| (p - self.analytic).abs() / self.analytic)
    }
}

/// Runs the stretched drop of `setup` and measures it.
pub fn run_drop(setup: &DropSetup) -> DropResult {
    let s = 1.0 / setup.r_over_s;
    let mut params = zero_g_params(3.0, s, setup.c0);
    params.support_factor = setup.support_factor;
    params.kernel = setup.kernel;
    params.fluid.viscosity = setup.mu;
    params.fluid.artificial_viscosity = setup.alpha;
    params.fluid.negative_pressure = setup.negative_pressure;
    let mut sim = stretched_drop(params, 1.0, 0.0);
    let n0 = sim.particles().len();
    let r_eff = (3.0 * n0 as Real * s.powi(3) / (4.0 * PI)).cbrt();
    SurfaceTensionConfig {
        sigma: 1.0,
        threshold: 0.5,
        air_resistance: 0.0,
        model: setup.model,
    }
    .install(&mut sim)
    .unwrap();
    let quad = |p: &Particles| {
        let m = second_moments(p);
        m[2][2] - 0.5 * (m[0][0] + m[1][1])
    };
    // Relax the cut lattice to its own equilibrium shape, then give it the mode-2 velocity.
    while sim.time() < setup.t_relax {
        let dt = sim.step().unwrap().dt;
        let damp = (-dt / 0.05).exp();
        sim.particles_mut().v.iter_mut().for_each(|v| *v *= damp);
    }
    // Particles the cut lattice sheds while relaxing are not part of the drop: drop them,
    // so that they do not dominate the second moments.
    let c = centroid(sim.particles());
    let keep: Vec<bool> = sim
        .particles()
        .x
        .iter()
        .map(|x| (*x - c).length() < 1.3 * r_eff)
        .collect();
    let shed = keep.iter().filter(|k| !**k).count();
    sim.particles_mut().retain(&keep);
    let n = sim.particles().len();
    let r_eff = (3.0 * n as Real * s.powi(3) / (4.0 * PI)).cbrt();
    let analytic = 2.0 * PI / (8.0 / r_eff.powi(3)).sqrt();
    let q0 = quad(sim.particles());
    let omega = (8.0 / r_eff.powi(3)).sqrt();
    let c = centroid(sim.particles());
    let p = sim.particles_mut();
    for (x, v) in p.x.iter().zip(p.v.iter_mut()) {
        let d = *x - c;
        *v = Vec3::new(-0.5 * d.x, -0.5 * d.y, d.z) * (omega * setup.eps);
    }
    let t0 = sim.time();
    let (mut t, mut q) = (vec![], vec![]);
    let (mut p_sum, mut p_count) = (0.0, 0usize);
    while sim.time() < t0 + setup.t_end {
        sim.step().unwrap();
        let p = sim.particles();
        t.push(sim.time() - t0);
        q.push(quad(p) - q0);
        if sim.time() > t0 + 0.5 * setup.t_end {
            let c = centroid(p);
            for i in 0..p.len() {
                if (p.x[i] - c).length() < 0.5 * r_eff {
                    p_sum += p.pressure[i];
                    p_count += 1;
                }
            }
        }
    }
    // Q starts at zero: skip the first eighth of a period.
    let skip = t
        .iter()
        .position(|tk| *tk > 0.125 * analytic)
        .unwrap_or(t.len());
    let crossings: Vec<Real> = zero_crossings(&t[skip..], &q[skip..]);
    let mut samples: Vec<(Real, Real)> = vec![];
    for (tk, qk) in t.iter().zip(&q) {
        if samples.last().is_none_or(|s| *tk >= s.0 + 0.05) {
            samples.push((*tk, *qk));
        }
    }
    let period = (crossings.len() >= 3).then(|| {
        2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as Real
    });
    let p = sim.particles();
    let c = centroid(p);
    let escaped =
        p.x.iter()
            .filter(|x| (**x - c).length() > 1.5 * r_eff)
            .count();
    DropResult {
        n,
        r_eff,
        analytic,
        crossings,
        period,
        inner_pressure: p_sum / p_count.max(1) as Real,
        shed,
        escaped,
        steps: sim.step_count(),
        samples,
    }
}
