//! The adaptive step (Algorithm 2): the criteria as passes before density, split/merge after
//! the velocity update, configured by [`AdaptivityConfig`].
//!
//! | line of Algorithm 2 | pass | stage | column written |
//! |---|---|---|---|
//! | 1 surface particles | [`SurfacePass`] "surface detection" | before density | `surface` |
//! | 2 distance field | [`DistanceFieldPass`] "distance field" | before density | `surface_distance` |
//! | 3 wavelet energy | [`WaveletEnergyPass`] "wavelet energy" | before density | `wavelet_energy` |
//! | 3 (issue #8) material interface | [`MaterialInterfacePass`] "material interface" | before density | `material_interface` |
//! | 6 split and merge | [`SplitMergePass`] "split/merge" | after velocity | `refine_birth` |
//!
//! Lines 4, 5 and 8 are the solver's own; line 7 (air resistance) is a later pass of the
//! surface-tension model. [`install`] builds and adds the four passes (five with
//! [`AdaptivityConfig::interface`]); a scene without an `[adaptivity]` table builds none of
//! them.
//!
//! **Material interfaces** (issue #8, [`crate::criterion::interface`]): with
//! [`AdaptivityConfig::interface`] set, a Large particle also splits when the wavelet transform
//! of the material indicator `chi` exceeds `split`, and a Small one merges only when
//! `chi <= merge`; the velocity's wavelet energy alone does not see two fluids at rest.
//!
//! **Decision (§4.3)** with hysteresis: a Large particle splits when `e^ > energy_split` or
//! `d < dist_split`; a Small particle may merge when `e^ < energy_merge` and `d > dist_merge`.
//! Validation requires `energy_merge < energy_split` and `dist_merge > dist_split`, so no
//! particle can satisfy both rules, and a particle created by an event may not take part in
//! another one for `min_age` steps.
//!
//! **Blending.** Events hand the mass over in `blend_steps` stages (temporal blending, Orthmann
//! & Kolb 2012; [`sph_core::refine::Blend`]): the density spike of an instantaneous split of a
//! block at rest (max |rho/rho0 - 1| 0.23) drops to 0.086 with the default 20 stages (test
//! `density_disturbance_of_a_split_is_damped_by_mass_blending`). Particles of a blend in
//! progress take part in no other event; the pass runs every step while blends are pending.
//!
//! **Whole-neighbourhood merging** (`merge_whole_neighborhood`, default on): a Small particle
//! is mergeable only when every Small neighbour within `h_L` is mergeable too. Merging one
//! particle at a time among Small ones re-split 99.5 % of the merged particles within 100
//! steps in a steady flow; with the rule the churn falls ~90-fold (test
//! `hysteresis_counts_resplits_of_just_merged_particles_in_a_steady_flow`).
//!
//! **Merge groups** are formed greedily in store order (which is deterministic: the Morton
//! order of the step): an unclaimed mergeable Small particle takes its `n - 1` nearest
//! unclaimed mergeable Small neighbours of its own material within `h_S` (ties broken by id;
//! particles of different materials never merge); a particle that
//! cannot complete a group of `n` stays Small, so every Large particle has the nominal mass.
//! The loop is sequential over the candidates only, and nothing in it depends on threads.
//!
//! **Walls** (`near_wall_events`, default off): a particle with a wall particle within its own
//! support (its wall list: `h_L` for a Large one, `h_S` for a Small one) neither splits nor
//! merges; it keeps its layer until the flow carries it away from the wall. An event beside a
//! wall puts particles where the wall cuts the support: children squeezed in front of the
//! wall (`keep_children_off_walls`), a merged particle at the centre of a group the wall
//! truncates. With the continuity density these carry over (nothing sees the packing), and
//! beside the floor, where the pressure is highest, the fluid then went into the walls.
//! Measured with the wall check (half a Large spacing), criteria every 4 steps, failure time
//! before / with the rule: adaptive Martin & Moyce (`scenes::martin_moyce_adaptive`),
//! distance criterion only, 8 Large across 0.043 / 0.293 s, 16 across 0.024 / 0.165 s; with
//! the energy criterion too, 16 across 0.056 s / none before 0.176 s (the payoff compares
//! fronts up to `T = 3`, t = 0.162 s); `scenes/dam_break_adaptive.toml` 0.431 / 0.503 s.
//! Forbidding merges only beside walls: 8 across 0.128 s; no merges anywhere: 0.706 s.

