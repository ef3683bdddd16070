//! Multi-fluid SPH (issue #8; `sph_core::multifluid`, density by the continuity equation of
//! `sph_core::continuity`, the default of multi-fluid scenes; `MF_DENSITY=summation` runs the
//! Solenthaler & Pajarola 2008 number density instead) against references:
//!
//! - Rayleigh–Taylor instability: early growth rate against linear theory,
//!   `sigma = sqrt(A k g tanh(k d))` (Chandrasekhar 1961, *Hydrodynamic and Hydromagnetic
//!   Stability*, §92; `tanh(k d)` for walls at the distance `d` from the interface) with the
//!   viscous correction `sigma_nu = sqrt(sigma^2 + nu^2 k^4) - nu k^2` (Duff, Harlow & Hirt
//!   1962, Phys. Fluids 5:417, for equal kinematic viscosities);
//! - a still two-layer tank: pressure against the hydrostatic profile of two layers,
//!   `p = rho_l g (H - z)` above the interface and `rho_l g H_l + rho_h g (z_i - z)` below
//!   (the single-fluid reference is `shared/refdata/analytic_hydrostatic_pysph_tank.csv`; the
//!   same set-up as `hydrostatic.rs`, after Adami, Hu & Adams 2012, §6), a flat interface and no
//!   mixing;
//! - one material declared or none: bitwise the same run (also with surface tension); 1, 2 and 4
//!   threads: bitwise the same;
//! - surface tension per material: a material with `surface_tension = 0` gets no force (the
//!   Laplace pressure of two materials is in `surface_tension_droplet.rs`).

use sph_core::multifluid::rayleigh_taylor_mode;
use sph_core::{
    DensityMethod, Domain, FluidBlock, KernelKind, Layer, Material, NegativePressure, Particles,
    Real, SimParams, Simulation, SimulationBuilder, Solid, SurfaceTensionConfig,
    SurfaceTensionModel, TimeStepping, Vec3,
};
use std::f64::consts::PI;

fn material(name: &str, rest_density: Real, viscosity: Real) -> Material {
    Material {
        name: name.into(),
        rest_density,
        viscosity,
        surface_tension: 0.0,
        colour: [0, 0, 0],
    }
}

fn block(min: Vec3, max: Vec3, material: u16) -> FluidBlock {
    FluidBlock {
        min,
        max,
        layer: Layer::Large,
        velocity: Vec3::ZERO,
        material,
    }
}

/// Wendland C2 at 3 spacings, the kernel that meets 2 % in `hydrostatic.rs`.
fn wendland(p: &mut SimParams) {
    p.kernel = KernelKind::WendlandC2;
    p.support_factor = 3.0;
}

/// `default`, or the density method `MF_DENSITY` names (`summation`, `continuity`): the tests'
/// numbers for the other method are measured with it.
fn density_method(default: DensityMethod) -> DensityMethod {
    match std::env::var("MF_DENSITY").as_deref() {
        Ok("summation") => DensityMethod::Summation,
        Ok("continuity") => DensityMethod::CONTINUITY,
        Ok(other) => panic!("MF_DENSITY={other}: summation or continuity"),
        Err(_) => default,
    }
}

/// Thickness of the periodic y slab: two supports, a whole number of spacings.
fn slab(spacing: Real) -> Real {
    6.0 * spacing
}

// ---------------------------------------------------------------------------------------------
// Rayleigh–Taylor

/// The Rayleigh–Taylor set-up: one wavelength `lambda = 1` periodic in x, a thin periodic y
/// slab, walls at `z = 0` and `z = 2 d` (`d = 1`), light fluid (density 1) below the heavy one
/// (density `ratio`) with the interface at `z = d`, `g = 1`, kinematic viscosity `nu` in both.
struct RayleighTaylor {
    ratio: Real,
    nu: Real,
    w0: Real,
}

const RT_DEPTH: Real = 0.5;

impl RayleighTaylor {
    fn k(&self) -> Real {
        2.0 * PI
    }

    fn atwood(&self) -> Real {
        (self.ratio - 1.0) / (self.ratio + 1.0)
    }

    /// Linear theory with the viscous correction (module docs).
    fn theory(&self) -> Real {
        let k = self.k();
        let s2 = self.atwood() * k * (k * RT_DEPTH).tanh();
        (s2 + self.nu * self.nu * k.powi(4)).sqrt() - self.nu * k * k
    }

