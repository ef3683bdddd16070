//! `sph bench table2`: the paper's Table 2 on our code (SPEC §6): ms per step of a normal SPH
//! step, an adaptive step, surface tracking and split-merge, at 16,000 and 120,000 particles
//! (960,000 with `--full`), with particle-steps per second and the 1 -> 2 thread speed-up.
//!
//! The scene is `sph_wavelet::scenes::dam_break_column` (the `refine` criterion bench and the
//! `overhead` example's), the adaptive step that scene with every adaptive pass installed
//! under `no_event_config` thresholds: every criterion and the split/merge decision run, no
//! event fires, so both runs keep the same particles and the difference is the adaptive
//! passes alone. Per-pass times are `Simulation::timings`. A third run, "with events", takes
//! the thresholds of `scenes/dam_break_adaptive.toml` (`event_config`): the surface band
//! splits at the first evaluation, and the steps timed after [`EVENT_WARMUP`] steps have
//! Small particles, blends, splits and merges, and the list rebuilds that events force.

use sph_core::Simulation;
use sph_wavelet::refine::{AdaptivityConfig, install};
use sph_wavelet::scenes::{
    SPLIT_MERGE_PASS, SURFACE_TRACKING_PASSES, WAVELET_PASS, dam_break_column, event_config,
    no_event_config,
};

/// Steps of the run with events before it is timed: the first evaluation's splits and two
/// blends of 20 steps (`AdaptivityConfig::blend_steps`) after it.
pub const EVENT_WARMUP: usize = 40;

/// The paper's rows (SPEC §6, Table 2): particles, normal, adaptive, surface tracking,
/// split-merge (ms per frame, one core of a 2.4 GHz Core i7).
pub const PAPER: [(usize, f64, f64, f64, f64); 3] = [
    (16_000, 107.0, 405.0, 248.0, 2.0),
    (120_000, 1508.0, 3123.0, 1869.0, 19.0),
    (960_000, 12_500.0, 21_600.0, 12_900.0, 104.0),
];

/// One measured size at one thread count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Fluid particles.
    pub particles: usize,
    /// Rayon threads.
    pub threads: usize,
    /// Plain step (ms).
    pub normal_ms: f64,
    /// Adaptive step (ms).
    pub adaptive_ms: f64,
    /// Surface detection + distance field (ms per step).
    pub surface_ms: f64,
    /// Wavelet energy (ms per step).
    pub wavelet_ms: f64,
    /// Split/merge decision and events (ms per step).
    pub split_merge_ms: f64,
    /// Adaptive step with events (ms), after [`EVENT_WARMUP`] steps.
    pub events_ms: f64,
    /// Fluid particles at the end of the run with events, and how many of them are Small.
    pub events_particles: (usize, usize),
}

/// Mean wall time per step (s) of `steps` steps after `warmup`, timings reset after warm-up.
fn time_steps(sim: &mut Simulation, warmup: usize, steps: usize) -> Result<f64, String> {
    for _ in 0..warmup {
        sim.step().map_err(|e| e.to_string())?;
    }
    sim.reset_timings();
    let t = std::time::Instant::now();
    for _ in 0..steps {
        sim.step().map_err(|e| e.to_string())?;
    }
    Ok(t.elapsed().as_secs_f64() / steps as f64)
}

/// Milliseconds per step of the passes named `names`.
fn pass_ms(sim: &Simulation, names: &[&str], steps: usize) -> f64 {
    let total: f64 = sim
        .timings()
        .entries()
        .iter()
        .filter(|e| names.contains(&e.name))
        .map(|e| e.total.as_secs_f64())
        .sum();
    1e3 * total / steps as f64
}