use crate::criterion::{
    DISTANCE_COLUMN, ENERGY_COLUMN, INTERFACE_COLUMN, Neighborhood, SURFACE_COLUMN,
    SurfaceDetector, WaveletForm, detect_surface, distance_field, lists_for, material_interface,
    wavelet_energy,
};
use rayon::prelude::*;
use sph_core::refine::{
    Blend, EventSettings, Events, MergeWeighting, apply_events, index_by_id, wall_safe_split_radius,
};
use sph_core::{
    Layer, Particles, Pass, PassOutcome, Real, Simulation, Stage, StepContext, StepError,
};

/// Column of the step in which a particle was created by a split or merge.
pub const BIRTH_COLUMN: &str = "refine_birth";
/// Birth step of particles that were never split or merged.
pub const NEVER: Real = -1.0e12;

/// An energy threshold, absolute or relative to the current energy distribution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EnergyThreshold {
    /// A fixed value of `e^` (J/m, see [`wavelet_energy`](mod@crate::criterion::wavelet_energy)).
    Absolute(Real),
    /// The `percentile`-th percentile (0-100) of `e^` over all particles at this evaluation,
    /// but at least `floor`, so that still water, whose energies are all round-off, refines
    /// nothing.
    Percentile {
        /// Percentile, in [0, 100].
        percentile: Real,
        /// Lower bound of the threshold (J/m, >= 0).
        floor: Real,
    },
}

impl EnergyThreshold {
    /// The threshold value for the energies `e` (any order; `e` is reordered). A percentile
    /// is the value of rank `round(p / 100 (n - 1))`, found by selection (`O(n)`, not a sort:
    /// at 120k particles the sort took 4 ms of the 6 ms split/merge pass).
    pub fn resolve(&self, e: &mut [Real]) -> Real {
        match *self {
            EnergyThreshold::Absolute(v) => v,
            EnergyThreshold::Percentile { percentile, floor } => {
                if e.is_empty() {
                    return floor;
                }
                let k = ((percentile / 100.0) * (e.len() - 1) as Real).round() as usize;
                let (_, v, _) = e.select_nth_unstable_by(k.min(e.len() - 1), Real::total_cmp);
                v.max(floor)
            }
        }
    }
}

