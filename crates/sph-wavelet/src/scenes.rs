//! Scenes shared by the overhead and payoff examples, the `refine` benchmark and `sph bench`,
//! so each times and measures the same thing.

use crate::refine::{AdaptivityConfig, ConfigError, EnergyThreshold, install};
use sph_core::cases::martin_moyce::{martin_moyce, martin_moyce_builder};
use sph_core::checks::DEFAULT_WALL_PENETRATION;
use sph_core::{
    Domain, FluidBlock, Layer, Real, RunChecks, SimParams, Simulation, SimulationBuilder, Solid,
    Vec3,
};

/// A dam-break column of about `n` Large particles at spacing 0.01 m (aspect 1 : 1 : 2) at
/// the left of a tank four columns long, `c0 = 10 sqrt(2 g H)`.
pub fn dam_break_column(n: usize) -> Simulation {
    let s: Real = 0.01;
    let side = ((n as Real / 2.0).cbrt()).round() * s;
    let (lx, ly, lz) = (side, side, 2.0 * side);
    let tank = Vec3::new(4.0 * lx, ly, 1.5 * lz);
    let mut params = SimParams::new(Domain::new(Vec3::splat(-0.05), tank + Vec3::splat(0.05)), s);
    params.fluid.speed_of_sound = 10.0 * (2.0 * 9.81 * lz).sqrt();
    SimulationBuilder::new(params)
        .fluid_block(FluidBlock {
            min: Vec3::ZERO,
            max: Vec3::new(lx, ly, lz),
            layer: Layer::Large,
            velocity: Vec3::ZERO,
            material: 0,
        })
        .solid(Solid::Tank {
            min: Vec3::ZERO,
            max: tank,
            open_top: true,
        })
        .build()
        .expect("the dam-break column builds")
}

/// Thresholds under which no event fires: every pass of the adaptive step runs (the split /
/// merge decision included) on an unchanging particle set, so its cost is the criteria's.
pub fn no_event_config() -> AdaptivityConfig {
    AdaptivityConfig {
        energy_split: EnergyThreshold::Absolute(1e30),
        energy_merge: EnergyThreshold::Absolute(0.0),
        dist_split: 0.0,
        dist_merge: 0.05,
        ..AdaptivityConfig::default()
    }
}

/// The thresholds of `scenes/dam_break_adaptive.toml` in units of the Large spacing `s`:
/// split within `2 s` of the surface or above the step's 90th energy percentile, merge
/// deeper than `4 s` and below the median, the criteria every `interval` steps. Events fire
/// from the first evaluation on (the column's surface band splits), so Small particles are
/// present in the steps after it.
pub fn event_config(s: Real, interval: u32) -> AdaptivityConfig {
    AdaptivityConfig {
        dist_split: 2.0 * s,
        dist_merge: 4.0 * s,
        interval,
        ..AdaptivityConfig::default()
    }
}

/// Tank length of the adaptive Martin & Moyce runs (m): the front reaches it after `T ~ 4`.
pub const MM_TANK: Real = 0.3;

/// The issue #4 trio on the Martin & Moyce (1952) dam break (`sph_core::cases::martin_moyce`)
/// with `across` Large particles across the column and `n = 8` children per split:
/// - `coarse`: Large only, spacing `s_L = a / across`;
/// - `fine`: uniform at the Small spacing `s_L / cbrt(8) = s_L / 2`, which tiles the same
///   periodic slab (4 `s_L`).
pub fn martin_moyce_coarse_fine(across: usize) -> (SimParams, SimParams) {
    let mut coarse = martin_moyce(across, MM_TANK);
    coarse.split_count = 8;
    // All three runs evolve density (the adaptive default: with summation every split or
    // merge jolts its neighbours' pressure), so they differ in resolution only.
    coarse.density_method = sph_core::DensityMethod::CONTINUITY;
    let mut fine = coarse.clone();
    fine.spacing = coarse.layers().spacing[1];
    (coarse, fine)
}

/// The Martin & Moyce scene of `p` with walls sampled at `boundary_spacing`, with the wall
/// check the CLI runs by default ([`DEFAULT_WALL_PENETRATION`]): a run whose walls do not
/// hold fails with [`sph_core::StepError::WallPenetration`] instead of measuring a front that
/// leaked.
pub fn martin_moyce_scene(p: SimParams, boundary_spacing: Real) -> Simulation {
    let mut sim = martin_moyce_builder(p, MM_TANK)
        .boundary_spacing(boundary_spacing)
        .build()
        .expect("Martin & Moyce scene builds");
    sim.set_checks(RunChecks {
        wall_penetration: Some(DEFAULT_WALL_PENETRATION),
        ..RunChecks::default()
    })
    .expect("a valid wall check");
    sim
}

/// The adaptivity of the trio's adaptive run at Large spacing `s_l`: splits within `2 s_L` of
/// the surface (§4.3, geometric criterion) or, if `by_energy`, above the 90th percentile of
/// wavelet energy (eqs 9-11), merges deeper than `4 s_L`; the criteria are evaluated every
/// `interval` steps; everything else (the near-wall rule included) the library's default.
pub fn martin_moyce_adaptivity(s_l: Real, by_energy: bool, interval: u32) -> AdaptivityConfig {
    let mut config = AdaptivityConfig {
        dist_split: 2.0 * s_l,
        dist_merge: 4.0 * s_l,
        interval,
        ..AdaptivityConfig::default()
    };
    if !by_energy {
        config.energy_split = EnergyThreshold::Absolute(1e30);
        config.energy_merge = EnergyThreshold::Absolute(1e29);
    }
    config
}

/// The adaptive run of the trio: starts from `coarse` all Large with walls sampled at the
/// Small spacing, refined by `config` (e.g. [`martin_moyce_adaptivity`]).
pub fn martin_moyce_adaptive(
    coarse: SimParams,
    config: AdaptivityConfig,
) -> Result<Simulation, ConfigError> {
    let s_s = coarse.layers().spacing[1];
    let mut sim = martin_moyce_scene(coarse, s_s);
    install(&mut sim, config)?;
    Ok(sim)
}

/// The passes of the paper's Table 2 column "surface tracking" (SPEC §6): surface detection
/// (eq 12) and the distance field (Algorithm 1), by their timing names.
pub const SURFACE_TRACKING_PASSES: [&str; 2] = ["surface detection", "distance field"];

/// The pass of Table 2's column "split-merge" (§4.3-4.4), by its timing name.
pub const SPLIT_MERGE_PASS: &str = "split/merge";

/// The wavelet-energy pass (eqs 9-11), by its timing name: part of the adaptive step, in no
/// column of Table 2 of its own.
pub const WAVELET_PASS: &str = "wavelet energy";