/// Measures one size on a rayon pool of `threads` threads, with the neighbour skin `skin`
/// (`None`: the solver's default) and the criteria evaluated every `interval` steps.
pub fn measure(
    n: usize,
    threads: usize,
    warmup: usize,
    steps: usize,
    skin: Option<f64>,
    interval: u32,
) -> Result<Timing, String> {
    let build = || {
        let mut sim = dam_break_column(n);
        if let Some(s) = skin {
            sim.set_neighbor_skin(s).map_err(|e| e.to_string())?;
        }
        Ok::<_, String>(sim)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| {
        let mut plain = build()?;
        let normal = time_steps(&mut plain, warmup, steps)?;
        let mut adaptive = build()?;
        let config = AdaptivityConfig {
            interval,
            ..no_event_config()
        };
        install(&mut adaptive, config).map_err(|e| e.to_string())?;
        let adaptive_s = time_steps(&mut adaptive, warmup, steps)?;
        let mut events = build()?;
        let spacing = events.params().spacing;
        install(&mut events, event_config(spacing, interval)).map_err(|e| e.to_string())?;
        let events_s = time_steps(&mut events, EVENT_WARMUP, steps)?;
        let [large, small] = events.particles().count_per_layer();
        Ok(Timing {
            particles: plain.particles().len(),
            threads,
            normal_ms: 1e3 * normal,
            adaptive_ms: 1e3 * adaptive_s,
            surface_ms: pass_ms(&adaptive, &SURFACE_TRACKING_PASSES, steps),
            wavelet_ms: pass_ms(&adaptive, &[WAVELET_PASS], steps),
            split_merge_ms: pass_ms(&adaptive, &[SPLIT_MERGE_PASS], steps),
            events_ms: 1e3 * events_s,
            events_particles: (large + small, small),
        })
    })
}

/// The markdown table: for each size, our 1-thread and 2-thread rows beside the paper's.
pub fn markdown(rows: &[Timing]) -> String {
    let mut out = String::from(
        "| particles | source | normal SPH (ms) | adaptive SPH (ms) | surface tracking (ms) | split-merge (ms) | wavelet energy (ms) | particle-steps/s (normal) | particle-steps/s (adaptive) | speed-up 1->2 threads (normal / adaptive) | with events (ms) | with events: particles (Small) |\n|---:|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---|\n",
    );
    let mut sizes: Vec<usize> = rows.iter().map(|r| r.particles).collect();
    sizes.dedup();
    for n in sizes {
        let paper = PAPER
            .iter()
            .min_by_key(|p| p.0.abs_diff(n))
            .expect("paper rows");
        out += &format!(
            "| {} | paper (1 thread) | {} | {} | {} | {} | - | {:.0} | {:.0} | - | - | - |\n",
            paper.0,
            paper.1,
            paper.2,
            paper.3,
            paper.4,
            paper.0 as f64 / (paper.1 * 1e-3),
            paper.0 as f64 / (paper.2 * 1e-3)
        );
        let one = rows.iter().find(|r| r.particles == n && r.threads == 1);
        for r in rows.iter().filter(|r| r.particles == n) {
            let speedup = match (one, r.threads) {
                (Some(o), t) if t > 1 => format!(
                    "{:.2} / {:.2}",
                    o.normal_ms / r.normal_ms,
                    o.adaptive_ms / r.adaptive_ms
                ),
                _ => "-".into(),
            };
            out += &format!(
                "| {} | ours ({} thread{}) | {:.1} | {:.1} | {:.1} | {:.2} | {:.1} | {:.0} | {:.0} | {} | {:.1} | {} ({}) |\n",
                r.particles,
                r.threads,
                if r.threads == 1 { "" } else { "s" },
                r.normal_ms,
                r.adaptive_ms,
                r.surface_ms,
                r.split_merge_ms,
                r.wavelet_ms,
                r.particles as f64 / (r.normal_ms * 1e-3),
                r.particles as f64 / (r.adaptive_ms * 1e-3),
                speedup,
                r.events_ms,
                r.events_particles.0,
                r.events_particles.1
            );
        }
    }
    out
}

/// The fastest of repeated measurements of one size and thread count, column by column
/// (the minimum is the measurement least disturbed by other load on the machine).
pub fn fastest(runs: &[Timing]) -> Option<Timing> {
    let mut it = runs.iter().copied();
    let first = it.next()?;
    Some(it.fold(first, |a, b| Timing {
        normal_ms: a.normal_ms.min(b.normal_ms),
        adaptive_ms: a.adaptive_ms.min(b.adaptive_ms),
        surface_ms: a.surface_ms.min(b.surface_ms),
        wavelet_ms: a.wavelet_ms.min(b.wavelet_ms),
        split_merge_ms: a.split_merge_ms.min(b.split_merge_ms),
        events_ms: a.events_ms.min(b.events_ms),
        ..a
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The run with events has Small particles, and more particles than it started with,
    /// when it is timed.
    #[test]
    fn the_run_with_events_is_timed_with_small_particles() {
        let t = measure(2_000, 1, 3, 4, None, 4).unwrap();
        let (n, small) = t.events_particles;
        assert!(small > 0 && n > t.particles, "{t:?}");
        assert!(t.events_ms > 0.0 && t.normal_ms > 0.0 && t.adaptive_ms > 0.0);
    }
}