/// Everything the `[adaptivity]` table of a scene sets. Plain data: the CLI maps TOML onto it,
/// then [`AdaptivityConfig::validate`] checks it once.
///
/// ```
/// use sph_wavelet::refine::{AdaptivityConfig, EnergyThreshold};
/// let mut c = AdaptivityConfig::default();
/// c.dist_split = 0.03;
/// c.dist_merge = 0.08;
/// c.validate().unwrap();
/// c.energy_merge = EnergyThreshold::Absolute(2.0);
/// c.energy_split = EnergyThreshold::Absolute(1.0);
/// let e = c.validate().unwrap_err();
/// assert_eq!(e.field, "adaptivity.energy_merge");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptivityConfig {
    /// Form of eqs 9-11 (`criterion`, default `"relative"`).
    pub criterion: WaveletForm,
    /// Split when `e^` is above (default: 90th percentile, floor 1e-6 J/m).
    pub energy_split: EnergyThreshold,
    /// Merge only when `e^` is below (default: 50th percentile, floor 0).
    pub energy_merge: EnergyThreshold,
    /// Split when the distance to the surface is below (m, default 0.05).
    pub dist_split: Real,
    /// Merge only when the distance to the surface is above (m, default 0.1).
    pub dist_merge: Real,
    /// Surface detector (default: centroid offset above 0.2 h).
    pub surface: SurfaceDetector,
    /// Children sit at this fraction of the parent's radius (half its spacing), in (0, 1]
    /// (default 0.8, which puts the three children of n = 3 one Small spacing apart).
    pub split_radius: Real,
    /// Placement of merged particles (default: the paper's volume weighting).
    pub merge_weighting: MergeWeighting,
    /// Steps a particle created by a split or merge waits before another event (default 20).
    pub min_age: u32,
    /// Evaluate the criteria and refine every this many steps (default 4, >= 1). Measured
    /// (`sph bench table2`, 118,638 particles, 2 threads): the adaptive step costs 1.70 x a
    /// plain one at 1 and 1.19 x at 4; the adaptive Martin & Moyce front error (8 Large
    /// across, `payoff` example) 3.29 % at 1 and 3.56 % at 4.
    pub interval: u32,
    /// Steps `K >= 1` over which an event hands the mass from the old particles to the new
    /// ones (temporal blending, Orthmann & Kolb 2012; [`sph_core::refine::Blend`]); 1 is the
    /// paper's instantaneous split and merge (default 20).
    pub blend_steps: u32,
    /// Merge a Small particle only when every Small neighbour within `h_L` may merge too
    /// (default true).
    pub merge_whole_neighborhood: bool,
    /// Split and merge also particles with a wall particle within their support (default
    /// false: such a particle keeps its layer; see the module docs, "Walls").
    pub near_wall_events: bool,
    /// Seed of the child placement (default 0).
    pub seed: u64,
    /// Refinement at material interfaces (default `None`: off).
    pub interface: Option<InterfaceThresholds>,
}

/// Thresholds of the material-interface criterion `chi`
/// ([`crate::criterion::material_interface`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterfaceThresholds {
    /// A Large particle splits when `chi > split` (in [0, 1), default 0: any particle of
    /// another material within `h_S`).
    pub split: Real,
    /// A Small particle merges only when `chi <= merge` (in [0, split], default 0).
    pub merge: Real,
}

impl Default for InterfaceThresholds {
    fn default() -> Self {
        Self {
            split: 0.0,
            merge: 0.0,
        }
    }
}

impl Default for AdaptivityConfig {
    fn default() -> Self {
        Self {
            criterion: WaveletForm::default(),
            energy_split: EnergyThreshold::Percentile {
                percentile: 90.0,
                floor: 1e-6,
            },
            energy_merge: EnergyThreshold::Percentile {
                percentile: 50.0,
                floor: 0.0,
            },
            dist_split: 0.05,
            dist_merge: 0.1,
            surface: SurfaceDetector::default(),
            split_radius: 0.8,
            merge_weighting: MergeWeighting::default(),
            min_age: 20,
            interval: 4,
            blend_steps: 20,
            merge_whole_neighborhood: true,
            near_wall_events: false,
            seed: 0,
            interface: None,
        }
    }
}