    fn build(&self, across: usize) -> Simulation {
        let s = 1.0 / across as Real;
        let (h, w) = (2.0 * RT_DEPTH, slab(s));
        let margin = 4.0 * s;
        let domain = Domain::new(Vec3::new(0.0, 0.0, -margin), Vec3::new(1.0, w, h + margin))
            .with_periodic([true, true, false]);
        let mut p = SimParams::new(domain, s);
        wendland(&mut p);
        p.gravity = Vec3::new(0.0, 0.0, -1.0);
        p.fluid.speed_of_sound = 10.0 * h.sqrt();
        p.fluid.artificial_viscosity = 0.0;
        p.fluid.negative_pressure = if std::env::var("RT_CLAMP").is_ok() {
            NegativePressure::Clamp
        } else {
            NegativePressure::Keep
        };
        p.density_method = density_method(DensityMethod::CONTINUITY);
        if let Ok(a) = std::env::var("RT_ALPHA") {
            p.fluid.artificial_viscosity = a.parse().unwrap();
        }
        // Reference material: the densest.
        p.fluid.rest_density = self.ratio;
        p.fluid.viscosity = self.ratio * self.nu;
        p.materials = vec![
            material("light", 1.0, self.nu),
            material("heavy", self.ratio, self.ratio * self.nu),
        ];
        let mut sim = SimulationBuilder::new(p)
            .fluid_block(block(Vec3::ZERO, Vec3::new(1.0, w, RT_DEPTH), 0))
            .fluid_block(block(
                Vec3::new(0.0, 0.0, RT_DEPTH),
                Vec3::new(1.0, w, h),
                1,
            ))
            .solid(Solid::Tank {
                min: Vec3::ZERO,
                max: Vec3::new(1.0, w, h),
                open_top: false,
            })
            .build()
            .unwrap();
        for i in 0..sim.particles().len() {
            let x = sim.particles().x[i];
            sim.particles_mut().v[i] = rayleigh_taylor_mode(x, self.w0, 1.0, RT_DEPTH);
        }
        sim
    }

    /// Amplitude `eta` of the mode in the Lagrangian vertical displacement: the
    /// least-squares projection of `z_i(t) - z_i(0)` onto `cos(k x_i(0)) e^{-k|z_i(0) - d|}`
    /// (initial positions `x0` by id). The displacement integrates the velocity, so it averages
    /// out the acoustic noise of weakly compressible SPH that the velocity carries; a uniform
    /// (acoustic, hydrostatic) settling of the columns is orthogonal to the mode.
    fn amplitude(&self, p: &Particles, x0: &[Vec3]) -> Real {
        let k = self.k();
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..p.len() {
            let o = x0[p.id[i].0 as usize];
            let shape = (k * o.x).cos() * (-k * (o.z - RT_DEPTH).abs()).exp();
            num += (p.x[i].z - o.z) * shape;
            den += shape * shape;
        }
        num / den
    }
}

