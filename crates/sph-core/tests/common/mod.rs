//! Helpers shared by the physics contract tests: reading reference data, standard scenes, and
//! shape measures of drops. The reference cases themselves are `sph_core::cases`.
#![allow(dead_code)]
// 3x3 matrix code reads better with indices.
#![allow(clippy::needless_range_loop)]

use sph_core::cases::Table;
use sph_core::{
    Domain, FluidBlock, Layer, NegativePressure, Particles, Real, SimParams, Simulation,
    SimulationBuilder, TimeStepping, Vec3,
};
use std::path::PathBuf;

pub mod droplet;

/// `shared/refdata/` beside the checkout.
pub fn refdata(name: &str) -> PathBuf {
    let p = PathBuf::from(sph_core::cases::REFDATA_DIR).join(name);
    assert!(
        p.exists(),
        "reference data {} not found (shared/ must sit beside the checkout)",
        p.display()
    );
    p
}

/// Reads a reference CSV of `shared/refdata/` ([`Table::parse`]).
pub fn reference(name: &str) -> Table {
    let text = std::fs::read_to_string(refdata(name)).unwrap();
    Table::parse(&text).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Reads a reference CSV: its header and rows.
pub fn read_csv(name: &str) -> (Vec<String>, Vec<Vec<Real>>) {
    let t = reference(name);
    (t.header, t.rows)
}

/// Zero-gravity parameters in a box `[-half, half]^3`, nondimensional fluid (rho0 = 1).
pub fn zero_g_params(half: Real, spacing: Real, c0: Real) -> SimParams {
    let mut p = SimParams::new(Domain::new(Vec3::splat(-half), Vec3::splat(half)), spacing);
    p.gravity = Vec3::ZERO;
    p.fluid.rest_density = 1.0;
    p.fluid.speed_of_sound = c0;
    p.fluid.negative_pressure = NegativePressure::Clamp;
    p.time_stepping = TimeStepping::Adaptive {
        cfl: 0.4,
        max_dt: 1e-2,
    };
    p
}

/// A lattice cube `[-k s, k s]^3` (2k particles a side, symmetric about the origin).
pub fn cube(params: SimParams, k: u32) -> Simulation {
    let a = k as Real * params.spacing;
    SimulationBuilder::new(params)
        .fluid_block(FluidBlock {
            min: Vec3::splat(-a),
            max: Vec3::splat(a),
            layer: Layer::Large,
            velocity: Vec3::ZERO,
            material: 0,
        })
        .build()
        .expect("cube scene builds")
}

/// A lattice sphere of radius `r_cut` (cubic-symmetric about the origin), then stretched
/// volume-preservingly: `z * (1 + eps)`, `x, y / sqrt(1 + eps)`.
pub fn stretched_drop(params: SimParams, r_cut: Real, eps: Real) -> Simulation {
    let k = (r_cut / params.spacing).ceil() as u32 + 1;
    let mut sim = cube(params, k);
    let p = sim.particles_mut();
    let keep: Vec<bool> = p.x.iter().map(|x| x.length() < r_cut).collect();
    p.retain(&keep);
    let sx = 1.0 / (1.0 + eps).sqrt();
    for x in &mut p.x {
        *x = Vec3::new(x.x * sx, x.y * sx, x.z * (1.0 + eps));
    }
    sim
}

/// Centroid of the particle cloud (mass-weighted).
pub fn centroid(p: &Particles) -> Vec3 {
    let m = p.total_mass();
    sph_core::reduce::sum_vec(p.len(), |i| p.x[i] * p.mass[i]) / m
}

/// Second moments `<(x-c)_a (x-c)_b>` (mass-weighted), row-major 3x3.
pub fn second_moments(p: &Particles) -> [[Real; 3]; 3] {
    let c = centroid(p);
    let m = p.total_mass();
    let mut s = [[0.0; 3]; 3];
    for (a, row) in s.iter_mut().enumerate() {
        for (b, e) in row.iter_mut().enumerate() {
            *e = sph_core::reduce::sum_idx(p.len(), |i| {
                let d = p.x[i] - c;
                p.mass[i] * d[a] * d[b]
            }) / m;
        }
    }
    s
}

/// Eigenvalues of a symmetric 3x3 matrix (Jacobi rotations), ascending.
pub fn sym_eigen(mut a: [[Real; 3]; 3]) -> [Real; 3] {
    for _ in 0..50 {
        let (mut p, mut q, mut big) = (0, 1, 0.0);
        for i in 0..3 {
            for j in i + 1..3 {
                if a[i][j].abs() > big {
                    big = a[i][j].abs();
                    p = i;
                    q = j;
                }
            }
        }
        if big < 1e-15 {
            break;
        }
        let theta = 0.5 * (2.0 * a[p][q]).atan2(a[q][q] - a[p][p]);
        let (c, s) = (theta.cos(), theta.sin());
        let mut r = [[0.0; 3]; 3];
        for (i, row) in r.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        r[p][p] = c;
        r[q][q] = c;
        r[p][q] = s;
        r[q][p] = -s;
        // a <- r^T a r
        let mut t = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                t[i][j] = (0..3).map(|k| a[i][k] * r[k][j]).sum();
            }
        }
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] = (0..3).map(|k| r[k][i] * t[k][j]).sum();
            }
        }
    }
    let mut e = [a[0][0], a[1][1], a[2][2]];
    e.sort_by(|x, y| x.partial_cmp(y).unwrap());
    e
}

