//! The run loop: steps a simulation to the scene's end time and writes a frame every
//! `1/frame_rate` simulated seconds.

use crate::recording::{FrameStats, McapSink, RecordingError};
use crate::scene::Scene;
use sph_core::{Simulation, StepError, StepReport};
use std::io::{Seek, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// It reached the end time.
    Completed,
    /// The stop flag was raised (Ctrl-C); the frames so far are written.
    Interrupted,
    /// A step failed; nothing of the failed state was written.
    Failed(StepError),
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct RunSummary {
    /// How it ended.
    pub outcome: Outcome,
    /// Frames written.
    pub frames: u64,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time reached (s).
    pub time: f64,
    /// Wall time of the loop.
    pub wall: Duration,
    /// Particles removed because they left the domain (`checks.leaving_domain = "remove"`).
    pub removed: u64,
    /// The first step that removed any, and its time (s).
    pub first_removal: Option<(u64, f64)>,
    /// The largest energy gain the energy check saw, a fraction of its reference energy
    /// (`None` with the check off).
    pub largest_energy_gain: Option<f64>,
}

impl RunSummary {
    /// The warning the summary gives about particles that left the domain, if any left.
    pub fn removal_warning(&self) -> Option<String> {
        let (step, time) = self.first_removal?;
        Some(format!(
            "{} particle(s) left the domain and were removed, the first in step {step} (t = {time:.4} s); they are missing from the frames after it (set checks.leaving_domain = \"error\" to stop the run there instead)",
            self.removed
        ))
    }
}

/// Counts summed between two frames.
#[derive(Default)]
struct Since {
    splits: u64,
    merges: u64,
    removed: u64,
}

fn frame_stats(sim: &Simulation, last: Option<&StepReport>, since: &Since) -> FrameStats {
    let layers = sim.particles().count_per_layer();
    let max_speed = last.map_or_else(
        || {
            sim.particles()
                .v
                .iter()
                .map(|v| v.length())
                .fold(0.0, f64::max)
        },
        |r| r.max_speed,
    );
    FrameStats {
        step: sim.step_count(),
        time: sim.time(),
        dt: last.map_or(0.0, |r| r.dt),
        particles_large: layers[0] as u64,
        particles_small: layers[1] as u64,
        max_speed,
        mean_density_error: last.map_or(0.0, |r| r.mean_density_error),
        max_compression: last.map_or(0.0, |r| r.max_compression),
        splits: since.splits,
        merges: since.merges,
        removed: since.removed,
    }
}

/// Runs `sim` (built from `scene`) to `scene.end_time()`, writing the initial state and
/// then a frame each time the simulated time passes a multiple of `1/frame_rate`, plus the
/// final state. `stop` is polled after every step; `on_step` sees every step report and the
/// number of frames written.
///
/// Only writing errors are returned as `Err`; a failed step ends the run with
/// [`Outcome::Failed`] and leaves the recording valid up to the last good frame. The caller
/// still calls [`McapSink::finish`].
pub fn run<W: Write + Seek>(
    sim: &mut Simulation,
    scene: &Scene,
    sink: &mut McapSink<W>,
    stop: &AtomicBool,
    on_step: &mut dyn FnMut(&StepReport, u64),
) -> Result<RunSummary, RecordingError> {
    let start = Instant::now();
    let end = scene.end_time();
    let period = 1.0 / scene.frame_rate();
    let eps = 1e-9 * period;
    let mut since = Since::default();
    let mut last: Option<StepReport> = None;
    sink.write_frame(sim.time(), sim.particles(), &frame_stats(sim, None, &since))?;
    let mut next_frame = 1u64;
    let mut written_at = sim.step_count();
    let (mut removed, mut first_removal) = (0u64, None);
    let outcome = loop {
        if sim.time() >= end - eps {
            break Outcome::Completed;
        }
        if stop.load(Ordering::Relaxed) {
            break Outcome::Interrupted;
        }
        let report = match sim.step() {
            Ok(r) => r,
            Err(e) => break Outcome::Failed(e),
        };
        since.splits += report.refinement.splits;
        since.merges += report.refinement.merges;
        since.removed += report.removed as u64;
        if report.removed > 0 {
            removed += report.removed as u64;
            first_removal.get_or_insert((report.step, report.time));
        }
        last = Some(report);
        let done = sim.time() >= end - eps;
        if sim.time() >= next_frame as f64 * period - eps || done {
            sink.write_frame(
                sim.time(),
                sim.particles(),
                &frame_stats(sim, last.as_ref(), &since),
            )?;
            since = Since::default();
            written_at = sim.step_count();
            next_frame = ((sim.time() + eps) / period).floor() as u64 + 1;
        }
        on_step(&report, sink.frames());
    };
    // An interrupted run also keeps its last good state.
    if outcome == Outcome::Interrupted && written_at != sim.step_count() {
        sink.write_frame(
            sim.time(),
            sim.particles(),
            &frame_stats(sim, last.as_ref(), &since),
        )?;
    }
    Ok(RunSummary {
        outcome,
        frames: sink.frames(),
        steps: sim.step_count(),
        time: sim.time(),
        wall: start.elapsed(),
        removed,
        first_removal,
        largest_energy_gain: sim.largest_energy_gain(),
    })
}