/// `sigma` of `eta(t) = a sinh(sigma t)` fitted to `(t, eta)` by least squares in `ln eta`
/// (`a` fitted too), by golden-section search on `sigma`.
fn fit_sinh(samples: &[(Real, Real)]) -> Real {
    let cost = |sigma: Real| {
        let r: Vec<Real> = samples
            .iter()
            .map(|(t, eta)| eta.abs().ln() - (sigma * t).sinh().ln())
            .collect();
        let mean = r.iter().sum::<Real>() / r.len() as Real;
        r.iter().map(|x| (x - mean).powi(2)).sum::<Real>()
    };
    let (mut a, mut b) = (0.01, 10.0);
    let g = (5.0_f64.sqrt() - 1.0) / 2.0;
    for _ in 0..100 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if cost(c) < cost(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

/// Runs the instability to `sigma t = 2.2` (amplitude `k eta` about 0.2, still linear) and
/// returns the fitted and the theoretical rate.
fn rayleigh_taylor_rate(rt: &RayleighTaylor, across: usize) -> (Real, Real) {
    let mut sim = rt.build(across);
    let theory = rt.theory();
    let t_end = 2.2 / theory;
    let mut x0 = vec![Vec3::ZERO; sim.particles().len()];
    for (x, id) in sim.particles().x.iter().zip(&sim.particles().id) {
        x0[id.0 as usize] = *x;
    }
    let mut samples = Vec::new();
    let every = t_end / 40.0;
    let mut next = every;
    while sim.time() < t_end {
        sim.step().unwrap();
        if sim.time() >= next {
            samples.push((sim.time(), rt.amplitude(sim.particles(), &x0)));
            next += every;
        }
    }
    let sigma = fit_sinh(&samples);
    let (t, eta) = *samples.last().unwrap();
    if std::env::var("RT_SAMPLES").is_ok() {
        for (t, e) in &samples {
            println!(
                "  t {t:.4}  eta {e:.5}  theory {:.5}",
                rt.w0 / theory * (theory * t).sinh()
            );
        }
    }
    println!(
        "Rayleigh-Taylor ratio {} (A = {:.3}), {across} per wavelength, {} particles: sigma = {sigma:.4}, theory {theory:.4} (inviscid {:.4}), error {:+.1} %; eta at t = {t:.3}: {eta:.4} (theory {:.4}, k eta {:.2})",
        rt.ratio,
        rt.atwood(),
        sim.particles().len(),
        (rt.atwood() * rt.k() * (rt.k() * RT_DEPTH).tanh()).sqrt(),
        100.0 * (sigma / theory - 1.0),
        rt.w0 / theory * (theory * t).sinh(),
        rt.k() * eta,
    );
    (sigma, theory)
}

const RT: RayleighTaylor = RayleighTaylor {
    ratio: 3.0,
    nu: 5e-3,
    w0: 0.01,
};

/// Issue #8: the early growth rate within 20 % of linear theory, at 20 particles per
/// wavelength (the CI resolution; 30 in `rayleigh_taylor_growth_rate_fine`). Measured
/// (continuity density): sigma 1.592 against 1.583 (+0.6 %); with the number-density
/// summation (`MF_DENSITY=summation`) 1.411 (-10.8 %).
#[test]
fn rayleigh_taylor_growth_rate() {
    let (sigma, theory) = rayleigh_taylor_rate(&RT, 20);
    assert!(
        (sigma / theory - 1.0).abs() < 0.2,
        "sigma {sigma}, theory {theory}"
    );
}

/// The second resolution of the issue (30 per wavelength, about 3 times the cost). Measured:
/// sigma 1.391 (-12.1 %; summation 1.399, -11.6 %): the finer lattice does not converge
/// towards theory here; not understood (the slab is 6 spacings thick at either resolution,
/// so it is thinner at 30).
#[test]
#[ignore = "long: about 3 times the CI resolution; run with --ignored"]
fn rayleigh_taylor_growth_rate_fine() {
    let (sigma, theory) = rayleigh_taylor_rate(&RT, 30);
    assert!(
        (sigma / theory - 1.0).abs() < 0.2,
        "sigma {sigma}, theory {theory}"
    );
}

// ---------------------------------------------------------------------------------------------
// Still two-layer tank

/// Depth of the tank (m), each layer half of it; `|g| = 1`.
const TANK_DEPTH: Real = 0.9;

/// A still tank, heavy "water" (1000 kg/m^3) below and "oil" (`1000 / ratio`) above, as the
/// single-fluid tank of `hydrostatic.rs` (Wendland C2 at 3 spacings, `c0 = 10 sqrt(g H)`,
/// Re = sqrt(gH) H / nu = 100 in both layers, gravity ramped in over 2 sqrt(H/g)), as a thin
/// slab periodic in y. `spacing` is the lattice spacing of `layer`, whose particles fill the
/// tank: Large, or Small (then the walls are sampled at the Large spacing `cbrt(3)` times
/// larger, and the slab and width are snapped by `cases::hydrostatic::tank_extent` so both
/// lattices tile them).
fn two_layer_tank(spacing: Real, width: Real, ratio: Real, layer: Layer) -> Simulation {
    let depth = TANK_DEPTH;
    let large = match layer {
        Layer::Large => spacing,
        Layer::Small => spacing * 3f64.cbrt(),
    };
    let (w, width) = match layer {
        Layer::Large => (slab(spacing), width),
        Layer::Small => sph_core::cases::hydrostatic::tank_extent(large, width, true),
    };
    let margin = 4.0 * large;
    let domain = Domain::new(
        Vec3::new(-margin, 0.0, -margin),
        Vec3::new(width + margin, w, depth * 1.4 + margin),
    )
    .with_periodic([false, true, false]);
    let mut p = SimParams::new(domain, large);
    wendland(&mut p);
    p.gravity = Vec3::new(0.0, 0.0, -1.0);
    let vref = depth.sqrt();
    p.fluid.speed_of_sound = 10.0 * vref;
    let nu = vref * depth / 100.0;
    p.fluid.artificial_viscosity = 0.0;
    p.gravity_ramp = 2.0 * depth.sqrt();
    p.density_method = density_method(DensityMethod::CONTINUITY);
    p.fluid.rest_density = 1000.0;
    p.fluid.viscosity = 1000.0 * nu;
    p.materials = vec![
        material("water", 1000.0, 1000.0 * nu),
        material("oil", 1000.0 / ratio, 1000.0 / ratio * nu),
    ];
    let rows = (0.5 * depth / spacing).round() * spacing;
    SimulationBuilder::new(p)
        .fluid_block(FluidBlock {
            layer,
            ..block(Vec3::ZERO, Vec3::new(width, w, rows), 0)
        })
        .fluid_block(FluidBlock {
            layer,
            ..block(Vec3::new(0.0, 0.0, rows), Vec3::new(width, w, depth), 1)
        })
        .solid(Solid::Tank {
            min: Vec3::ZERO,
            max: Vec3::new(width, w, depth * 1.4),
            open_top: true,
        })
        .build()
        .unwrap()
}

/// What the tank test measures of one layer.
#[derive(Debug)]
struct Layered {
    /// RMS of `(p - p_exact) / p_floor`, `p_floor` the exact pressure at the floor.
    rms_floor: Real,
    /// RMS of `(p - p_exact) / (rho_k g H_k)`, the layer's own pressure increment.
    rms_own: Real,
    /// Mean of `(p - p_exact) / (rho_k g H_k)`.
    bias_own: Real,
    count: usize,
}

/// The exact two-layer hydrostatic pressure at height `z`: the interface at `zi`, the surface
/// at `depth`.
fn two_layer_pressure(z: Real, zi: Real, depth: Real, rho_h: Real, rho_l: Real, g: Real) -> Real {
    if z >= zi {
        rho_l * g * (depth - z)
    } else {
        rho_l * g * (depth - zi) + rho_h * g * (zi - z)
    }
}

#[derive(Debug)]
struct TankState {
    layers: [Layered; 2],
    /// Largest signed distance (in spacings) of a particle past the interface, into the other
    /// fluid (-0.5 when the first rows stay in place).
    penetration: Real,
    /// Particles more than one spacing on the wrong side of the interface.
    mixed: usize,
    /// Largest minus smallest interface height over the x columns, in spacings.
    waviness: Real,
    max_speed: Real,
}

/// Rest densities of the tank's materials, `[water, oil]`.
fn rest_densities(sim: &Simulation) -> [Real; 2] {
    let m = &sim.params().materials;
    [m[0].rest_density, m[1].rest_density]
}

fn measure_tank(sim: &Simulation, zi: Real) -> TankState {
    let p = sim.particles();
    let s = sim.params().spacing;
    let g = sim.params().gravity.length();
    let [rho_h, rho_l] = rest_densities(sim);
    let depth = TANK_DEPTH;
    let floor = two_layer_pressure(0.0, zi, depth, rho_h, rho_l, g);
    let own = [rho_h * g * zi, rho_l * g * (depth - zi)];
    let layer = |k: usize| {
        let idx: Vec<usize> = (0..p.len())
            .filter(|&i| p.material[i] as usize == k)
            .collect();
        let err: Vec<Real> = idx
            .iter()
            .map(|&i| p.pressure[i] - two_layer_pressure(p.x[i].z, zi, depth, rho_h, rho_l, g))
            .collect();
        let n = err.len() as Real;
        let rms = (err.iter().map(|e| e * e).sum::<Real>() / n).sqrt();
        Layered {
            rms_floor: rms / floor,
            rms_own: rms / own[k],
            bias_own: err.iter().sum::<Real>() / n / own[k],
            count: idx.len(),
        }
    };
    let wrong = |i: usize| {
        if p.material[i] == 0 {
            (p.x[i].z - zi) / s
        } else {
            (zi - p.x[i].z) / s
        }
    };
    // Interface height per column of one spacing: midway between the highest heavy and the
    // lowest light particle.
    let cols = (p.x.iter().map(|x| x.x).fold(0.0, Real::max) / s).ceil() as usize + 1;
    let mut top = vec![Real::MIN; cols];
    let mut bottom = vec![Real::MAX; cols];
    for i in 0..p.len() {
        let c = ((p.x[i].x / s).floor().max(0.0) as usize).min(cols - 1);
        if p.material[i] == 0 {
            top[c] = top[c].max(p.x[i].z);
        } else {
            bottom[c] = bottom[c].min(p.x[i].z);
        }
    }
    let heights: Vec<Real> = (0..cols)
        .filter(|&c| top[c] > Real::MIN && bottom[c] < Real::MAX)
        .map(|c| 0.5 * (top[c] + bottom[c]))
        .collect();
    let span = heights.iter().fold(Real::MIN, |a, b| a.max(*b))
        - heights.iter().fold(Real::MAX, |a, b| a.min(*b));
    TankState {
        layers: [layer(0), layer(1)],
        penetration: (0..p.len()).map(wrong).fold(Real::MIN, Real::max),
        mixed: (0..p.len()).filter(|&i| wrong(i) > 1.0).count(),
        waviness: span / s,
        max_speed: p.v.iter().map(|v| v.length()).fold(0.0, Real::max),
    }
}

/// Settles the tank for 12 sqrt(H/g) (as `hydrostatic.rs`) and measures it.
fn settled_tank(spacing: Real, ratio: Real) -> TankState {
    settled_tank_of(spacing, ratio, Layer::Large)
}

/// [`settled_tank`] of `layer`'s particles at their `spacing`.
fn settled_tank_of(spacing: Real, ratio: Real, layer: Layer) -> TankState {
    // A whole number of spacings across (0.45 m is 22.5 spacings of 0.02 m: the column then
    // does not fill the tank and sloshes into the gap).
    let width = (0.45 / spacing).round() * spacing;
    let mut sim = two_layer_tank(spacing, width, ratio, layer);
    let zi = (0.5 * TANK_DEPTH / spacing).round() * spacing;
    sim.run_until(12.0 * TANK_DEPTH.sqrt()).unwrap();
    let m = measure_tank(&sim, zi);
    if std::env::var("TANK_PROFILE").is_ok() {
        let p = sim.particles();
        let rho = rest_densities(&sim);
        let floor = two_layer_pressure(0.0, zi, TANK_DEPTH, rho[0], rho[1], 1.0);
        for b in 0..20 {
            let (lo, hi) = (b as Real * 0.045, (b + 1) as Real * 0.045);
            let e: Vec<Real> = (0..p.len())
                .filter(|&i| p.x[i].z >= lo && p.x[i].z < hi)
                .map(|i| {
                    (p.pressure[i]
                        - two_layer_pressure(p.x[i].z, zi, TANK_DEPTH, rho[0], rho[1], 1.0))
                        / floor
                })
                .collect();
            if !e.is_empty() {
                let mean = e.iter().sum::<Real>() / e.len() as Real;
                let sd =
                    (e.iter().map(|x| (x - mean).powi(2)).sum::<Real>() / e.len() as Real).sqrt();
                println!(
                    "  z {lo:.3}-{hi:.3}: mean {mean:+.4} sd {sd:.4} ({} particles)",
                    e.len()
                );
            }
        }
    }
    println!(
        "two-layer tank 1:{ratio}, spacing {spacing}, {} particles:\n  water: RMS {:.4} of p_floor, {:.4} of its own rho g H (bias {:+.4}), {} particles\n  oil:   RMS {:.4} of p_floor, {:.4} of its own rho g H (bias {:+.4}), {} particles\n  interface: {} particles beyond one spacing, largest signed distance past the interface {:.2} spacings (-0.5: the first rows in place), waviness {:.2} spacings; max speed {:.5} m/s ({:.2} % of sqrt(gH))",
        sim.particles().len(),
        m.layers[0].rms_floor,
        m.layers[0].rms_own,
        m.layers[0].bias_own,
        m.layers[0].count,
        m.layers[1].rms_floor,
        m.layers[1].rms_own,
        m.layers[1].bias_own,
        m.layers[1].count,
        m.mixed,
        m.penetration,
        m.waviness,
        m.max_speed,
        100.0 * m.max_speed / TANK_DEPTH.sqrt()
    );
    m
}

/// Checks a settled tank at 0.045 m against the bounds: no particle more than one
/// spacing past the interface, the interface flat within one spacing, and the pressure of
/// each layer within 2 % (RMS) of its own `rho_k g H_k`.
fn check_tank(ratio: Real, layer: Layer) {
    let required = 0.02;
    let m = settled_tank_of(0.045, ratio, layer);
    assert_eq!(m.mixed, 0, "{m:?}");
    assert!(m.waviness < 1.0, "{m:?}");
    assert!(m.max_speed < 0.01 * TANK_DEPTH.sqrt(), "{m:?}");
    for l in &m.layers {
        assert!(l.rms_own < required, "{m:?}");
    }
}

/// Oil over water, 1:1.25, at 0.045 m (1,200 particles, about 45 s on 2 cores), continuity
/// density (`sph_core::continuity`, diffusion within each material). Measured: water RMS
/// 0.63 % of its own rho g H (0.35 % of the floor pressure), oil 0.32 % (0.14 %); no particle
/// past the interface, waviness 0.06 spacings, largest speed 0.05 % of sqrt(gH). With the
/// number-density summation (`MF_DENSITY=summation`): water 1.09 %, oil 3.73 % (the free
/// surface's kernel deficiency, which the continuity density does not have), largest speed
/// 0.25 %.
#[test]
fn two_layer_tank_oil_over_water() {
    check_tank(1.25, Layer::Large);
}

/// Oil over water, 1:1.25, at 0.03 m (`TANK_SPACING` overrides): the second resolution.
/// Measured (continuity): at 0.03 m (2,700 particles, 70-160 s on 2 cores) water RMS 0.76 % of
/// its own rho g H, oil 0.36 %, waviness 0.13 spacings, largest speed 0.07 % of sqrt(gH); at
/// 0.02 m (6,210 particles, about 10 min) water 0.96 %, oil 1.09 % (biases -0.9 %, -1.1 %),
/// waviness 0.25, largest speed 0.05 %. No particle past the interface at either. With the
/// summation at 0.03 m: water 1.04 %, oil 2.33 %. (Before the tank width was snapped to whole
/// spacings, the 0.02 m tank was 22.5 spacings of fluid in a tank of 0.45 m and failed:
/// +37.6 % water bias, waviness 0.96.)
#[test]
#[ignore = "long: about 70 s on 2 cores at 0.03 m; run with --ignored"]
fn two_layer_tank_oil_over_water_fine() {
    let spacing = std::env::var("TANK_SPACING").map_or(0.03, |s| s.parse().expect("TANK_SPACING"));
    let m = settled_tank(spacing, 1.25);
    assert_eq!(m.mixed, 0, "{m:?}");
    assert!(m.waviness < 1.0, "{m:?}");
    assert!(m.max_speed < 0.01 * TANK_DEPTH.sqrt(), "{m:?}");
    for l in &m.layers {
        assert!(l.rms_own < 0.02, "{m:?}");
    }
}

/// The 1:10 contrast (about 40 s on 2 cores). Measured (continuity): water RMS 0.82 %
/// of its own rho g H (0.75 % of the floor pressure), oil 0.97 % (0.09 %); no particle past
/// the interface, waviness 0.07 spacings, largest speed 0.05 % of sqrt(gH). With the
/// number-density summation (`MF_DENSITY=summation`): water 4.62 %, oil 7.93 %, the water rows
/// in an odd-even pressure pattern growing towards the interface (+-7 % of the floor pressure
/// one row below it).
#[test]
fn two_layer_tank_density_ratio_10() {
    check_tank(10.0, Layer::Large);
}

/// The 1:10 tank of Small particles (the issue: stable at 1:10 in both particle sizes), at
/// the Small spacing 0.045 m, the walls at the Large spacing 0.065 m (3,380 particles, about
/// 90 s on 2 cores). Measured (continuity): water RMS 0.83 % of its own rho g H, oil 1.01 %;
/// no particle past the interface, waviness 0.02 spacings, largest speed 0.06 % of sqrt(gH).
#[test]
fn two_layer_tank_density_ratio_10_small() {
    check_tank(10.0, Layer::Small);
}

/// Baseline of the tank tests: both materials of 1000 kg/m^3 (the multi-fluid code path).
/// Measured with the number-density summation (`MF_DENSITY=summation`): lower half 1.31 %,
/// upper half 4.31 % of their own rho g H.
#[test]
#[ignore = "diagnostic baseline, long"]
fn two_layer_tank_equal_densities() {
    settled_tank(0.045, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Contracts

fn state(sim: &Simulation) -> (Vec<Vec3>, Vec<Vec3>, Vec<Real>, Vec<u32>) {
    let p = sim.particles();
    (
        p.x.clone(),
        p.v.clone(),
        p.density.clone(),
        p.id.iter().map(|i| i.0).collect(),
    )
}

/// Issue #8: a scene with one declared material runs the single-fluid code, bitwise.
#[test]
fn one_material_is_bitwise_the_single_fluid_run() {
    let run = |declare: bool| {
        let mut sim = two_layer_tank(0.045, 0.45, 1.0, Layer::Large);
        let mut p = sim.params().clone();
        p.materials = if declare {
            vec![material("water", p.fluid.rest_density, p.fluid.viscosity)]
        } else {
            Vec::new()
        };
        // The same particles (every block of material 0) under the other parameters.
        let mut b = SimulationBuilder::new(p).solid(Solid::Tank {
            min: Vec3::ZERO,
            max: Vec3::new(0.45, slab(0.045), TANK_DEPTH * 1.4),
            open_top: true,
        });
        b = b.fluid_block(block(
            Vec3::ZERO,
            Vec3::new(0.45, slab(0.045), TANK_DEPTH),
            0,
        ));
        sim = b.build().unwrap();
        for _ in 0..100 {
            sim.step().unwrap();
        }
        state(&sim)
    };
    assert!(run(true) == run(false));
}

/// Zero gravity, density 1, spacing 0.1, a fixed step, no Verlet skin (so that no global
/// quantity, neither the step nor the list rebuilds, couples separate drops): cubes of 6^3
/// particles, one per material of `sigma` (`None`: a single-fluid scene), 1.2 apart, with a
/// converging velocity field, and surface tension of `model` (`[surface_tension] sigma` 0.1).
fn tension_cubes(sigma: Option<&[Real]>, model: SurfaceTensionModel) -> Simulation {
    let mut p = SimParams::new(Domain::new(Vec3::splat(-2.0), Vec3::splat(2.0)), 0.1);
    p.gravity = Vec3::ZERO;
    p.fluid.rest_density = 1.0;
    p.fluid.speed_of_sound = 10.0;
    p.fluid.negative_pressure = NegativePressure::Clamp;
    p.time_stepping = TimeStepping::Fixed(1e-3);
    p.neighbor_skin = 0.0;
    p.materials = sigma.map_or(Vec::new(), |sigma| {
        (sigma.iter().enumerate())
            .map(|(k, &s)| Material {
                surface_tension: s,
                ..material(&format!("m{k}"), 1.0, p.fluid.viscosity)
            })
            .collect()
    });
    let mut b = SimulationBuilder::new(p);
    for k in 0..sigma.map_or(1, <[Real]>::len) {
        let c = Vec3::new(1.2 * k as Real - 0.6, 0.0, 0.0);
        b = b.fluid_block(FluidBlock {
            velocity: Vec3::ZERO,
            ..block(c - Vec3::splat(0.3), c + Vec3::splat(0.3), k as u16)
        });
    }
    let mut sim = b.build().unwrap();
    let p = sim.particles_mut();
    for i in 0..p.len() {
        let d = p.x[i] - Vec3::new(1.2 * p.material[i] as Real - 0.6, 0.0, 0.0);
        p.v[i] = Vec3::new(-d.x, 0.5 * d.y, -0.3 * d.z);
    }
    SurfaceTensionConfig {
        sigma: 0.1,
        model,
        ..Default::default()
    }
    .install(&mut sim)
    .unwrap();
    sim
}

/// `state` of the particles of material `k`, by id.
fn state_of(sim: &Simulation, k: u16) -> Vec<(u32, [u64; 6])> {
    let p = sim.particles();
    let mut v: Vec<_> = (0..p.len())
        .filter(|&i| p.material[i] == k)
        .map(|i| {
            let (x, v) = (p.x[i].to_array(), p.v[i].to_array());
            (
                p.id[i].0,
                [x[0], x[1], x[2], v[0], v[1], v[2]].map(Real::to_bits),
            )
        })
        .collect();
    v.sort_by_key(|e| e.0);
    v
}

/// Issue #8: one declared material with `surface_tension = 0.1` runs bitwise as the
/// single-fluid scene with `[surface_tension] sigma = 0.1`, for both force models.
#[test]
fn one_material_with_surface_tension_is_bitwise_the_single_fluid_run() {
    for model in SurfaceTensionModel::ALL {
        let run = |sigma: Option<&[Real]>| state(&stepped(tension_cubes(sigma, model), 40));
        assert!(run(Some(&[0.1])) == run(None), "{model}");
    }
}

/// Issue #8: the force uses each particle's own material's coefficient. Of two separate
/// cubes, the one of a material with `surface_tension = 0` moves bitwise as when no material
/// has surface tension (no force is built then), while the cube with `sigma = 0.1` moves
/// otherwise than without it; with one coefficient for every particle the first half fails.
#[test]
fn material_without_surface_tension_gets_no_force() {
    for model in SurfaceTensionModel::ALL {
        let run = |sigma: &[Real]| stepped(tension_cubes(Some(sigma), model), 40);
        let (with, without) = (run(&[0.0, 0.1]), run(&[0.0, 0.0]));
        assert!(
            with.pipeline()
                .iter()
                .any(|n| n.contains("surface tension")),
            "{model}: no force built for sigma = 0.1"
        );
        assert!(
            !without
                .pipeline()
                .iter()
                .any(|n| n.contains("surface tension")),
            "{model}: a force was built without any coefficient > 0"
        );
        assert!(
            state_of(&with, 0) == state_of(&without, 0),
            "{model}: material 0 moved"
        );
        assert!(
            state_of(&with, 1) != state_of(&without, 1),
            "{model}: material 1 unmoved"
        );
    }
}

/// `sim` after `steps` steps.
fn stepped(mut sim: Simulation, steps: usize) -> Simulation {
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim
}

/// Asserts that `run` ends in bitwise the same [`state`] on 1, 2 and 4 rayon threads.
fn assert_thread_independent(what: &str, run: impl Fn() -> Simulation + Sync) {
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| state(&run()))
    };
    let one = on(1);
    for t in [2, 4] {
        assert!(one == on(t), "{what}: state differs with {t} threads");
    }
}

/// Multi-fluid results are bitwise identical for 1, 2 and 4 threads (ARCHITECTURE.md), also
/// with surface tension of two materials (both force models).
#[test]
fn multi_fluid_is_bitwise_identical_for_1_2_4_threads() {
    assert_thread_independent("Rayleigh-Taylor", || stepped(RT.build(20), 60));
    for model in SurfaceTensionModel::ALL {
        assert_thread_independent(model.name(), || {
            stepped(tension_cubes(Some(&[0.05, 0.1]), model), 40)
        });
    }
}

/// Momentum is conserved by the multi-fluid pair forces (antisymmetric in i, j) at a 1:10
/// contrast with two particle sizes: zero gravity, a periodic box, a heavy and a light layer
/// of Large particles, every fourth heavy particle split into Small children
/// (`sph_core::refine`), random velocities.
#[test]
fn multi_fluid_conserves_momentum_with_two_sizes() {
    use sph_core::refine::{EventSettings, Events, apply_events};
    let s = 0.05;
    let domain = Domain::new(Vec3::ZERO, Vec3::splat(0.6)).with_periodic([true; 3]);
    let mut p = SimParams::new(domain, s);
    wendland(&mut p);
    p.gravity = Vec3::ZERO;
    p.fluid.speed_of_sound = 10.0;
    p.fluid.negative_pressure = NegativePressure::Keep;
    p.fluid.viscosity = 0.1;
    p.materials = vec![
        material("heavy", 1000.0, 0.1),
        material("light", 100.0, 0.01),
    ];
    let blk = |z0: Real, z1: Real, material| FluidBlock {
        min: Vec3::new(0.0, 0.0, z0),
        max: Vec3::new(0.6, 0.6, z1),
        layer: Layer::Large,
        velocity: Vec3::ZERO,
        material,
    };
    let mut sim = SimulationBuilder::new(p)
        .fluid_block(blk(0.0, 0.3, 0))
        .fluid_block(blk(0.3, 0.6, 1))
        .build()
        .unwrap();
    let events = Events {
        splits: (0..sim.particles().len())
            .filter(|&i| sim.particles().material[i] == 0 && i % 4 == 0)
            .collect(),
        merges: Vec::new(),
        ..Events::default()
    };
    let settings = EventSettings {
        split_count: 3,
        split_radius: 0.4 * s,
        weighting: Default::default(),
        seed: 5,
        step: 0,
        blend_steps: 1,
        remove_empty: true,
    };
    apply_events(
        sim.particles_mut(),
        &domain,
        &events,
        &settings,
        &mut Vec::new(),
    );
    assert!(sim.particles().count_per_layer()[1] > 0);
    let mut rng = sph_core::rng::SplitMix64::new(3);
    for v in &mut sim.particles_mut().v {
        *v = Vec3::new(
            rng.range(-0.1, 0.1),
            rng.range(-0.1, 0.1),
            rng.range(-0.1, 0.1),
        );
    }
    let m0 = sim.particles().total_momentum();
    let scale = sim.particles().total_mass() * 0.1;
    for _ in 0..50 {
        sim.step().unwrap();
    }
    let drift = (sim.particles().total_momentum() - m0).length() / scale;
    println!("momentum drift {drift:.2e} of sum m x 0.1 m/s");
    assert!(drift < 1e-12, "drift {drift}");
}

#[test]
fn bad_materials_are_named() {
    let mut p = SimParams::new(Domain::new(Vec3::ZERO, Vec3::ONE), 0.1);
    p.materials = vec![material("a", 1000.0, 0.0), material("a", 500.0, 0.0)];
    let e = p.validate().unwrap_err();
    assert_eq!(e.field, "material.name");
    assert!(e.allowed.contains("unique"), "{e}");
    p.materials[1] = material("b", -5.0, 0.0);
    let e = p.validate().unwrap_err();
    assert_eq!(e.field, "material.rest_density");
    assert!(e.value.contains("-5") && e.value.contains("\"b\""), "{e}");
    // One material must be `fluid` itself.
    p.materials = vec![material("a", 900.0, 0.0)];
    assert_eq!(p.validate().unwrap_err().field, "material.rest_density");
    // A block of a material the parameters do not have.
    p.materials = vec![material("a", 1000.0, 0.0), material("b", 500.0, 0.0)];
    let e = SimulationBuilder::new(p)
        .fluid_block(block(Vec3::ZERO, Vec3::splat(0.5), 2))
        .build()
        .err()
        .unwrap();
    assert!(
        matches!(
            e,
            sph_core::BuildError::UnknownMaterial {
                material: 2,
                count: 2,
                ..
            }
        ),
        "{e}"
    );
}
