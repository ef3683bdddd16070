//! Run checks beyond the built-in ones (non-finite values, the CFL bound, over-compression,
//! supersonic particles): failures that leave every value finite and would otherwise be
//! written out as if they were a flow (issue #6: "a failure is detected and reported, not
//! silently written out").
//!
//! - **Energy gain** ([`EnergyCheck`]): in a closed system (walls at rest, constant gravity)
//!   the fluid's kinetic + potential + elastic energy ([`crate::energy`]) can only fall. After
//!   every step the check compares it with its value when the check was enabled (the state as
//!   built: a lattice at rest density stores no elastic energy), or at the end of the gravity
//!   ramp ([`crate::SimParams::gravity_ramp`]) when gravity stops changing; a gain above
//!   `tolerance x scale` fails the step with [`StepError::EnergyGain`]. So a start whose
//!   summation density (eq 4) is far from the rest density, such as a jittered lattice, is
//!   caught in its first steps: the elastic energy it reveals is energy the scene as built did
//!   not have. The energy is
//!   measured after advection, before particles that left the domain are removed; what they
//!   carried out is then taken off the baseline.
//! - **Particles leaving the domain** ([`LeavingDomain`]): by default such particles are
//!   removed and counted ([`crate::StepReport::removed`], [`crate::Simulation::removed_total`]);
//!   with [`LeavingDomain::Fail`] the step fails with [`StepError::LeftDomain`] instead.
//! - **Wall penetration** ([`RunChecks::wall_penetration`]): a fluid particle deeper inside a
//!   wall or obstacle ([`crate::Solid::sampled_depth`]: in its wall particles, so not over an
//!   open tank's rim) than a given fraction of the spacing fails the
//!   step with [`StepError::WallPenetration`]. The first layer of wall particles sits half a
//!   spacing outside the wall face, so a particle half a spacing through the face has reached
//!   it: the wall no longer holds the fluid, whatever the energy says.
//!
//! What the energy check does not count, and where it therefore must stay off: surface
//! tension's surface energy (a merging droplet turns it into kinetic energy), forces added with
//! [`crate::Simulation::add_force`], the energy a split or merge adds or removes, and that of
//! particle shifting's velocity correction ([`crate::shifting`], not measured). A domain
//! periodic along gravity has no potential energy, so it is refused there.

use crate::builder::Solid;
use crate::energy;
use crate::error::StepError;
use crate::math::Real;
use crate::params::{ParamError, SimParams};
use crate::particles::Particles;

/// The reference energy the tolerance of an [`EnergyCheck`] is a fraction of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EnergyScale {
    /// The free energy at the baseline ([`energy::free_energy`]): kinetic + elastic + the
    /// potential energy above the lowest particle (a dam break: about `M g H / 2`).
    Free,
    /// A fixed energy (J), e.g. the kinetic energy of an impact.
    Joules(Real),
}

/// Fail a step when the energy of a closed system rises above its start by more than
/// `tolerance x scale`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyCheck {
    /// The allowed gain, a fraction of `scale` (> 0).
    pub tolerance: Real,
    /// What the tolerance is a fraction of.
    pub scale: EnergyScale,
}

impl EnergyCheck {
    /// A gain of at most `tolerance` of the free energy.
    pub fn of_free_energy(tolerance: Real) -> Self {
        Self {
            tolerance,
            scale: EnergyScale::Free,
        }
    }
}

/// What happens to a particle that leaves the domain (on a non-periodic axis).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LeavingDomain {
    /// Removed and counted in [`crate::StepReport::removed`] (the default).
    #[default]
    Remove,
    /// The step fails with [`StepError::LeftDomain`].
    Fail,
}

/// The checks a simulation runs after every step ([`crate::Simulation::set_checks`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunChecks {
    /// The energy check, off when `None` (the default).
    pub energy: Option<EnergyCheck>,
    /// Particles leaving the domain.
    pub leaving_domain: LeavingDomain,
    /// The deepest a fluid particle may go into a solid, a fraction of the (Large) spacing;
    /// off when `None` (the default; the CLI's default is [`DEFAULT_WALL_PENETRATION`]).
    pub wall_penetration: Option<Real>,
}

/// The usual [`RunChecks::wall_penetration`]: half a spacing, where the first wall layer
/// sits. Stable runs of the stress suite's dam break stay outside the walls (`penetration` in
/// tests/stability/mod.rs, the same bound).
pub const DEFAULT_WALL_PENETRATION: Real = 0.5;