/// An invalid adaptivity setting: the field, its value and what is allowed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {allowed}")]
pub struct ConfigError {
    /// Field path (`adaptivity.dist_split`).
    pub field: &'static str,
    /// The value, printed.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

fn err(
    field: &'static str,
    value: impl std::fmt::Debug,
    allowed: impl Into<String>,
) -> ConfigError {
    ConfigError {
        field,
        value: format!("{value:?}"),
        allowed: allowed.into(),
    }
}

impl AdaptivityConfig {
    /// Checks ranges and the hysteresis relations.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let non_neg = |f: &'static str, v: Real| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(err(f, v, "must be a finite number >= 0"))
            }
        };
        for (f, t) in [
            ("adaptivity.energy_split", self.energy_split),
            ("adaptivity.energy_merge", self.energy_merge),
        ] {
            match t {
                EnergyThreshold::Absolute(v) => non_neg(f, v)?,
                EnergyThreshold::Percentile { percentile, floor } => {
                    if !(0.0..=100.0).contains(&percentile) {
                        return Err(err(f, t, "percentile must be in [0, 100]"));
                    }
                    non_neg(f, floor)?;
                }
            }
        }
        let inverted = match (self.energy_merge, self.energy_split) {
            (EnergyThreshold::Absolute(m), EnergyThreshold::Absolute(s)) => m >= s,
            (
                EnergyThreshold::Percentile { percentile: m, .. },
                EnergyThreshold::Percentile { percentile: s, .. },
            ) => m >= s,
            _ => false,
        };
        if inverted {
            return Err(err(
                "adaptivity.energy_merge",
                self.energy_merge,
                format!(
                    "must be below energy_split = {:?} (hysteresis)",
                    self.energy_split
                ),
            ));
        }
        non_neg("adaptivity.dist_split", self.dist_split)?;
        non_neg("adaptivity.dist_merge", self.dist_merge)?;
        if self.dist_merge <= self.dist_split {
            return Err(err(
                "adaptivity.dist_merge",
                self.dist_merge,
                format!(
                    "must be above dist_split = {} (hysteresis)",
                    self.dist_split
                ),
            ));
        }
        if let SurfaceDetector::Offset { threshold } = self.surface
            && !(threshold > 0.0 && threshold < 1.0)
        {
            return Err(err(
                "adaptivity.surface_threshold",
                threshold,
                "must be in (0, 1)",
            ));
        }
        if !(self.split_radius > 0.0 && self.split_radius <= 1.0) {
            return Err(err(
                "adaptivity.split_radius",
                self.split_radius,
                "must be in (0, 1]",
            ));
        }
        if self.interval == 0 {
            return Err(err("adaptivity.interval", self.interval, "must be >= 1"));
        }
        if let Some(t) = self.interface {
            if !(0.0..1.0).contains(&t.split) {
                return Err(err(
                    "adaptivity.interface_split",
                    t.split,
                    "must be in [0, 1)",
                ));
            }
            if !(t.merge >= 0.0 && t.merge <= t.split) {
                return Err(err(
                    "adaptivity.interface_merge",
                    t.merge,
                    format!("must be in [0, interface_split = {}] (hysteresis)", t.split),
                ));
            }
        }
        if self.blend_steps == 0 {
            return Err(err(
                "adaptivity.blend_steps",
                self.blend_steps,
                "must be >= 1",
            ));
        }
        Ok(())
    }

    /// The distance field stops at this value, the next number above the larger distance
    /// threshold: the decision only asks whether `d < dist_split` and `d > dist_merge`, and
    /// a value below the cap is exact (every prefix of a shortest path below the cap is
    /// itself below it), so a particle at the cap is correctly "deeper than both". Measured
    /// at 120k particles (dam-break column, thresholds 0 / 0.05 m), against a cap one support
    /// higher: 6 -> 4 sweeps.
    pub fn distance_cap(&self) -> Real {
        self.dist_split.max(self.dist_merge).next_up()
    }

    fn runs(&self, step: u64) -> bool {
        step.is_multiple_of(self.interval as u64)
    }
}

/// Validates `config`, registers the criteria columns (so they can be recorded from the first
/// frame) and adds the four passes of Algorithm 2 to `sim`.
pub fn install(sim: &mut Simulation, config: AdaptivityConfig) -> Result<(), ConfigError> {
    config.validate()?;
    let p = sim.particles_mut();
    p.register_column(SURFACE_COLUMN, 0.0);
    p.register_column(DISTANCE_COLUMN, 0.0);
    p.register_column(ENERGY_COLUMN, 0.0);
    p.register_column(BIRTH_COLUMN, NEVER);
    if config.interface.is_some() {
        p.register_column(INTERFACE_COLUMN, 0.0);
    }
    for pass in passes(config) {
        sim.add_pass(pass);
    }
    Ok(())
}

