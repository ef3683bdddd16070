//! The benchmark dam break (`benches/src/lib.rs`) run in salva3d's DFSPH solver, timed per
//! `LiquidWorld::step` call.
//!
//! Usage: `salva-peer [across [steps [warmup [dt]]]]` (defaults 43 30 3 1e-4); `dt` in seconds,
//! a number or a fraction such as `1/60`. Threads: `RAYON_NUM_THREADS`.
//!
//! Scene: a 0.4 × 0.4 × 0.6 m column, min corner at the origin, in an open-top tank
//! [0, 1.6] × [0, 0.4] × [0, 0.8]; gravity (0, 0, -9.81); spacing `s = 0.4 / across`, fluid
//! centres at `(i + 0.5) s`; kernel support `2 s`; rest density 1000; walls and floor two
//! lattice layers (one support) thick outside the fluid, as the sph-core tank samples them.

use std::process::ExitCode;
use std::time::Instant;

use salva3d_f64::LiquidWorld;
use salva3d_f64::math::{Real, Vector};
use salva3d_f64::object::interaction_groups::InteractionGroups;
use salva3d_f64::object::{Boundary, Fluid};
use salva3d_f64::solver::{ArtificialViscosity, DFSPHSolver};

/// Column width (m), the lattice's reference length.
const WIDTH: Real = 0.4;
/// Column height (m).
const HEIGHT: Real = 0.6;
/// Tank inner size (m).
const TANK: [Real; 3] = [1.6, 0.4, 0.8];
/// Gravity (m/s^2).
const G: Real = 9.81;
/// Rest density (kg/m^3).
const RHO0: Real = 1000.0;
/// Boundary lattice layers outside each wall: `2 s` = the kernel support.
const WALL_LAYERS: i64 = 2;
/// Our Monaghan artificial viscosity alpha (sph-benches `dam_break_params`).
const OUR_ALPHA: Real = 0.05;

fn parse_dt(a: &str) -> Option<Real> {
    match a.split_once('/') {
        Some((n, d)) => Some(n.trim().parse::<Real>().ok()? / d.trim().parse::<Real>().ok()?),
        None => a.parse().ok(),
    }
}

/// Number of lattice cells of spacing `s` in `len` (as sph-core's `lattice` counts them).
fn cells(len: Real, s: Real) -> i64 {
    (len / s + 1e-9).floor() as i64
}

/// Fluid lattice: cell centres of the column.
fn fluid_points(s: Real) -> Vec<Vector<Real>> {
    let (nx, nz) = (cells(WIDTH, s), cells(HEIGHT, s));
    let mut out = Vec::with_capacity((nx * nx * nz) as usize);
    for k in 0..nz {
        for j in 0..nx {
            for i in 0..nx {
                out.push(centre(i, j, k, s));
            }
        }
    }
    out
}

/// Boundary lattice: the cells of the tank grown by `WALL_LAYERS` on every side (and above
/// the rim, as sph-core's open tank does) that are outside the inner box, the open top not
/// counting as a wall.
fn boundary_points(s: Real) -> Vec<Vector<Real>> {
    let n = [cells(TANK[0], s), cells(TANK[1], s), cells(TANK[2], s)];
    let l = WALL_LAYERS;
    let mut out = Vec::new();
    for k in -l..n[2] + l {
        for j in -l..n[1] + l {
            for i in -l..n[0] + l {
                let inside = (0..n[0]).contains(&i) && (0..n[1]).contains(&j) && k >= 0;
                if !inside {
                    out.push(centre(i, j, k, s));
                }
            }
        }
    }
    out
}

