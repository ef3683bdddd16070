//! Refinement storm: criteria thresholds that split and merge on every step, for 1,000 steps.

use super::{DamBreak, run_checked};
use sph_core::KernelKind;
use sph_wavelet::refine::{AdaptivityConfig, EnergyThreshold, install};

/// The dam break of [`DamBreak`] (800 Large particles, continuity density: the adaptive
/// default) with the wavelet-energy thresholds set to low percentiles of the current
/// distribution, so that most particles qualify: Large particles above the 20th percentile
/// split, Small ones below the 15th merge, one at a time (`merge_whole_neighborhood` off),
/// instantaneously (`blend_steps` 1); distance thresholds 0 and 1e-9 m (no distance splits,
/// no merges of surface particles). Bounds over 1,000 steps:
/// - a stable run: no error, no particle leaves the domain, compression below the dam-break
///   bound of 0.28 (`cfl_sweep::check_dam_break`): refinement must not add a pressure spike
///   above the flow's own;
/// - total mass drifts by less than 1e-6 relative (SPEC §3);
/// - no particle is lost: each step's per-layer counts follow from the last step's by the
///   events alone (`large += merges - splits`, `small += n (splits - merges)`);
/// - at least one event per step on average.
///
/// Measured (min_age 20): 1153 splits, 561 merges, compression 0.014, mass drift 1.3e-15;
/// the column at rest has `e^ = 0` and takes ~20 steps to qualify, and 223 of the 1000 steps
/// have both a split and a merge. With summation density (eq 4) the same storm failed at step
/// 55 (`Overcompressed`), and before that check existed particles left the tank at 0.6 c0:
/// every event changed its neighbours' density at once.
#[test]
fn split_and_merge_storm_for_1000_steps() {
    check_storm(AdaptivityConfig::default().min_age);
}

/// The same storm with `min_age = 0`: a particle may split and its children merge back on
/// the next step (measured: 1238 splits, 670 merges, compression 0.018).
#[test]
fn storm_without_min_age() {
    check_storm(0);
}

fn check_storm(min_age: u32) {
    let (stats, err, events, max_drift) = storm(min_age);
    assert!(max_drift < 1e-6, "mass drift {max_drift:e}");
    if let Some(e) = err {
        panic!("the storm failed: {e}");
    }
    assert_eq!(stats.removed, 0, "particles left the domain");
    assert!(
        stats.max_compression < 0.28,
        "compression {}",
        stats.max_compression
    );
    assert!(events >= 1000, "{events} events in 1000 steps");
}

/// Runs the storm for 1,000 steps; returns the stats, the error, the number of events and the
/// largest relative mass drift before any particle escaped. Checks the per-layer bookkeeping
/// of every step.
fn storm(min_age: u32) -> (super::RunStats, Option<sph_core::StepError>, u64, f64) {
    let mut params = DamBreak::params(10, KernelKind::default());
    params.density_method = sph_core::DensityMethod::CONTINUITY;
    let mut sim = DamBreak::build(params);
    let config = AdaptivityConfig {
        energy_split: EnergyThreshold::Percentile {
            percentile: 20.0,
            floor: 0.0,
        },
        energy_merge: EnergyThreshold::Percentile {
            percentile: 15.0,
            floor: 0.0,
        },
        dist_split: 0.0,
        dist_merge: 1e-9,
        min_age,
        // The paper's instantaneous events, so the per-layer counts follow from the event
        // counts alone (mass blending keeps parents alive for `blend_steps`; it is tested in
        // sph-wavelet).
        blend_steps: 1,
        // One particle at a time, so merges come every step too.
        merge_whole_neighborhood: false,
        ..AdaptivityConfig::default()
    };
    install(&mut sim, config).unwrap();
    let n = sim.params().split_count as i64;
    let m0 = sim.particles().total_mass();
    let mut counts = sim.particles().count_per_layer();
    let mut escaped = false;
    let (mut max_drift, mut splits, mut merges, mut both) = (0.0f64, 0u64, 0u64, 0u64);
    let (stats, err) = run_checked(&mut sim, f64::INFINITY, 1_000, |sim, r| {
        let (s, m) = (r.refinement.splits as i64, r.refinement.merges as i64);
        both += (s > 0 && m > 0) as u64;
        splits += s as u64;
        merges += m as u64;
        let expect = [counts[0] as i64 + m - s, counts[1] as i64 + n * (s - m)];
        if r.removed > 0 {
            println!(
                "step {} (t = {:.4} s): {} particles left the domain; max speed {:.2}, {:?}",
                r.step, r.time, r.removed, r.max_speed, r.per_layer
            );
        } else {
            assert_eq!(
                [r.per_layer[0] as i64, r.per_layer[1] as i64],
                expect,
                "step {}: {s} splits, {m} merges from {counts:?}",
                r.step
            );
        }
        counts = r.per_layer;
        escaped |= r.removed > 0;
        if !escaped {
            let drift = (sim.particles().total_mass() - m0).abs() / m0;
            max_drift = max_drift.max(drift);
        }
    });
    println!(
        "storm (min_age {min_age}): {stats:?}, {splits} splits, {merges} merges, final {counts:?}, max mass drift {max_drift:.2e}, steps with both: {both}"
    );
    (stats, err, splits + merges, max_drift)
}