/// The four passes (five with the interface criterion), in pipeline order.
pub fn passes(config: AdaptivityConfig) -> Vec<Box<dyn Pass>> {
    let mut v: Vec<Box<dyn Pass>> = vec![
        Box::new(SurfacePass { config }),
        Box::new(DistanceFieldPass {
            config,
            last: Default::default(),
        }),
        Box::new(WaveletEnergyPass { config }),
    ];
    if config.interface.is_some() {
        v.push(Box::new(MaterialInterfacePass { config }));
    }
    v.push(Box::new(SplitMergePass {
        config,
        last: Default::default(),
        blends: Vec::new(),
    }));
    v
}

/// Algorithm 2 line 1: writes the `surface` column.
pub struct SurfacePass {
    config: AdaptivityConfig,
}

impl Pass for SurfacePass {
    fn name(&self) -> &'static str {
        "surface detection"
    }
    fn stage(&self) -> Stage {
        Stage::BeforeDensity
    }
    fn should_run(&self, step: u64) -> bool {
        self.config.runs(step)
    }
    fn run(&mut self, ctx: &StepContext<'_>, p: &mut Particles) -> Result<PassOutcome, StepError> {
        let volume: Vec<Real> = (p.mass.par_iter().zip(&p.density))
            .map(|(m, r)| m / r)
            .collect();
        let mut flags = vec![false; p.len()];
        {
            let mut scratch = None;
            let lists = lists_for(ctx, p, &mut scratch);
            let nb = Neighborhood::of_step(ctx, p, lists);
            detect_surface(&nb, &volume, self.config.surface, &mut flags);
        }
        let c = p.register_column(SURFACE_COLUMN, 0.0);
        (p.column_mut(c).par_iter_mut().zip(&flags))
            .for_each(|(o, f)| *o = if *f { 1.0 } else { 0.0 });
        Ok(PassOutcome::default())
    }
}

/// Algorithm 2 line 2: writes the `surface_distance` column from the `surface` column.
pub struct DistanceFieldPass {
    config: AdaptivityConfig,
    last: crate::criterion::DistanceField,
}

impl DistanceFieldPass {
    /// Statistics of the last evaluation (iterations, particles below the cap).
    pub fn last(&self) -> crate::criterion::DistanceField {
        self.last
    }
}

impl Pass for DistanceFieldPass {
    fn name(&self) -> &'static str {
        "distance field"
    }
    fn stage(&self) -> Stage {
        Stage::BeforeDensity
    }
    fn should_run(&self, step: u64) -> bool {
        self.config.runs(step)
    }
    fn run(&mut self, ctx: &StepContext<'_>, p: &mut Particles) -> Result<PassOutcome, StepError> {
        let sc = p.register_column(SURFACE_COLUMN, 0.0);
        let surface: Vec<bool> = p.column(sc).par_iter().map(|s| *s > 0.5).collect();
        let mut d = vec![0.0; p.len()];
        {
            let mut scratch = None;
            let lists = lists_for(ctx, p, &mut scratch);
            let nb = Neighborhood::of_step(ctx, p, lists);
            let cap = self.config.distance_cap();
            self.last = distance_field(&nb, &surface, cap, &mut d);
        }
        let c = p.register_column(DISTANCE_COLUMN, 0.0);
        p.column_mut(c).copy_from_slice(&d);
        Ok(PassOutcome::default())
    }
}

/// Algorithm 2 line 3: writes the `wavelet_energy` column.
pub struct WaveletEnergyPass {
    config: AdaptivityConfig,
}

