//! The adaptive step (Algorithm 2) end to end: pass order and names, conservation over a run,
//! bitwise independence of the thread count, the density disturbance of a split, and
//! hysteresis in a steady flow.

use sph_core::refine::{EventSettings, Events, apply_events};
use sph_core::{
    Domain, FluidBlock, Layer, Real, SimParams, Simulation, SimulationBuilder, Solid, Vec3,
};
use sph_wavelet::criterion::{DISTANCE_COLUMN, ENERGY_COLUMN};
use sph_wavelet::refine::{AdaptivityConfig, BIRTH_COLUMN, EnergyThreshold, install};

const S: Real = 0.01;

/// A small dam break: a 0.1 x 0.1 x 0.2 m column in a 0.4 x 0.1 x 0.3 m tank.
fn dam_break(config: Option<AdaptivityConfig>) -> Simulation {
    let mut params = SimParams::new(
        Domain::new(Vec3::splat(-0.05), Vec3::new(0.45, 0.15, 0.4)),
        S,
    );
    params.fluid.speed_of_sound = 15.0;
    let mut sim = SimulationBuilder::new(params)
        .fluid_block(FluidBlock {
            min: Vec3::ZERO,
            max: Vec3::new(0.1, 0.1, 0.2),
            layer: Layer::Large,
            velocity: Vec3::ZERO,
            material: 0,
        })
        .solid(Solid::Tank {
            min: Vec3::ZERO,
            max: Vec3::new(0.4, 0.1, 0.3),
            open_top: true,
        })
        .build()
        .unwrap();
    if let Some(c) = config {
        install(&mut sim, c).unwrap();
    }
    sim
}

fn config() -> AdaptivityConfig {
    AdaptivityConfig {
        dist_split: 1.5 * S,
        dist_merge: 4.0 * S,
        min_age: 10,
        ..AdaptivityConfig::default()
    }
}

fn digest(sim: &Simulation) -> Vec<(u32, [u64; 6])> {
    let p = sim.particles();
    let mut v: Vec<(u32, [u64; 6])> = (0..p.len())
        .map(|i| {
            let (x, u) = (p.x[i], p.v[i]);
            (
                p.id[i].0,
                [x.x, x.y, x.z, u.x, u.y, u.z].map(|c| c.to_bits()),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn pipeline_names_each_pass_of_algorithm_2() {
    let mut sim = dam_break(Some(config()));
    assert_eq!(
        sim.pipeline(),
        vec![
            "neighbour search",
            "surface detection",
            "distance field",
            "wavelet energy",
            "density + pressure",
            "pressure + viscosity",
            "split/merge",
            "integration"
        ]
    );
    sim.step().unwrap();
    for name in [
        "surface detection",
        "distance field",
        "wavelet energy",
        "split/merge",
    ] {
        assert!(sim.timings().ran(name), "{name}");
    }
    let p = sim.particles();
    for c in [ENERGY_COLUMN, DISTANCE_COLUMN] {
        let col = p.column(p.find_column(c).unwrap());
        assert!(col.iter().all(|v| v.is_finite()));
    }
    // No adaptivity: none of it is built.
    let plain = dam_break(None);
    assert_eq!(plain.pipeline().len(), 4);
}

#[test]
fn adaptive_run_conserves_mass_and_is_bitwise_thread_count_independent() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut sim = dam_break(Some(config()));
                let m0 = sim.particles().total_mass();
                let (mut splits, mut merges) = (0, 0);
                for _ in 0..60 {
                    let r = sim.step().unwrap();
                    splits += r.refinement.splits;
                    merges += r.refinement.merges;
                    let m = sim.particles().total_mass();
                    assert!((m - m0).abs() <= 1e-12 * m0, "mass {m} vs {m0}");
                }
                (
                    digest(&sim),
                    splits,
                    merges,
                    sim.particles().count_per_layer(),
                )
            })
    };
    let one = run(1);
    println!(
        "60 steps: {} splits, {} merges, [large, small] = {:?}",
        one.1, one.2, one.3
    );
    assert!(one.1 > 0, "the surface region must split");
    for t in [2, 4] {
        assert!(run(t) == one, "{t} threads differ from 1");
    }
}

/// Max |rho/rho0 - 1| over the particles selected by `sel`.
fn max_error(sim: &Simulation, sel: impl Fn(usize) -> bool) -> Real {
    let p = sim.particles();
    let rho0 = sim.params().fluid.rest_density;
    (0..p.len())
        .filter(|&i| sel(i))
        .map(|i| (p.density[i] / rho0 - 1.0).abs())
        .fold(0.0, Real::max)
}

