//! The oscillating-drop measurement of issue #5, shared by `tests/surface_tension_droplet.rs`
//! and `examples/droplet.rs` (which runs the finer resolutions).
//!
//! Nondimensional fluid: `rho = 1`, `sigma = 1`, `R = 1`, zero gravity. The Rayleigh (1879) /
//! Lamb (1932, §275) mode-2 frequency of an inviscid drop is `omega^2 = 8 sigma / (rho R^3)`
//! (`shared/refdata/analytic_droplet_oscillation_frequencies.csv`, row dim 3, mode 2,
//! rho_out 0: period 2.2214 s).

use super::*;
use sph_core::surface_tension::ColourColumns;
use sph_core::{KernelKind, Material, NegativePressure, SurfaceTensionConfig, SurfaceTensionModel};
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
    ///
    /// `alpha = 1`: with `alpha = 0.2` and no physical viscosity the perturbed drop is not
    /// stable (measured with `examples/droplet.rs alpha=0.2`: the kinetic energy grows from
    /// 0.005 to 0.5 after about 3.5 time units at R/s = 6 and 8, `Q` grows to 0.19 against an
    /// amplitude of 0.025, and 16 resp. 108 particles are thrown off), and `mu = 0.05` does not
    /// stop it at R/s = 8. `t_end = 7`: about three periods for the fit.
    pub fn standard(r_over_s: Real) -> Self {
        Self {
            r_over_s,
            mu: 0.0,
            alpha: 1.0,
            support_factor: 2.5,
            kernel: KernelKind::CubicSpline,
            c0: 15.0,
            eps: 0.05,
            t_relax: 1.0,
            t_end: 7.0,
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
    /// Nominal volume-equivalent radius `(3 N s^3 / (4 pi))^(1/3)`.
    pub r_nominal: Real,
    /// Measured radius `(3 M / (4 pi rho_core))^(1/3)`: the drop's mass `M` over its
    /// measured inner density.
    pub r_eff: Real,
    /// Mass of the drop `M`.
    pub mass: Real,
    /// Mean summation density of the particles within `R/2` of the centroid, over the second
    /// half of the oscillation.
    pub rho_core: Real,
    /// Rayleigh mode-2 period `2 pi / sqrt(8 sigma / (rho R^3))` for the measured drop:
    /// `rho R^3 = 3 M / (4 pi)` whatever the compression, so it needs only the mass.
    pub analytic: Real,
    /// Zero crossings of `Q - Q0`, `Q = Izz - (Ixx + Iyy) / 2` of the drop particles.
    pub crossings: Vec<Real>,
    /// Period from the crossings: `2 (t_last - t_first) / (count - 1)`, `None` below 3.
    pub period_crossings: Option<Real>,
    /// Damped-cosine fit of `Q` after the first eighth of a period.
    pub fit: Option<DampedCosine>,
    /// Time-mean pressure of the particles within `R/2` of the centroid, over the second half.
    pub inner_pressure: Real,
    /// Particles farther than `1.3 R` from the centroid after the relaxation, removed.
    pub shed: usize,
    /// Particles farther than `1.5 R` from the drop's centroid at the end; they are left out
    /// of `Q` from the moment they leave.
    pub escaped: usize,
    /// Time (since the perturbation) the first particle left, if any did.
    pub first_escape: Option<Real>,
    /// The surface force of the relaxed drop, before the perturbation.
    pub surface: SurfaceStats,
    /// Steps taken.
    pub steps: u64,
    /// `(t, Q)` about every 0.05 time units.
    pub samples: Vec<(Real, Real)>,
}

impl DropResult {
    /// Period of the damped-cosine fit, `2 pi / omega`.
    pub fn period(&self) -> Option<Real> {
        self.fit.map(|f| 2.0 * PI / f.omega)
    }

    /// Period of the undamped oscillator the fit implies, `2 pi / sqrt(omega^2 + gamma^2)`:
    /// the inviscid period that a viscous decay `gamma` lengthens (Lamb 1932 §355).
    pub fn period_undamped(&self) -> Option<Real> {
        self.fit.map(|f| 2.0 * PI / f.omega0())
    }

    /// Signed relative error of the fitted period, `None` without a fit.
    pub fn error(&self) -> Option<Real> {
        self.period().map(|p| (p - self.analytic) / self.analytic)
    }

    /// Signed relative error of the undamped period.
    pub fn error_undamped(&self) -> Option<Real> {
        self.period_undamped()
            .map(|p| (p - self.analytic) / self.analytic)
    }

    /// Signed relative error of the crossing period.
    pub fn error_crossings(&self) -> Option<Real> {
        self.period_crossings
            .map(|p| (p - self.analytic) / self.analytic)
    }
}

/// The surface force of the relaxed drop, summed over the particles the colour-field pass
/// flagged (`rho0 = 1`, `sigma = 1`, `R = (3 M / (4 pi))^(1/3)`, weights `w = V |n|`,
/// `V = m / rho0`, radial components `cos = -n^ . r^`).
#[derive(Clone, Copy, Debug)]
pub struct SurfaceStats {
    /// Surface particles.
    pub count: usize,
    /// `sum w / (4 pi R^2)`: the integral of `|grad c|` across the liquid side of the
    /// surface (1/2 for a symmetric kernel in the continuum).
    pub normal_integral: Real,
    /// `w`-weighted mean curvature `kappa` of the CSF model (against `2/R`).
    pub kappa: Real,
    /// `w`-weighted mean distance of the surface particles from the centroid.
    pub radius: Real,
    /// CSF: `sum 2 kappa |n| V cos / (4 pi R^2)` (against `2 sigma / R`).
    pub csf_per_area: Real,
    /// MCG03 eq 19: `sum (-lap c) (m / rho_i) cos / (4 pi R^2)` (against `2 sigma / R`).
    pub mueller_per_area: Real,
    /// Mean `-lap(c) / |n|` of the surface particles, the MCG03 curvature (against `2/R`).
    pub mueller_kappa: Real,
}

/// [`SurfaceStats`] of the drop in `p` with the colour field in `cols`.
pub fn surface_stats(p: &Particles, cols: &ColourColumns) -> SurfaceStats {
    let c = centroid(p);
    let r = (3.0 * p.total_mass() / (4.0 * PI)).cbrt();
    let area = 4.0 * PI * r * r;
    let (kappa, lap) = (p.column(cols.curvature), p.column(cols.laplacian));
    let mut s = SurfaceStats {
        count: 0,
        normal_integral: 0.0,
        kappa: 0.0,
        radius: 0.0,
        csf_per_area: 0.0,
        mueller_per_area: 0.0,
        mueller_kappa: 0.0,
    };
    for i in (0..p.len()).filter(|&i| cols.is_surface(p, i)) {
        let n = cols.grad_of(p, i);
        let (len, d) = (n.length(), p.x[i] - c);
        let cos = -(n / len).dot(d / d.length());
        let w = p.mass[i] * len;
        s.count += 1;
        s.normal_integral += w;
        s.kappa += w * kappa[i];
        s.radius += w * d.length();
        s.csf_per_area += 2.0 * kappa[i] * w * cos;
        s.mueller_per_area += p.mass[i] * (-lap[i]) / p.density[i] * cos;
        s.mueller_kappa += -lap[i] / len;
    }
    s.kappa /= s.normal_integral;
    s.radius /= s.normal_integral;
    s.normal_integral /= area;
    s.csf_per_area /= area;
    s.mueller_per_area /= area;
    s.mueller_kappa /= s.count.max(1) as Real;
    s
}

/// Centroid and mask of the particles within `radius` of the centroid of the particles
/// within `radius` of `guess` (one refinement).
fn drop_members(p: &Particles, guess: Vec3, radius: Real) -> (Vec3, Vec<bool>) {
    let mut c = guess;
    let mut inside = vec![true; p.len()];
    for _ in 0..2 {
        inside = p.x.iter().map(|x| (*x - c).length() < radius).collect();
        let m = sph_core::reduce::sum_idx(p.len(), |i| if inside[i] { p.mass[i] } else { 0.0 });
        c = sph_core::reduce::sum_vec(p.len(), |i| {
            if inside[i] {
                p.x[i] * p.mass[i]
            } else {
                Vec3::ZERO
            }
        }) / m;
    }
    (c, inside)
}

/// `Q = Izz - (Ixx + Iyy) / 2` of the second moments about `c` of the particles in `inside`.
fn quadrupole(p: &Particles, c: Vec3, inside: &[bool]) -> Real {
    let m = sph_core::reduce::sum_idx(p.len(), |i| if inside[i] { p.mass[i] } else { 0.0 });
    sph_core::reduce::sum_idx(p.len(), |i| {
        if inside[i] {
            let d = p.x[i] - c;
            p.mass[i] * (d.z * d.z - 0.5 * (d.x * d.x + d.y * d.y))
        } else {
            0.0
        }
    }) / m
}

/// The parameters of `setup` in a zero-gravity box `[-half, half]^3`.
fn drop_params(setup: &DropSetup, half: Real) -> SimParams {
    let mut params = zero_g_params(half, 1.0 / setup.r_over_s, setup.c0);
    params.support_factor = setup.support_factor;
    params.kernel = setup.kernel;
    params.fluid.viscosity = setup.mu;
    params.fluid.artificial_viscosity = setup.alpha;
    params.fluid.negative_pressure = setup.negative_pressure;
    params
}

/// Installs the colour field and the force of `setup.model` with `sigma = 1` (read only by a
/// single-fluid scene), then relaxes the cut lattice to its own equilibrium shape: velocities
/// damped with time scale 0.05 until `setup.t_relax`.
fn install_and_relax(sim: &mut Simulation, setup: &DropSetup) {
    SurfaceTensionConfig {
        sigma: 1.0,
        threshold: 0.5,
        air_resistance: 0.0,
        model: setup.model,
    }
    .install(sim)
    .unwrap();
    while sim.time() < setup.t_relax {
        let dt = sim.step().unwrap().dt;
        let damp = (-dt / 0.05).exp();
        sim.particles_mut().v.iter_mut().for_each(|v| *v *= damp);
    }
}

/// Runs the stretched drop of `setup` and measures it.
pub fn run_drop(setup: &DropSetup) -> DropResult {
    let s = 1.0 / setup.r_over_s;
    let mut sim = stretched_drop(drop_params(setup, 3.0), 1.0, 0.0);
    let n0 = sim.particles().len();
    let r0 = (3.0 * n0 as Real * s.powi(3) / (4.0 * PI)).cbrt();
    // Relax, then give the drop the mode-2 velocity.
    install_and_relax(&mut sim, setup);
    // Particles the cut lattice sheds while relaxing are not part of the drop: drop them,
    // so that they do not dominate the second moments.
    let (c, keep) = drop_members(sim.particles(), centroid(sim.particles()), 1.3 * r0);
    let shed = keep.iter().filter(|k| !**k).count();
    sim.particles_mut().retain(&keep);
    let cols = ColourColumns::register(sim.particles_mut());
    let surface = surface_stats(sim.particles(), &cols);
    let n = sim.particles().len();
    let r_nominal = (3.0 * n as Real * s.powi(3) / (4.0 * PI)).cbrt();
    let mass = sim.particles().total_mass();
    // Rayleigh: omega^2 = 8 sigma / (rho R^3), rho R^3 = 3 M / (4 pi) (sigma = 1).
    let omega = (8.0 * 4.0 * PI / (3.0 * mass)).sqrt();
    let analytic = 2.0 * PI / omega;
    let all = vec![true; n];
    let q0 = quadrupole(sim.particles(), c, &all);
    let p = sim.particles_mut();
    for (x, v) in p.x.iter().zip(p.v.iter_mut()) {
        let d = *x - c;
        *v = Vec3::new(-0.5 * d.x, -0.5 * d.y, d.z) * (omega * setup.eps);
    }
    let t0 = sim.time();
    let (mut t, mut q) = (vec![], vec![]);
    let (mut p_sum, mut rho_sum, mut p_count) = (0.0, 0.0, 0usize);
    let mut first_escape = None;
    let mut c = c;
    let mut escaped = 0;
    while sim.time() < t0 + setup.t_end {
        sim.step().unwrap();
        let p = sim.particles();
        let (cn, inside) = drop_members(p, c, 1.5 * r_nominal);
        c = cn;
        escaped = inside.iter().filter(|k| !**k).count();
        if escaped > 0 && first_escape.is_none() {
            first_escape = Some(sim.time() - t0);
        }
        t.push(sim.time() - t0);
        q.push(quadrupole(p, c, &inside) - q0);
        if sim.time() > t0 + 0.5 * setup.t_end {
            for i in 0..p.len() {
                if (p.x[i] - c).length() < 0.5 * r_nominal {
                    p_sum += p.pressure[i];
                    rho_sum += p.density[i];
                    p_count += 1;
                }
            }
        }
    }
    let rho_core = rho_sum / p_count.max(1) as Real;
    // Q starts at zero: skip the first eighth of a period.
    let skip = t
        .iter()
        .position(|tk| *tk > 0.125 * analytic)
        .unwrap_or(t.len());
    let crossings: Vec<Real> = zero_crossings(&t[skip..], &q[skip..]);
    let fit = fit_damped_cosine(&t[skip..], &q[skip..], omega);
    let mut samples: Vec<(Real, Real)> = vec![];
    for (tk, qk) in t.iter().zip(&q) {
        if samples.last().is_none_or(|s| *tk >= s.0 + 0.05) {
            samples.push((*tk, *qk));
        }
    }
    let period_crossings = (crossings.len() >= 3).then(|| {
        2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as Real
    });
    DropResult {
        n,
        r_nominal,
        mass,
        r_eff: (3.0 * mass / (4.0 * PI * rho_core)).cbrt(),
        rho_core,
        analytic,
        crossings,
        period_crossings,
        fit,
        inner_pressure: p_sum / p_count.max(1) as Real,
        shed,
        escaped,
        first_escape,
        surface,
        steps: sim.step_count(),
        samples,
    }
}

/// What one resting drop of [`run_drop_pair`] measured.
#[derive(Clone, Copy, Debug)]
pub struct RestingDrop {
    /// Its material's surface tension coefficient `sigma_k`.
    pub sigma: Real,
    /// Particles of the drop (after the relaxation).
    pub n: usize,
    /// Measured radius `(3 M / (4 pi rho_core))^(1/3)`, as [`DropResult::r_eff`].
    pub r_eff: Real,
    /// Mean summation density of the particles within `R/2` of the drop's centroid.
    pub rho_core: Real,
    /// Its material's rest density `rho0_k`.
    pub rho0: Real,
    /// Time-mean pressure of the particles within `R/2` of the drop's centroid, over the
    /// second half of the run after the relaxation (the air outside is at 0).
    pub inner_pressure: Real,
    /// Particles farther than `1.5 R` from the drop's centroid at the end.
    pub escaped: usize,
}

/// Two drops of radius 1 (cut from the lattice of [`cube`], centres at `x = -+1.75`: the
/// gap of 1.5 is more than three supports, so they never interact), of two materials with
/// surface tension `sigma[k]` and rest density `rho0[k]` (the scene's reference density is
/// 1), relaxed as in [`run_drop`] (particles farther than `1.3 R` then removed), then left at
/// rest for `setup.t_end`.
pub fn run_drop_pair(setup: &DropSetup, sigma: [Real; 2], rho0: [Real; 2]) -> [RestingDrop; 2] {
    let mut params = drop_params(setup, 3.5);
    let s = params.spacing;
    params.materials = (0..2)
        .map(|k| Material {
            name: format!("material {k}"),
            rest_density: rho0[k],
            viscosity: params.fluid.viscosity,
            surface_tension: sigma[k],
            colour: [0, 0, 0],
        })
        .collect();
    // Centres a whole number of spacings from the origin: each drop is cut as `cube` cuts.
    let centre = |k: usize| Vec3::new((1.75 / s).round() * s * [-1.0, 1.0][k], 0.0, 0.0);
    let a = ((1.0 / s).ceil() + 1.0) * s;
    let mut b = SimulationBuilder::new(params);
    for k in 0..2 {
        b = b.fluid_block(FluidBlock {
            min: centre(k) - Vec3::splat(a),
            max: centre(k) + Vec3::splat(a),
            layer: Layer::Large,
            velocity: Vec3::ZERO,
            material: k as u16,
        });
    }
    let mut sim = b.build().expect("two-drop scene builds");
    let p = sim.particles_mut();
    let keep: Vec<bool> = (0..p.len())
        .map(|i| (p.x[i] - centre(p.material[i] as usize)).length() < 1.0)
        .collect();
    p.retain(&keep);
    let n0 = sim.particles().len() / 2;
    let r0 = (3.0 * n0 as Real * s.powi(3) / (4.0 * PI)).cbrt();
    install_and_relax(&mut sim, setup);
    let members = |p: &Particles, c: [Vec3; 2], radius: Real| {
        let m = [0, 1].map(|k| drop_members(p, c[k], radius));
        ([m[0].0, m[1].0], [m[0].1.clone(), m[1].1.clone()])
    };
    let (mut c, inside) = members(sim.particles(), [centre(0), centre(1)], 1.3 * r0);
    let keep: Vec<bool> = (0..sim.particles().len())
        .map(|i| inside[0][i] || inside[1][i])
        .collect();
    sim.particles_mut().retain(&keep);
    let p = sim.particles();
    let n = [0, 1].map(|k| p.material.iter().filter(|m| **m == k).count());
    let mass = [0, 1].map(|k| {
        sph_core::reduce::sum_idx(
            p.len(),
            |i| {
                if p.material[i] == k { p.mass[i] } else { 0.0 }
            },
        )
    });
    let r_nominal = n.map(|n| (3.0 * n as Real * s.powi(3) / (4.0 * PI)).cbrt());
    let t0 = sim.time();
    let (mut p_sum, mut rho_sum, mut count) = ([0.0; 2], [0.0; 2], [0usize; 2]);
    let mut escaped = [0; 2];
    while sim.time() < t0 + setup.t_end {
        sim.step().unwrap();
        let p = sim.particles();
        let (cn, inside) = members(p, c, 1.5 * r_nominal[0].max(r_nominal[1]));
        c = cn;
        for k in 0..2 {
            let own = |i: usize| p.material[i] as usize == k;
            escaped[k] = (0..p.len()).filter(|&i| own(i) && !inside[k][i]).count();
            if sim.time() > t0 + 0.5 * setup.t_end {
                for i in (0..p.len()).filter(|&i| own(i)) {
                    if (p.x[i] - c[k]).length() < 0.5 * r_nominal[k] {
                        p_sum[k] += p.pressure[i];
                        rho_sum[k] += p.density[i];
                        count[k] += 1;
                    }
                }
            }
        }
    }
    [0, 1].map(|k| {
        let rho_core = rho_sum[k] / count[k].max(1) as Real;
        RestingDrop {
            sigma: sigma[k],
            n: n[k],
            r_eff: (3.0 * mass[k] / (4.0 * PI * rho_core)).cbrt(),
            rho_core,
            rho0: rho0[k],
            inner_pressure: p_sum[k] / count[k].max(1) as Real,
            escaped: escaped[k],
        }
    })
}