impl Pass for WaveletEnergyPass {
    fn name(&self) -> &'static str {
        "wavelet energy"
    }
    fn stage(&self) -> Stage {
        Stage::BeforeDensity
    }
    fn should_run(&self, step: u64) -> bool {
        self.config.runs(step)
    }
    fn run(&mut self, ctx: &StepContext<'_>, p: &mut Particles) -> Result<PassOutcome, StepError> {
        let mut e = vec![0.0; p.len()];
        {
            let mut scratch = None;
            let lists = lists_for(ctx, p, &mut scratch);
            let nb = Neighborhood::of_step(ctx, p, lists);
            wavelet_energy(&nb, &p.v, &p.mass, self.config.criterion, &mut e);
        }
        let c = p.register_column(ENERGY_COLUMN, 0.0);
        p.column_mut(c).copy_from_slice(&e);
        Ok(PassOutcome::default())
    }
}

/// Issue #8: writes the `material_interface` column ([`crate::criterion::material_interface`]).
pub struct MaterialInterfacePass {
    config: AdaptivityConfig,
}

impl Pass for MaterialInterfacePass {
    fn name(&self) -> &'static str {
        "material interface"
    }
    fn stage(&self) -> Stage {
        Stage::BeforeDensity
    }
    fn should_run(&self, step: u64) -> bool {
        self.config.runs(step)
    }
    fn run(&mut self, ctx: &StepContext<'_>, p: &mut Particles) -> Result<PassOutcome, StepError> {
        let mut chi = vec![0.0; p.len()];
        {
            let mut scratch = None;
            let lists = lists_for(ctx, p, &mut scratch);
            let nb = Neighborhood::of_step(ctx, p, lists);
            material_interface(&nb, &p.material, &mut chi);
        }
        let c = p.register_column(INTERFACE_COLUMN, 0.0);
        p.column_mut(c).copy_from_slice(&chi);
        Ok(PassOutcome::default())
    }
}

/// What the split/merge pass decided in its last run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Decision {
    /// Resolved split threshold (J/m).
    pub energy_split: Real,
    /// Resolved merge threshold (J/m).
    pub energy_merge: Real,
    /// Large particles split.
    pub splits: usize,
    /// Groups merged.
    pub merges: usize,
}

/// Algorithm 2 line 6: splits and merges by the criteria columns.
pub struct SplitMergePass {
    config: AdaptivityConfig,
    last: Decision,
    blends: Vec<Blend>,
}

impl SplitMergePass {
    /// The last decision.
    pub fn last(&self) -> Decision {
        self.last
    }

    /// The blends in progress.
    pub fn blends(&self) -> &[Blend] {
        &self.blends
    }

    /// `true` for every particle that is a donor or receiver of a blend in progress: it
    /// takes part in no new event until its blend is done.
    fn busy(&self, p: &Particles) -> Vec<bool> {
        let mut busy = vec![false; p.len()];
        if self.blends.is_empty() {
            return busy;
        }
        let at = index_by_id(p);
        let ids = self.blends.iter().flat_map(|b| {
            b.donors
                .iter()
                .map(|d| d.0)
                .chain(b.receivers.iter().copied())
        });
        for id in ids {
            if let Some(&k) = at.get(id.0 as usize).filter(|&&k| k != u32::MAX) {
                busy[k as usize] = true;
            }
        }
        busy
    }
}