/// `sqrt(lambda_min / lambda_max)` of the second-moment tensor: the ratio of the smallest to
/// the largest principal axis. 1 for a sphere, but also for a cube (same moments on each
/// axis), so it only detects elongation.
pub fn principal_axis_ratio(p: &Particles) -> Real {
    let e = sym_eigen(second_moments(p));
    (e[0] / e[2]).sqrt()
}

/// Directions on a Fibonacci sphere.
pub fn directions(n: usize) -> Vec<Vec3> {
    let golden = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as Real + 0.5) / n as Real;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as Real;
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// Sphericity by the support function: `min_d h(d) / max_d h(d)` over 200 directions, with
/// `h(d) = max_i (x_i - c) . d`. 1 for a ball, 1/sqrt(3) = 0.577 for a cube.
pub fn support_sphericity(p: &Particles) -> Real {
    let c = centroid(p);
    let hs: Vec<Real> = directions(200)
        .iter()
        .map(|d| {
            p.x.iter()
                .map(|x| (*x - c).dot(*d))
                .fold(Real::MIN, Real::max)
        })
        .collect();
    let lo = hs.iter().cloned().fold(Real::MAX, Real::min);
    let hi = hs.iter().cloned().fold(Real::MIN, Real::max);
    lo / hi
}

/// Times of the zero crossings of a sampled signal (linear interpolation).
pub fn zero_crossings(t: &[Real], q: &[Real]) -> Vec<Real> {
    let mut out = Vec::new();
    for k in 1..q.len() {
        if (q[k - 1] < 0.0) != (q[k] < 0.0) {
            let f = q[k - 1] / (q[k - 1] - q[k]);
            out.push(t[k - 1] + f * (t[k] - t[k - 1]));
        }
    }
    out
}

/// Least-squares fit of `q(t) = b0 + b1 t + e^(-gamma t) (a cos(omega t) + c sin(omega t))`.
#[derive(Clone, Copy, Debug)]
pub struct DampedCosine {
    /// Angular frequency of the damped oscillation (rad/s).
    pub omega: Real,
    /// Amplitude decay rate (1/s).
    pub gamma: Real,
    /// Amplitude `sqrt(a^2 + c^2)` at `t = 0`.
    pub amplitude: Real,
    /// Offset `b0`.
    pub offset: Real,
    /// Drift `b1` (per unit time).
    pub drift: Real,
    /// RMS residual of the fit.
    pub rms: Real,
}