impl RunChecks {
    /// Checks the values against `params`: a positive finite tolerance and scale, and no
    /// energy check in a domain periodic along gravity.
    pub fn validate(&self, params: &SimParams) -> Result<(), ParamError> {
        if let Some(w) = self.wall_penetration
            && !(w.is_finite() && w > 0.0)
        {
            return Err(ParamError::new(
                "checks.wall_penetration",
                w,
                "must be a finite fraction > 0 of the spacing",
            ));
        }
        let Some(e) = self.energy else {
            return Ok(());
        };
        if !(e.tolerance.is_finite() && e.tolerance > 0.0) {
            return Err(ParamError::new(
                "checks.energy_gain",
                e.tolerance,
                "must be a finite fraction > 0 of the reference energy",
            ));
        }
        if let EnergyScale::Joules(j) = e.scale
            && !(j.is_finite() && j > 0.0)
        {
            return Err(ParamError::new(
                "checks.energy_scale",
                j,
                "must be a finite energy > 0 (J)",
            ));
        }
        let g = params.gravity;
        if let Some(k) = (0..3).find(|&k| params.domain.periodic[k] && g[k] != 0.0) {
            return Err(ParamError::new(
                "checks.energy_gain",
                e.tolerance,
                format!(
                    "the domain is periodic along axis {k}, which gravity has a component on: the potential energy is not defined there, so the energy check must stay off"
                ),
            ));
        }
        Ok(())
    }
}

/// The energy baseline of a running check.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Baseline {
    /// Energy at the baseline, less what left the domain since (J).
    energy: Real,
    /// `tolerance x scale` (J).
    allowed: Real,
}

impl Baseline {
    /// The baseline of `check` at the particles `p`.
    fn of(check: &EnergyCheck, params: &SimParams, p: &Particles) -> Self {
        let e = energy::measure(params, params.gravity, p);
        let scale = match check.scale {
            EnergyScale::Free => energy::free_energy(&e, params.gravity, p),
            EnergyScale::Joules(j) => j,
        };
        Self {
            energy: e.total(),
            allowed: check.tolerance * scale,
        }
    }
}

/// The state of the checks of one simulation.
#[derive(Clone, Debug, Default)]
pub(crate) struct Monitor {
    pub(crate) checks: RunChecks,
    baseline: Option<Baseline>,
    /// Largest gain seen so far, a fraction of the scale.
    pub(crate) largest_gain: Option<Real>,
}

impl Monitor {
    /// The checks of a simulation whose particles are `p` at time `time`: the energy baseline
    /// is the energy of `p` as it stands (densities as stored, e.g. the rest density of a
    /// freshly built lattice), or, while gravity is still ramping up, that after the first
    /// step at the end of the ramp.
    pub(crate) fn new(checks: RunChecks, params: &SimParams, p: &Particles, time: Real) -> Self {
        let mut m = Self {
            checks,
            ..Self::default()
        };
        if let Some(check) = checks.energy
            && time >= params.gravity_ramp
        {
            m.baseline = Some(Baseline::of(&check, params, p));
        }
        m
    }

    /// Runs the checks on the advected particles of step `step` (ending at `time`), of which
    /// `leaving` are outside the domain, `is_leaving(i)` saying which; `solids` are the walls
    /// and obstacles, with the thickness of their wall particles.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn after_advection(
        &mut self,
        params: &SimParams,
        p: &Particles,
        (solids, thickness): (&[Solid], Real),
        leaving: usize,
        is_leaving: impl Fn(usize) -> bool + Sync,
        step: u64,
        time: Real,
    ) -> Result<(), StepError> {
        if leaving > 0 && self.checks.leaving_domain == LeavingDomain::Fail {
            let i = (0..p.len())
                .find(|&i| is_leaving(i))
                .expect("one is leaving");
            return Err(StepError::LeftDomain {
                id: p.id[i],
                position: p.x[i].to_array(),
                count: leaving,
                step,
                time,
            });
        }
        if let Some(fraction) = self.checks.wall_penetration {
            let limit = fraction * params.spacing;
            let periodic = params.domain.periodic;
            let inside = |i: usize| {
                solids
                    .iter()
                    .map(|s| s.sampled_depth(p.x[i], periodic, thickness))
                    .enumerate()
                    .find(|&(_, d)| d > limit)
            };
            // The first in store order, whatever the thread count.
            if let Some(i) = crate::reduce::first_idx(p.len(), |i| inside(i).is_some()) {
                let (solid, depth) = inside(i).expect("found");
                return Err(StepError::WallPenetration {
                    id: p.id[i],
                    position: p.x[i].to_array(),
                    depth,
                    limit,
                    solid,
                    step,
                    time,
                });
            }
        }
        let Some(check) = self.checks.energy else {
            return Ok(());
        };
        // The potential is that of the constant gravity: no baseline before the ramp ends.
        if time < params.gravity_ramp {
            return Ok(());
        }
        let g = params.gravity;
        let now = energy::measure(params, g, p);
        let base = *self
            .baseline
            .get_or_insert_with(|| Baseline::of(&check, params, p));
        let gain = now.total() - base.energy;
        let scale = base.allowed / check.tolerance;
        let fraction = if scale > 0.0 { gain / scale } else { 0.0 };
        self.largest_gain = Some(self.largest_gain.map_or(fraction, |g| g.max(fraction)));
        if gain > base.allowed {
            return Err(StepError::EnergyGain {
                start: base.energy,
                now: now.total(),
                scale,
                tolerance: check.tolerance,
                step,
                time,
            });
        }
        if leaving > 0 {
            let out = energy::measure_where(params, g, p, &is_leaving).total();
            self.baseline = Some(Baseline {
                energy: base.energy - out,
                ..base
            });
        }
        Ok(())
    }
}