/// Chooses the events of one step from the criteria (§4.3); particles flagged `busy` (in a
/// blend) take part in none. Pure: the pass and the tests call it alike.
pub fn decide(
    config: &AdaptivityConfig,
    nb: &Neighborhood<'_>,
    p: &Particles,
    busy: &[bool],
    split_count: usize,
    step: u64,
) -> (Events, Decision) {
    let energy = p.column(p.find_column(ENERGY_COLUMN).expect("installed"));
    let dist = p.column(p.find_column(DISTANCE_COLUMN).expect("installed"));
    let birth = p.column(p.find_column(BIRTH_COLUMN).expect("installed"));
    // A copy to select percentiles in, only when a threshold is one.
    let percentile = |t: EnergyThreshold| matches!(t, EnergyThreshold::Percentile { .. });
    let mut scratch = if percentile(config.energy_split) || percentile(config.energy_merge) {
        energy.to_vec()
    } else {
        Vec::new()
    };
    let es = config.energy_split.resolve(&mut scratch);
    let em = config.energy_merge.resolve(&mut scratch).min(es);
    let old = |i: usize| !busy[i] && step as Real - birth[i] >= config.min_age as Real;
    // Issue #8: the material interface, when configured (else it never splits nor blocks).
    let chi = config.interface.map(|t| {
        (
            t,
            p.column(p.find_column(INTERFACE_COLUMN).expect("installed")),
        )
    });
    let interface_split = |i: usize| chi.is_some_and(|(t, c)| c[i] > t.split);
    let interface_calm = |i: usize| chi.is_none_or(|(t, c)| c[i] <= t.merge);
    // Whether the near-wall rule lets particle `i` take part in an event: always with
    // `near_wall_events`, else only without a wall particle within its support (its list).
    let wall_allows =
        |i: usize| config.near_wall_events || nb.boundary.is_none_or(|(_, bl)| bl.of(i).is_empty());
    let splits: Vec<usize> = (0..p.len())
        .filter(|&i| {
            p.layer[i] == Layer::Large
                && old(i)
                && (energy[i] > es || dist[i] < config.dist_split || interface_split(i))
                && wall_allows(i)
        })
        .collect();
    let mergeable: Vec<bool> = (0..p.len())
        .map(|i| {
            p.layer[i] == Layer::Small
                && old(i)
                && energy[i] < em
                && dist[i] > config.dist_merge
                && interface_calm(i)
                && wall_allows(i)
        })
        .collect();
    // Whole neighbourhood (within h_L): a Small particle merges only where every Small
    // neighbour may merge too, so Large particles form inside regions that coarsen as a
    // whole instead of one at a time among Small ones, where the two-scale density sum of
    // a lone Large particle is biased low and its pressure kicks it (see the hysteresis test).
    let h_large = nb.layers.support[Layer::Large.index()];
    let mergeable: Vec<bool> = if config.merge_whole_neighborhood {
        (0..p.len())
            .into_par_iter()
            .map(|i| {
                mergeable[i]
                    && nb.lists.of(i).iter().all(|j| {
                        let j = j as usize;
                        p.layer[j] == Layer::Large
                            || mergeable[j]
                            || nb.domain.separation(nb.x[i], nb.x[j]).length_squared()
                                >= h_large * h_large
                    })
            })
            .collect()
    } else {
        mergeable
    };
    let h_small = nb.layers.support[Layer::Small.index()];
    let mut claimed = vec![false; p.len()];
    let mut merges = Vec::new();
    let mut partners: Vec<(Real, u32, usize)> = Vec::new();
    for i in (0..p.len()).filter(|&i| mergeable[i]) {
        if claimed[i] {
            continue;
        }
        partners.clear();
        partners.extend(nb.lists.of(i).iter().filter_map(|j| {
            let j = j as usize;
            let r2 = nb.domain.separation(nb.x[i], nb.x[j]).length_squared();
            // Particles of different materials never merge (issue #8).
            let same = p.material[j] == p.material[i];
            (same && mergeable[j] && !claimed[j] && r2 < h_small * h_small)
                .then_some((r2, p.id[j].0, j))
        }));
        if partners.len() + 1 < split_count {
            continue;
        }
        partners.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut group = vec![i];
        group.extend(partners[..split_count - 1].iter().map(|t| t.2));
        for &g in &group {
            claimed[g] = true;
        }
        merges.push(group);
    }
    let decision = Decision {
        energy_split: es,
        energy_merge: em,
        splits: splits.len(),
        merges: merges.len(),
    };
    (
        Events {
            splits,
            merges,
            ..Events::default()
        },
        decision,
    )
}

/// Clearance of a child from every wall particle, in wall sampling spacings. A wall sampled
/// on a lattice of spacing `s` has its surface `s / 2` in front of the first layer; a point on
/// the surface midway between four wall particles is `sqrt(3) / 2 s` from each, so a
/// clearance of `sqrt(3) / 2` leaves no point behind the surface.
const WALL_CLEARANCE: Real = 0.866;