impl DampedCosine {
    /// The undamped frequency `sqrt(omega^2 + gamma^2)` of a linearly damped oscillator
    /// (`x'' + 2 gamma x' + omega0^2 x = 0` oscillates at `sqrt(omega0^2 - gamma^2)`).
    pub fn omega0(&self) -> Real {
        (self.omega * self.omega + self.gamma * self.gamma).sqrt()
    }
}

/// Solves the small dense system `a x = b` by Gaussian elimination with partial pivoting;
/// `None` when singular.
fn solve_dense<const N: usize>(mut a: [[Real; N]; N], mut b: [Real; N]) -> Option<[Real; N]> {
    for col in 0..N {
        let piv =
            (col..N).max_by(|&i, &j| a[i][col].abs().partial_cmp(&a[j][col].abs()).unwrap())?;
        if a[piv][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..N {
            let f = a[row][col] / a[col][col];
            for k in col..N {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; N];
    for row in (0..N).rev() {
        let s: Real = (row + 1..N).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    Some(x)
}

/// Linear part of the damped-cosine fit for fixed `(omega, gamma)`: coefficients and the
/// sum of squared residuals.
fn damped_linear(t: &[Real], q: &[Real], omega: Real, gamma: Real) -> Option<([Real; 4], Real)> {
    let basis = |tk: Real| {
        let e = (-gamma * tk).exp();
        [1.0, tk, e * (omega * tk).cos(), e * (omega * tk).sin()]
    };
    let (mut a, mut b) = ([[0.0; 4]; 4], [0.0; 4]);
    for (tk, qk) in t.iter().zip(q) {
        let f = basis(*tk);
        for i in 0..4 {
            b[i] += f[i] * qk;
            for j in 0..4 {
                a[i][j] += f[i] * f[j];
            }
        }
    }
    let c = solve_dense(a, b)?;
    let ssr = t
        .iter()
        .zip(q)
        .map(|(tk, qk)| {
            let f = basis(*tk);
            let m: Real = (0..4).map(|i| c[i] * f[i]).sum();
            (qk - m) * (qk - m)
        })
        .sum();
    Some((c, ssr))
}

/// Fits a damped cosine with offset and linear drift to `(t, q)` (variable projection: the
/// four linear coefficients by least squares, `(omega, gamma)` by a grid search over
/// `omega in [omega_guess/2, 2 omega_guess]`, `gamma in [0, omega_guess]` refined by a
/// shrinking pattern search). `None` when the data cannot determine the fit.
pub fn fit_damped_cosine(t: &[Real], q: &[Real], omega_guess: Real) -> Option<DampedCosine> {
    if t.len() < 8 {
        return None;
    }
    let cost = |w: Real, g: Real| damped_linear(t, q, w, g).map_or(Real::INFINITY, |r| r.1);
    let (mut w, mut g, mut best) = (omega_guess, 0.0, Real::INFINITY);
    for iw in 0..=60 {
        let wi = omega_guess * (0.5 + 1.5 * iw as Real / 60.0);
        for ig in 0..=20 {
            let gi = omega_guess * ig as Real / 20.0;
            let c = cost(wi, gi);
            if c < best {
                (w, g, best) = (wi, gi, c);
            }
        }
    }
    let (mut dw, mut dg) = (0.025 * omega_guess, 0.05 * omega_guess);
    while dw > 1e-9 * omega_guess {
        let mut moved = false;
        for (sw, sg) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
            let (wn, gn) = (w + sw * dw, (g + sg * dg).max(0.0));
            let c = cost(wn, gn);
            if c < best {
                (w, g, best, moved) = (wn, gn, c, true);
            }
        }
        if !moved {
            dw *= 0.5;
            dg *= 0.5;
        }
    }
    let (c, ssr) = damped_linear(t, q, w, g)?;
    Some(DampedCosine {
        omega: w,
        gamma: g,
        amplitude: c[2].hypot(c[3]),
        offset: c[0],
        drift: c[1],
        rms: (ssr / t.len() as Real).sqrt(),
    })
}