fn centre(i: i64, j: i64, k: i64, s: Real) -> Vector<Real> {
    Vector::new(
        (i as Real + 0.5) * s,
        (j as Real + 0.5) * s,
        (k as Real + 0.5) * s,
    )
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let int_arg = |i: usize, default: usize| -> usize {
        args.get(i).map_or(default, |a| {
            a.parse()
                .unwrap_or_else(|_| panic!("expected an integer argument, got {a:?}"))
        })
    };
    let across = int_arg(0, 43);
    let steps = int_arg(1, 30);
    let warmup = int_arg(2, 3);
    let dt = args.get(3).map_or(1e-4, |a| {
        parse_dt(a).unwrap_or_else(|| panic!("expected dt in seconds (e.g. 1e-4 or 1/60), got {a:?}"))
    });
    assert!(across > 0 && steps > 0 && dt > 0.0, "across, steps and dt must be positive");

    let s = WIDTH / across as Real;
    // salva: kernel radius = particle_radius * smoothing_factor * 2 = (s/2) * 2 * 2 = 2 s.
    let particle_radius = s / 2.0;
    let smoothing_factor = 2.0;
    let solver: DFSPHSolver = DFSPHSolver::new();
    let mut world = LiquidWorld::new(solver, particle_radius, smoothing_factor, 1.0);
    assert!((world.h() - 2.0 * s).abs() < 1e-12 * s, "kernel radius is not 2 s");

    let c0 = 10.0 * (2.0 * G * HEIGHT).sqrt();
    // salva's mu_ij uses the kernel radius (2 s) where our Monaghan term uses h = s: half
    // the coefficient gives the same alpha * h, so the same damping as our alpha = 0.05.
    let mut viscosity = ArtificialViscosity::new(OUR_ALPHA / 2.0, OUR_ALPHA / 2.0);
    viscosity.speed_of_sound = c0;

    let mut fluid = Fluid::new(
        fluid_points(s),
        particle_radius,
        RHO0,
        InteractionGroups::default(),
    );
    fluid.nonpressure_forces.push(Box::new(viscosity));
    let n_fluid = fluid.num_particles();
    let fluid_handle = world.add_fluid(fluid);
    let boundary = Boundary::new(boundary_points(s), InteractionGroups::default());
    let n_boundary = boundary.num_particles();
    let _ = world.add_boundary(boundary);

    let threads = rayon::current_num_threads();
    let version = env!("SALVA_VERSION");
    let params = world.dfsph_parameters().expect("a DFSPH world");
    println!(
        "scene across {across} spacing {s:.6} fluid {n_fluid} boundary {n_boundary} \
         particle_radius {particle_radius:.6} kernel_radius {:.6} real f64 solver dfsph \
         min_pressure_iter {} max_pressure_iter {} max_density_error {} \
         min_divergence_iter {} max_divergence_iter {} max_divergence_error {} \
         artificial_viscosity {} speed_of_sound {c0:.3}",
        world.h(),
        params.min_pressure_iter,
        params.max_pressure_iter,
        params.max_density_error,
        params.min_divergence_iter,
        params.max_divergence_iter,
        params.max_divergence_error,
        OUR_ALPHA / 2.0,
    );

    let gravity = Vector::new(0.0, 0.0, -G);
    for _ in 0..warmup {
        world.step(dt, &gravity);
    }
    let mut substeps = 0usize;
    let t0 = Instant::now();
    for _ in 0..steps {
        world.step(dt, &gravity);
        // Reset by every `step`: the substeps of this call.
        substeps += world.counters.nsubsteps;
    }
    let wall = t0.elapsed().as_secs_f64();

    let ms_per_step = wall * 1e3 / steps as f64;
    let ms_per_sim_s = wall * 1e3 / (steps as f64 * dt);
    let substeps_per_step = substeps as f64 / steps as f64;
    let mean_substep = steps as f64 * dt / substeps as f64;
    println!(
        "salva3d {version} across {across} fluid {n_fluid} boundary {n_boundary} threads {threads} \
         dt {dt:e} ms/step {ms_per_step:.3} simulated_s/step {dt:e} \
         ms_per_simulated_s {ms_per_sim_s:.1} substeps/step {substeps_per_step:.3} \
         mean_substep_s {mean_substep:e} real f64"
    );

    let fluid = world.fluids().get(fluid_handle).expect("the fluid");
    let finite = |v: &Vector<Real>| v.iter().all(|c| c.is_finite());
    let bad_x = fluid.positions.iter().filter(|p| !finite(p)).count();
    let bad_v = fluid.velocities.iter().filter(|v| !finite(v)).count();
    if bad_x + bad_v > 0 {
        eprintln!(
            "error: {bad_x} fluid positions and {bad_v} velocities are not finite after \
             {} steps: the simulation blew up",
            warmup + steps
        );
        return ExitCode::FAILURE;
    }
    let zs = fluid.positions.iter().map(|p| p.z);
    let z_min = zs.clone().fold(Real::INFINITY, Real::min);
    let z_max = zs.clone().fold(Real::NEG_INFINITY, Real::max);
    let z_mean = zs.sum::<Real>() / n_fluid as Real;
    let x_max = fluid
        .positions
        .iter()
        .map(|p| p.x)
        .fold(Real::NEG_INFINITY, Real::max);
    let v_max = fluid
        .velocities
        .iter()
        .map(|v| v.norm())
        .fold(0.0, Real::max);
    println!(
        "sanity t {:.6} z_min {z_min:.5} z_max {z_max:.5} z_mean {z_mean:.5} \
         (initial z_mean {:.5}) x_max {x_max:.5} v_max {v_max:.4} cfl {:.3e} finite yes",
        (warmup + steps) as f64 * dt,
        (cells(HEIGHT, s) as Real) * s / 2.0,
        v_max * dt / s,
    );
    ExitCode::SUCCESS
}