/// Shrinks the child radius of splits next to walls, and drops the splits of parents too close
/// to a wall for children to fit ([`wall_safe_split_radius`]: every child at least
/// [`WALL_CLEARANCE`] wall sampling spacings `cbrt(V_b)` from every wall particle, i.e. not
/// behind the wall surface; children at least a quarter of the Small spacing from their
/// parent). The walls within a parent's support are those of its wall list; without lists (a
/// pass before this one changed the store) nothing changes. Measured on the adaptive Martin &
/// Moyce run (8 across, to t = 0.08 s): children born behind a wall surface 468 without this,
/// 25 with it; a clearance of a whole wall spacing left none but packed the children of the
/// first layer and raised the adaptive front difference to the fine run from 4.65 % to
/// 8.26 % (`sph bench accuracy --quick`); with this clearance it is 4.83 %.
fn keep_children_off_walls(
    ctx: &StepContext<'_>,
    p: &Particles,
    mut events: Events,
    radius: Real,
) -> Events {
    let Some(bnb) = ctx.boundary_neighbors else {
        return events;
    };
    let (domain, walls) = (&ctx.params.domain, ctx.boundary);
    let min_radius = 0.25 * ctx.layers.spacing[Layer::Small.index()];
    let radii: Vec<Option<Real>> = events
        .splits
        .par_iter()
        .map(|&i| {
            let near = bnb.of(i).iter().map(|b| {
                let b = b as usize;
                let d = domain.separation(p.x[i], walls.x[b]).length();
                (d, WALL_CLEARANCE * walls.volume[b].cbrt())
            });
            wall_safe_split_radius(radius, near, min_radius)
        })
        .collect();
    let (splits, split_radius) = events
        .splits
        .iter()
        .zip(&radii)
        .filter_map(|(&i, r)| r.map(|r| (i, r)))
        .unzip();
    events.splits = splits;
    events.split_radius = split_radius;
    events
}

impl Pass for SplitMergePass {
    fn name(&self) -> &'static str {
        "split/merge"
    }
    fn stage(&self) -> Stage {
        Stage::AfterVelocity
    }
    fn should_run(&self, step: u64) -> bool {
        self.config.runs(step) || !self.blends.is_empty()
    }
    fn run(&mut self, ctx: &StepContext<'_>, p: &mut Particles) -> Result<PassOutcome, StepError> {
        let n = ctx.params.split_count as usize;
        let (events, decision) = if self.config.runs(ctx.step) {
            let busy = self.busy(p);
            let mut scratch = None;
            let lists = lists_for(ctx, p, &mut scratch);
            let nb = Neighborhood::of_step(ctx, p, lists);
            decide(&self.config, &nb, p, &busy, n, ctx.step)
        } else {
            (Events::default(), Decision::default())
        };
        self.last = decision;
        if events.splits.is_empty() && events.merges.is_empty() && self.blends.is_empty() {
            return Ok(PassOutcome::default());
        }
        let settings = EventSettings {
            split_count: n,
            split_radius: self.config.split_radius * 0.5 * ctx.layers.spacing[0],
            weighting: self.config.merge_weighting,
            seed: self.config.seed,
            step: ctx.step,
            blend_steps: self.config.blend_steps,
            // With the events, when the lists are rebuilt anyway (`EventSettings`).
            remove_empty: self.config.runs(ctx.step),
        };
        let events = keep_children_off_walls(ctx, p, events, settings.split_radius);
        self.last.splits = events.splits.len();
        let applied = apply_events(p, &ctx.params.domain, &events, &settings, &mut self.blends);
        let c = p.register_column(BIRTH_COLUMN, NEVER);
        p.column_mut(c)[applied.children.start..applied.merged.end].fill(ctx.step as Real);
        Ok(PassOutcome {
            splits: events.splits.len() as u64,
            merges: events.merges.len() as u64,
        })
    }
}