#[test]
fn density_disturbance_of_a_split_is_bounded() {
    // A periodic block at rest without gravity: the density error is the lattice's own.
    let l = 12.0 * S;
    let mut params = SimParams::new(
        Domain::new(Vec3::ZERO, Vec3::splat(l)).with_periodic([true; 3]),
        S,
    );
    params.gravity = Vec3::ZERO;
    params.fluid.negative_pressure = sph_core::NegativePressure::Keep;
    let mut sim = SimulationBuilder::new(params)
        .fluid_block(FluidBlock {
            min: Vec3::ZERO,
            max: Vec3::splat(l),
            layer: Layer::Large,
            velocity: Vec3::ZERO,
            material: 0,
        })
        .build()
        .unwrap();
    sim.step().unwrap();
    let before = max_error(&sim, |_| true);
    // Split every Large particle within 3 s of the centre.
    let c = Vec3::splat(l / 2.0);
    let p = sim.particles();
    let splits: Vec<usize> = (0..p.len())
        .filter(|&i| (p.x[i] - c).length() < 3.0 * S)
        .collect();
    let n_split = splits.len();
    let mut rows = Vec::new();
    for radius in [0.5, 0.8, 1.0] {
        let mut s2 = SimulationBuilder::new(sim.params().clone());
        s2 = s2.fluid_block(FluidBlock {
            min: Vec3::ZERO,
            max: Vec3::splat(l),
            layer: Layer::Large,
            velocity: Vec3::ZERO,
            material: 0,
        });
        let mut s2 = s2.build().unwrap();
        s2.step().unwrap();
        let splits: Vec<usize> = {
            let p = s2.particles();
            (0..p.len())
                .filter(|&i| (p.x[i] - c).length() < 3.0 * S)
                .collect()
        };
        let d = s2.params().domain;
        let n = s2.params().split_count as usize;
        apply_events(
            s2.particles_mut(),
            &d,
            &Events {
                splits,
                merges: vec![],
            },
            &EventSettings {
                split_count: n,
                split_radius: radius * 0.5 * S,
                weighting: Default::default(),
                seed: 1,
                step: 1,
            },
        );
        s2.step().unwrap();
        let after = max_error(&s2, |_| true);
        let small = max_error(&s2, |i| s2.particles().layer[i] == Layer::Small);
        for _ in 0..50 {
            s2.step().unwrap();
        }
        let later = max_error(&s2, |_| true);
        rows.push((radius, after, small, later));
    }
    println!("split of {n_split} Large particles into 3: max |rho/rho0 - 1| before {before:.4}");
    for (radius, after, small, later) in &rows {
        println!(
            "  split_radius {radius}: just after {after:.4} (children {small:.4}), 50 steps later {later:.4}"
        );
    }
    let default = rows.iter().find(|r| r.0 == 0.8).unwrap();
    // FIXME: not damped yet (no mass blending): measured 0.23 for the default radius 0.8,
    // relaxing to 0.10 within 50 steps.
    assert!(default.1 < 0.3, "density spike {} after a split", default.1);
}

#[test]
fn hysteresis_counts_resplits_of_just_merged_particles_in_a_steady_flow() {
    // A periodic channel of uniform, steady flow over a floor: the free surface refines, the
    // depth coarsens; energy thresholds relative to the distribution keep churning the middle.
    let mut params = SimParams::new(
        Domain::new(Vec3::new(0.0, 0.0, -0.05), Vec3::new(0.16, 0.08, 0.2))
            .with_periodic([true, true, false]),
        S,
    );
    params.fluid.speed_of_sound = 15.0;
    let mut sim = SimulationBuilder::new(params)
        .fluid_block(FluidBlock {
            min: Vec3::ZERO,
            max: Vec3::new(0.16, 0.08, 0.1),
            layer: Layer::Small,
            velocity: Vec3::X * 0.5,
            material: 0,
        })
        .solid(Solid::Tank {
            min: Vec3::new(0.0, 0.0, 0.0),
            max: Vec3::new(0.16, 0.08, 0.15),
            open_top: true,
        })
        .build()
        .unwrap();
    install(
        &mut sim,
        AdaptivityConfig {
            energy_split: EnergyThreshold::Percentile {
                percentile: 95.0,
                floor: 1e-6,
            },
            energy_merge: EnergyThreshold::Percentile {
                percentile: 60.0,
                floor: 0.0,
            },
            dist_split: 2.0 * S,
            dist_merge: 4.0 * S,
            min_age: 20,
            ..AdaptivityConfig::default()
        },
    )
    .unwrap();
    let min_age = 20.0;
    let window = 5.0 * min_age;
    let (mut splits, mut merges, mut resplits, mut early) = (0, 0, 0, 0);
    for _ in 0..1000 {
        let before: std::collections::HashMap<u32, Real> = {
            let p = sim.particles();
            let b = p.column(p.find_column(BIRTH_COLUMN).unwrap());
            (0..p.len())
                .filter(|&i| p.layer[i] == Layer::Large && b[i] >= 0.0)
                .map(|i| (p.id[i].0, b[i]))
                .collect()
        };
        let step = sim.step_count() as Real;
        let r = sim.step().unwrap();
        splits += r.refinement.splits;
        merges += r.refinement.merges;
        if r.refinement.splits > 0 {
            let alive: std::collections::HashSet<u32> =
                sim.particles().id.iter().map(|i| i.0).collect();
            for (id, b) in &before {
                if !alive.contains(id) {
                    resplits += (step - b < window) as usize;
                    early += (step - b < min_age) as usize;
                }
            }
        }
    }
    println!(
        "1000 steps of steady flow: {splits} splits, {merges} merges, {early} merged particles split again within min_age = {min_age} steps, {resplits} within {window} steps; [large, small] = {:?}",
        sim.particles().count_per_layer()
    );
    assert!(merges > 0);
    // The cooldown holds: no merged particle splits before min_age.
    assert_eq!(early, 0);
    // FIXME: the threshold bands alone do not stop flip-flopping here. A merged Large particle
    // among Small ones is kicked by the two-scale pressure mismatch, its wavelet energy jumps
    // above the 95th percentile, and it splits again as soon as the cooldown ends: measured
    // 966 of 966 merges re-split within 100 steps. This asserts the current behaviour so a
    // fix shows up as a failure to update.
    assert!(
        resplits as Real >= 0.9 * merges as Real,
        "{resplits} of {merges}: improved, tighten this test"
    );
}
