//! Extension points: extra forces (surface tension, ...) and passes that run at fixed stages
//! of Algorithm 2 (refinement criteria, split/merge, air resistance).
//!
//! A pass that a scene does not configure is never built, so it never runs and never shows in
//! the timing report.

use crate::StepError;
use crate::boundary::Boundary;
use crate::grid::Neighbors;
use crate::math::{Real, Vec3};
use crate::params::{LayerParams, SimParams};
use crate::particles::Particles;

/// What a pass or force sees of the current step.
#[derive(Clone, Copy)]
pub struct StepContext<'a> {
    /// Parameters.
    pub params: &'a SimParams,
    /// Layer constants.
    pub layers: &'a LayerParams,
    /// Fluid-fluid neighbour lists of this step; `None` once a pass has added or removed
    /// particles in this step (the lists no longer match the store).
    pub neighbors: Option<&'a Neighbors>,
    /// Boundary particles.
    pub boundary: &'a Boundary,
    /// Fluid-boundary neighbour lists (query: fluid particle, target: boundary particle).
    pub boundary_neighbors: Option<&'a Neighbors>,
    /// Time step of this step (s).
    pub dt: Real,
    /// Step number.
    pub step: u64,
    /// Simulated time at the start of the step (s).
    pub time: Real,
}

/// A force added to the accelerations after pressure, viscosity and gravity.
pub trait Force: Send {
    /// Name in the timing report.
    fn name(&self) -> &'static str;
    /// Adds this force's acceleration to `acc` (one entry per particle).
    fn apply(&mut self, ctx: &StepContext<'_>, particles: &mut Particles, acc: &mut [Vec3]);
}

/// Where in the step a [`Pass`] runs (Algorithm 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    /// After the neighbour search, before density: surface, distance field, wavelet energy
    /// (Algorithm 2, lines 1-3).
    BeforeDensity,
    /// After the velocity update, before advection: split/merge, air resistance (lines 6-7).
    AfterVelocity,
}

/// Counts a pass reports back, summed into the step report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PassOutcome {
    /// Particles split this step.
    pub splits: u64,
    /// Merge events this step.
    pub merges: u64,
}

/// A per-step pass at a fixed [`Stage`].
pub trait Pass: Send {
    /// Name in the timing report.
    fn name(&self) -> &'static str;
    /// Where it runs.
    fn stage(&self) -> Stage;
    /// Whether it runs this step (evaluated before it reads anything).
    fn should_run(&self, _step: u64) -> bool {
        true
    }
    /// Runs the pass. It may add and remove particles through the store's own methods.
    fn run(
        &mut self,
        ctx: &StepContext<'_>,
        particles: &mut Particles,
    ) -> Result<PassOutcome, StepError>;
}
