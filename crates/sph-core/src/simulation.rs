//! The solver: owns the particles, the boundary, the neighbour search and the pipeline of
//! Algorithm 2, and advances them one step at a time.

use crate::advance::{
    ACCELERATION_NOT_FINITE, OUTSIDE, POSITION_NOT_FINITE, VELOCITY_NOT_FINITE, advance,
};
use crate::boundary::Boundary;
use crate::builder::Solid;
use crate::checks::{Monitor, RunChecks};
use crate::continuity::advance_density;
use crate::density::density_and_pressure;
use crate::error::StepError;
use crate::force::{internal_forces, max_acceleration};
use crate::grid::{BuildPositions, NeighborGrid, NeighborLists, Neighbors, RelativeDisplacement};
use crate::kernel::Kernel;
use crate::math::Real;
use crate::multifluid::MaterialTable;
use crate::params::{
    BoundaryModel, DensityMethod, LayerParams, NegativePressure, SimParams, TimeStepping,
};
use crate::particles::{ParticleId, Particles};
use crate::pass::{Force, Pass, PassOutcome, Stage, StepContext};
use crate::reduce;
use crate::timing::PassTimings;
use crate::with_kernel;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Two layers share cells of the Large support (a 3x3x3 stencil for every query) when its
/// widened support is less than this many times the Small one's; above it the cells have the
/// Small support. Measured on `scenes/dam_break_adaptive.toml` to 0.1 s (list build per call,
/// Small cells -> shared cells, session 22): split into n = 2 (support ratio 1.24) 12.9 ->
/// 7.6 ms, n = 3 (1.40) 16.4 -> 8.5, n = 4 (1.53) 29.9 -> 20.0, n = 5 (1.65) 44.3 -> 24.4,
/// n = 6 (1.74) 35.1 -> 34.1, n = 8 (1.91) 51.3 -> 57.1: the two meet near 1.74. (With
/// Small cells a Large query gathers 125 cells of a few points each, and the gather, not the
/// distance tests, was most of the build.)
const SHARED_CELL_RATIO: Real = 1.7;

/// Names of the built-in passes, as they appear in [`PassTimings`].
pub mod pass_names {
    /// Grid update, Morton re-sort and neighbour lists.
    pub const NEIGHBOR_SEARCH: &str = "neighbour search";
    /// Density (eq 4) and pressure (eq 13).
    pub const DENSITY: &str = "density + pressure";
    /// Wall pressure extrapolation (Adami et al. 2012).
    pub const WALL_PRESSURE: &str = "wall pressure";
    /// Pressure, viscosity and gravity (eqs 14, 15).
    pub const FORCES: &str = "pressure + viscosity";
    /// Zeroth-order pressure-gradient correction at a Large/Small interface
    /// ([`crate::interface`]; only with `SimParams::interface_sweeps > 0` and both layers).
    pub const INTERFACE_CORRECTION: &str = "interface correction";
    /// Velocity update, advection, domain check; with them (one pass, `advance.rs`) the
    /// finiteness of accelerations, velocities and positions and the largest acceleration
    /// and speed for the next step size.
    pub const INTEGRATE: &str = "integration";
    /// What a step checks and reports beside the passes: the compression and wall checks,
    /// the step report's reductions, and the largest acceleration when an `AfterVelocity`
    /// pass runs between the velocity update and advection.
    pub const CHECKS: &str = "checks + step control";
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Number of the step just taken (1 for the first).
    pub step: u64,
    /// Simulated time after the step (s).
    pub time: Real,
    /// The step size used (s).
    pub dt: Real,
    /// Particles removed because they left the domain.
    pub removed: usize,
    /// Largest speed after the step (m/s).
    pub max_speed: Real,
    /// Mean of `|rho - rho0| / rho0` over the particles, from this step's density pass.
    pub mean_density_error: Real,
    /// Largest `rho / rho0 - 1` (compression).
    pub max_compression: Real,
    /// Particles per layer `[large, small]` after the step.
    pub per_layer: [usize; 2],
    /// Splits and merges of this step.
    pub refinement: PassOutcome,
}

/// A two-scale WCSPH simulation. Build it with [`crate::SimulationBuilder`].
pub struct Simulation {
    pub(crate) params: SimParams,
    pub(crate) layers: LayerParams,
    pub(crate) particles: Particles,
    pub(crate) boundary: Boundary,
    /// The walls and obstacles the boundary particles sample (for the wall-penetration check).
    solids: Vec<Solid>,
    /// Thickness of the solids' wall particles (m), for the penetration check.
    pub(crate) wall_thickness: Real,
    grid: NeighborGrid,
    boundary_grid: NeighborGrid,
    /// The cell width and search radius `grid` and `boundary_grid` were built with (see
    /// `fit_grid_to_layers`).
    grid_cell: (Real, Real),
    neighbors: Neighbors,
    boundary_neighbors: Neighbors,
    /// Wall-to-fluid lists (query: boundary particle), for [`BoundaryModel::Adami2012`].
    wall_to_fluid: NeighborLists,
    /// Scratch of the force pass: `p / rho^2` per particle.
    p_over_rho2: Vec<Real>,
    /// Scratch of the two-layer pair loops: the weights with the layers in their signs
    /// (`kernel::signed_by_layer`), filled by each pass that reads it.
    signed_weights: Vec<Real>,
    /// Scratch of the interface correction ([`crate::interface`]).
    interface: crate::interface::InterfaceScratch,
    /// Per-material constants (one entry for a single-fluid scene).
    materials: MaterialTable,
    /// Scratch of the multi-fluid density: rest volumes `m / rho0_k`.
    rest_volume: Vec<Real>,
    /// Where the Verlet lists of the last rebuild were built ([`SimParams::neighbor_skin`]);
    /// `None` when the lists are rebuilt at the next step.
    verlet: Option<Verlet>,
    /// Whether the last step split, merged or removed particles in a pass (particles that
    /// leave the domain do not count): the lists are rebuilt at the next step.
    events_last_step: bool,
    /// The step of the last event, and whether the event before it was in the step before:
    /// after an event the lists are built without a skin only when events came in
    /// consecutive steps (the next one would throw them away again); with
    /// `adaptivity.interval` 4 they serve until the next event (`neighbor_search`).
    events_at: (Option<u64>, bool),
    /// Scratch: the per-particle status of the advection pass (see `step`).
    status: Vec<u8>,
    /// Number of neighbour-list rebuilds (every step without a skin).
    rebuilds: u64,
    forces: Vec<Box<dyn Force>>,
    passes: Vec<Box<dyn Pass>>,
    timings: PassTimings,
    time: Real,
    step: u64,
    last_max_accel: Real,
    /// [`Simulation::fastest`] at the end of the last step (its report's `max_speed`), for the
    /// next step's time-step control; `None` once the particles may have changed.
    fastest_after_step: Option<(Real, Option<ParticleId>)>,
    removed_total: usize,
    /// The energy and leaving-domain checks ([`crate::checks`]).
    monitor: Monitor,
}

impl Simulation {
    pub(crate) fn from_parts(
        params: SimParams,
        particles: Particles,
        boundary: Boundary,
        solids: Vec<Solid>,
        wall_thickness: Real,
    ) -> Result<Self, crate::BuildError> {
        let layers = params.layers();
        let materials = MaterialTable::new(&params);
        let grid = NeighborGrid::new(params.domain, layers.max_support())?;
        let mut boundary_grid = grid.clone();
        boundary_grid.update(&boundary.x);
        Ok(Self {
            params,
            layers,
            particles,
            boundary,
            solids,
            wall_thickness,
            grid,
            boundary_grid,
            grid_cell: (layers.max_support(), layers.max_support()),
            neighbors: Neighbors::default(),
            boundary_neighbors: Neighbors::default(),
            wall_to_fluid: NeighborLists::default(),
            p_over_rho2: Vec::new(),
            signed_weights: Vec::new(),
            interface: Default::default(),
            materials,
            rest_volume: Vec::new(),
            verlet: None,
            events_last_step: false,
            events_at: (None, false),
            status: Vec::new(),
            rebuilds: 0,
            forces: Vec::new(),
            passes: Vec::new(),
            timings: PassTimings::default(),
            time: 0.0,
            step: 0,
            last_max_accel: 0.0,
            fastest_after_step: None,
            removed_total: 0,
            monitor: Monitor::default(),
        })
    }

    /// Adds a force (e.g. surface tension). Forces run in the order added.
    pub fn add_force(&mut self, f: Box<dyn Force>) {
        self.forces.push(f);
    }

    /// Adds a pass; passes of one stage run in the order added.
    pub fn add_pass(&mut self, p: Box<dyn Pass>) {
        self.passes.push(p);
    }

    /// Parameters.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Layer constants.
    pub fn layers(&self) -> &LayerParams {
        &self.layers
    }

    /// The particles (positions, velocities, density, pressure, layer, id, extra columns).
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// Mutable access to the particles, for embedding apps that edit state between steps.
    pub fn particles_mut(&mut self) -> &mut Particles {
        self.verlet = None;
        self.fastest_after_step = None;
        &mut self.particles
    }

    /// Sets [`SimParams::neighbor_skin`] (a fraction of the support; 0 rebuilds the lists
    /// every step).
    pub fn set_neighbor_skin(&mut self, skin: Real) -> Result<(), crate::BuildError> {
        let mut params = self.params.clone();
        params.neighbor_skin = skin;
        params.validate()?;
        self.params = params;
        self.verlet = None;
        Ok(())
    }

    fn set_grid(&mut self, grid: NeighborGrid, cell: (Real, Real)) {
        let mut boundary_grid = grid.clone();
        boundary_grid.update(&self.boundary.x);
        self.grid = grid;
        self.boundary_grid = boundary_grid;
        self.grid_cell = cell;
    }

    /// Cells for the supports of the layers present (plus the skin). When every particle is
    /// Small (a fully refined region, or a scene of Small particles) the cells have the Small
    /// support: cells of the Large one would hold `n` times the candidates a Small particle
    /// needs (measured on the adaptive dam break, all split, n = 8: 47 ms against 4.5 ms per
    /// search at the same count). With both layers present, the cells have the Large support
    /// and a 3x3x3 stencil when the Large widened support is less than
    /// [`SHARED_CELL_RATIO`] times the Small one, else the Small support and a 5x5x5 stencil
    /// ([`NeighborGrid::with_radius`]; a Small query then visits only the Large points of the
    /// outer ring). Changes only when a layer appears or disappears or the skin changes; if the
    /// finer grid would have too many cells, the full-support one stays, and if no grid holds
    /// the skin (a periodic axis shorter than twice the widened radius) the lists go without
    /// one. Returns the skin the grid holds.
    fn fit_grid_to_layers(&mut self, skin: Real) -> Real {
        let (h, radius) = self.supports_present();
        let (small, large) = (h + skin, radius + skin);
        let want = if large < SHARED_CELL_RATIO * small {
            (large, large)
        } else {
            (small, large)
        };
        if want == self.grid_cell {
            return skin;
        }
        let full = self.layers.max_support() + skin;
        let fitted = NeighborGrid::with_radius(self.params.domain, want.0, want.1)
            .map(|g| (g, want))
            .or_else(|_| NeighborGrid::new(self.params.domain, full).map(|g| (g, (full, full))));
        match fitted {
            Ok((grid, cell)) => {
                if cell != self.grid_cell {
                    self.set_grid(grid, cell);
                }
                skin
            }
            Err(_) if skin > 0.0 => self.fit_grid_to_layers(0.0),
            Err(e) => panic!("the full-support grid was validated at build: {e}"),
        }
    }

    /// The smallest and the largest support of the layers present.
    fn supports_present(&self) -> (Real, Real) {
        let support = self.layers.support;
        match self.particles.only_layer() {
            Some(l) => (support[l], support[l]),
            None => (support[0].min(support[1]), self.layers.max_support()),
        }
    }

    /// Neighbour-list rebuilds so far (one per step without a skin).
    pub fn neighbor_rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// The walls and obstacles of the scene, as built.
    pub fn solids(&self) -> &[Solid] {
        &self.solids
    }

    /// Boundary particles.
    pub fn boundary(&self) -> &Boundary {
        &self.boundary
    }

    /// Simulated time (s).
    pub fn time(&self) -> Real {
        self.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Particles removed so far because they left the domain.
    pub fn removed_total(&self) -> usize {
        self.removed_total
    }

    /// Enables the run checks of [`crate::checks`] (energy gain, particles leaving the
    /// domain), validated against the parameters; the energy baseline is the current state (or
    /// the state at the end of the gravity ramp).
    pub fn set_checks(&mut self, checks: RunChecks) -> Result<(), crate::ParamError> {
        checks.validate(&self.params)?;
        self.monitor = Monitor::new(checks, &self.params, &self.particles, self.time);
        Ok(())
    }

    /// The run checks in force.
    pub fn checks(&self) -> RunChecks {
        self.monitor.checks
    }

    /// The largest energy gain the energy check has seen, as a fraction of its reference
    /// energy (`None` while the check is off or has no baseline yet).
    pub fn largest_energy_gain(&self) -> Option<Real> {
        self.monitor.largest_gain
    }

    /// The fluid's kinetic, potential and elastic energy ([`crate::energy`]), with the
    /// gravity of the current time.
    pub fn energy(&self) -> crate::energy::Energy {
        crate::energy::measure(
            &self.params,
            self.params.gravity_at(self.time),
            &self.particles,
        )
    }

    /// Per-pass timings since the start (or the last [`Simulation::reset_timings`]).
    pub fn timings(&self) -> &PassTimings {
        &self.timings
    }

    /// Clears the timings.
    pub fn reset_timings(&mut self) {
        self.timings.clear();
    }

    /// The neighbours of the last step (exact: with a skin, the sure front of the Verlet lists
    /// and the pairs of the rest that passed the filter).
    pub fn neighbor_lists(&self) -> &Neighbors {
        &self.neighbors
    }

    /// The fluid-to-wall neighbours of the last step (exact, as [`Self::neighbor_lists`]).
    pub fn boundary_neighbor_lists(&self) -> &Neighbors {
        &self.boundary_neighbors
    }

    /// Names of the passes and forces that are built, in pipeline order.
    pub fn pipeline(&self) -> Vec<&'static str> {
        let mut v = vec![pass_names::NEIGHBOR_SEARCH];
        v.extend(
            self.passes
                .iter()
                .filter(|p| p.stage() == Stage::BeforeDensity)
                .map(|p| p.name()),
        );
        v.push(pass_names::DENSITY);
        if self.params.boundary_model == BoundaryModel::Adami2012 && !self.boundary.is_empty() {
            v.push(pass_names::WALL_PRESSURE);
        }
        v.push(pass_names::FORCES);
        v.extend(self.forces.iter().map(|f| f.name()));
        v.extend(
            self.passes
                .iter()
                .filter(|p| p.stage() == Stage::AfterVelocity)
                .map(|p| p.name()),
        );
        v.push(pass_names::INTEGRATE);
        v
    }

    /// Bytes held by particles, boundary, grids, neighbour lists and the step's scratch.
    pub fn memory_bytes(&self) -> usize {
        self.memory_parts().iter().map(|(_, b)| b).sum()
    }

    /// [`Simulation::memory_bytes`] by part, in bytes held (capacity, not length).
    pub fn memory_parts(&self) -> [(&'static str, usize); 8] {
        let real = std::mem::size_of::<Real>();
        [
            ("particles", self.particles.memory_bytes()),
            ("boundary", self.boundary.memory_bytes()),
            (
                "grids",
                self.grid.memory_bytes() + self.boundary_grid.memory_bytes(),
            ),
            ("fluid lists", self.neighbors.memory_bytes()),
            ("wall lists", self.boundary_neighbors.memory_bytes()),
            ("wall-to-fluid lists", self.wall_to_fluid.memory_bytes()),
            (
                "step scratch",
                (self.p_over_rho2.capacity()
                    + self.rest_volume.capacity()
                    + self.signed_weights.capacity())
                    * real
                    + self.status.capacity(),
            ),
            (
                "Verlet check",
                self.verlet.as_ref().map_or(0, Verlet::memory_bytes),
            ),
        ]
    }

    /// The smallest spacing among the particles present (for the CFL conditions).
    fn min_spacing(&self) -> Real {
        if self.particles.count_per_layer()[1] > 0 {
            self.layers.spacing[1]
        } else {
            self.layers.spacing[0]
        }
    }

    /// Largest speed and the particle that has it (first in store order on ties).
    fn fastest(&self) -> (Real, Option<ParticleId>) {
        let v = &self.particles.v;
        let best = (0..v.len())
            .into_par_iter()
            .map(|i| (v[i].length_squared(), i))
            .reduce(
                || (-1.0, usize::MAX),
                |a, b| {
                    if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
                        b
                    } else {
                        a
                    }
                },
            );
        if best.1 == usize::MAX {
            (0.0, None)
        } else {
            (best.0.sqrt(), Some(self.particles.id[best.1]))
        }
    }

    /// The step size for the next step, or a CFL violation for a fixed step.
    fn next_dt(&self) -> Result<Real, StepError> {
        let (vmax, fastest) = self.fastest_after_step.unwrap_or_else(|| self.fastest());
        let s = self.min_spacing();
        let c0 = self.params.fluid.speed_of_sound;
        if vmax > c0 {
            return Err(StepError::SupersonicParticle {
                id: fastest.unwrap_or(ParticleId(0)),
                speed: vmax,
                c0,
                step: self.step + 1,
                time: self.time,
            });
        }
        match self.params.time_stepping {
            TimeStepping::Fixed(dt) => {
                let cfl = dt * (c0 + vmax) / s;
                if cfl > self.params.cfl_limit {
                    return Err(StepError::CflViolation {
                        dt,
                        cfl,
                        limit: self.params.cfl_limit,
                        id: fastest.unwrap_or(ParticleId(0)),
                        speed: vmax,
                        step: self.step + 1,
                        time: self.time,
                    });
                }
                Ok(dt)
            }
            TimeStepping::Adaptive { cfl, max_dt } => Ok(self
                .params
                .stable_dt(cfl, s, vmax, self.last_max_accel)
                .min(max_dt)),
        }
    }

    /// The first of `n` particles whose `quantity` is not finite (`finite(i)` false), as an
    /// error.
    fn check_finite(
        &self,
        quantity: &'static str,
        n: usize,
        finite: impl Fn(usize) -> bool + Sync,
    ) -> Result<(), StepError> {
        match reduce::first_idx(n, |i| !finite(i)) {
            None => Ok(()),
            Some(i) => Err(StepError::NonFinite {
                quantity,
                id: self.particles.id[i],
                step: self.step + 1,
                time: self.time,
            }),
        }
    }

    /// Every particle's density against `rho0 (1 + max_compression)` of its own material, and
    /// against 0 ([`StepError::NonPositiveDensity`]); the first failing particle in store
    /// order is reported, whatever the thread count.
    fn check_compression(&self) -> Result<(), StepError> {
        let rest = &self.materials.rest_density;
        let rho_max: Vec<Real> = (rest.iter())
            .map(|r| r * (1.0 + self.params.max_compression))
            .collect();
        let density = &self.particles.density;
        let (table, material) = (&self.materials, &self.particles.material);
        let of = |i: usize| table.index(material, i);
        // One scan on the good path: a density that is not finite fails both comparisons.
        let Some(i) = reduce::first_idx(density.len(), |i| {
            !(density[i] > 0.0 && density[i] <= rho_max[of(i)])
        }) else {
            return Ok(());
        };
        // A density that is not finite anywhere is the error to report, before compression.
        self.check_finite("density", density.len(), |i| density[i].is_finite())?;
        let (id, step, time, rest) = (self.particles.id[i], self.step + 1, self.time, rest[of(i)]);
        Err(if density[i] <= 0.0 {
            StepError::NonPositiveDensity {
                id,
                density: density[i],
                rest,
                step,
                time,
            }
        } else {
            StepError::Overcompressed {
                id,
                compression: density[i] / rest - 1.0,
                limit: self.params.max_compression,
                step,
                time,
            }
        })
    }

    /// Whether the lists must be rebuilt: no Verlet lists, other particles, or some pair of
    /// particles (or a particle and a wall) that could be neighbours moved a skin or more
    /// relative to each other since they were built ([`RelativeDisplacement`]).
    fn verlet_stale(&mut self) -> bool {
        let x = &self.particles.x;
        let Some(v) = &mut self.verlet else {
            return true;
        };
        v.x.len() != x.len() || !v.check.lists_hold(&self.grid, x, &v.x, v.radius, v.skin)
    }

    /// The lists of this step. Without a skin they are built every step. With one
    /// ([`SimParams::neighbor_skin`]: Verlet lists, as molecular dynamics codes keep them),
    /// lists of radius `support + skin` are built when some pair of particles that could be
    /// neighbours has moved a skin relative to each other since the last build
    /// ([`RelativeDisplacement`]; not when one particle has moved half the skin: a collapsing
    /// column carries its neighbours along), and every step filters them to the exact lists
    /// of radius `support`, so every pass sees the pairs it would see without a skin. The filter copies
    /// the pairs closer than `support - skin` at the build (they cannot have left) and tests
    /// the others: ~0.6 x the neighbours at a skin of 0.1 of the support instead of the
    /// stencil's ~6 x. The store is re-sorted at
    /// rebuilds (when `resort_every > 0`). After a step whose passes split, merged or removed
    /// particles the lists are rebuilt, with the skin unless the last two events came in
    /// consecutive steps (then the next event would discard them: the criteria every step,
    /// `adaptivity.interval = 1`). Built without a skin after every event, and with the
    /// blends' donors removed 19 steps after their event, `scenes/dam_break_adaptive.toml`
    /// to 0.1 s built its lists 455 times in 638 steps (session 21).
    fn neighbor_search(&mut self) {
        let t = Instant::now();
        let rebuild = self.verlet_stale();
        let mut skin = if self.events_last_step && self.events_at.1 {
            0.0
        } else {
            self.params.neighbor_skin * self.supports_present().0
        };
        if rebuild {
            skin = self.fit_grid_to_layers(skin);
            self.grid.update(&self.particles.x);
            let every = self.params.resort_every as u64;
            if every > 0 && (skin > 0.0 || self.step.is_multiple_of(every)) {
                self.particles.permute(self.grid.order());
                self.grid.points_reordered();
            }
            self.rebuilds += 1;
        }
        // One walk over the stencil cells collects the fluid and the wall neighbours; the
        // wall-to-fluid lists are their transpose (same radius test, fluid in index order).
        let layer = &self.particles.layer;
        let x = &self.particles.x;
        let support = self.layers.support;
        // One layer present: one radius class, no per-candidate class lookup. (One closure,
        // inlined into the walk and the filter: through a function pointer, the two-layer
        // build paid an indirect call per candidate.)
        let only = self.particles.only_layer();
        let radii = only.map_or(0..2, |l| l..l + 1);
        let class = |i: usize| if only.is_some() { 0 } else { layer[i].index() };
        let adami =
            self.params.boundary_model == BoundaryModel::Adami2012 && !self.boundary.is_empty();
        if rebuild {
            // With a skin: radius `support + skin`, the pairs sure to stay neighbours until
            // the next rebuild first (`NeighborLists::build_verlet`).
            let (fluid, wall) = NeighborLists::build_verlet(
                &self.grid,
                x,
                class,
                &support[radii.clone()],
                skin,
                &self.boundary_grid,
                &self.boundary.x,
            );
            // The wall pressure takes the wall-to-fluid lists of the rebuild and skips the
            // pairs out of range (compact kernels: they add exactly zero).
            if adami {
                self.wall_to_fluid = wall.built().transpose(self.boundary.len());
            }
            (self.neighbors, self.boundary_neighbors) = (fluid, wall);
            self.verlet = (skin > 0.0).then(|| {
                // The positions' buffer of the last lists is reused.
                let mut x0 = self
                    .verlet
                    .take()
                    .map_or_else(BuildPositions::default, |v| v.x);
                x0.set(self.params.domain.min, x);
                Verlet {
                    x: x0,
                    skin,
                    radius: support[radii.clone()].iter().copied().fold(0.0, Real::max),
                    check: RelativeDisplacement::new(&self.grid, &self.boundary_grid),
                }
            });
        }
        Neighbors::filter_with_static(
            &mut self.neighbors,
            &mut self.boundary_neighbors,
            &self.params.domain,
            x,
            class,
            &support[radii],
            &self.boundary.x,
        );
        self.timings
            .record(pass_names::NEIGHBOR_SEARCH, t.elapsed());
    }

    /// Density and pressure (eqs 4, 13), and the Adami wall pressure where configured.
    /// With [`DensityMethod::Continuity`] the densities advance by `dt`.
    fn density_pass(&mut self, dt: Real) {
        let t = Instant::now();
        let layers = self.layers;
        let kernel = self.params.kernel;
        let gravity = self.params.gravity_at(self.time);
        with_kernel!(kernel, K => {
            let k = [K::new(layers.support[0]), K::new(layers.support[1])];
            let (nb, bnb) = (&self.neighbors, &self.boundary_neighbors);
            match self.params.density_method {
                DensityMethod::Summation => density_and_pressure(&k, &self.params, &self.materials, (&mut self.rest_volume, &mut self.signed_weights), nb, &self.boundary, bnb, &mut self.particles),
                // The force pass's scratch is free until the force pass.
                DensityMethod::Continuity { diffusion } => advance_density(&k, &self.params, &self.materials, diffusion, gravity, dt, nb, &self.boundary, bnb, &mut self.particles, (&mut self.p_over_rho2, &mut self.signed_weights)),
            }
        });
        self.timings.record(pass_names::DENSITY, t.elapsed());
        if self.params.boundary_model == BoundaryModel::Adami2012 && !self.boundary.is_empty() {
            let t = Instant::now();
            let clamp = self.params.fluid.negative_pressure == NegativePressure::Clamp;
            with_kernel!(kernel, K => {
                let k = [K::new(layers.support[0]), K::new(layers.support[1])];
                self.boundary.extrapolate_pressure(&k, &self.params.domain, self.params.gravity_at(self.time), clamp, &self.wall_to_fluid, &self.particles);
            });
            self.timings.record(pass_names::WALL_PRESSURE, t.elapsed());
        }
    }

    /// Pressure, viscosity and gravity (eqs 14, 15) into `a`.
    fn force_pass(&mut self) {
        let t = Instant::now();
        let layers = self.layers;
        let kernel = self.params.kernel;
        with_kernel!(kernel, K => {
            let k = [K::new(layers.support[0]), K::new(layers.support[1])];
            let (nb, bnb) = (&self.neighbors, &self.boundary_neighbors);
            internal_forces(&k, &self.params, &self.materials, self.params.gravity_at(self.time), nb, &self.boundary, bnb, &mut self.particles, (&mut self.p_over_rho2, &mut self.signed_weights));
            self.timings.record(pass_names::FORCES, t.elapsed());
            // Only where both layers meet in a single-fluid scene that asks for it.
            let sweeps = self.params.interface_sweeps;
            if sweeps > 0 && !self.materials.multi && !self.particles.count_per_layer().contains(&0) {
                let t = Instant::now();
                let p = &mut self.particles;
                let mut acc = std::mem::take(&mut p.a);
                crate::interface::correct(&k, sweeps, &self.params.domain, self.params.boundary_model, self.params.fluid.rest_density, nb, &self.boundary, bnb, p, &mut acc, &mut self.interface);
                p.a = acc;
                self.timings.record(pass_names::INTERFACE_CORRECTION, t.elapsed());
            }
        });
    }

    /// Benchmark hook: the neighbour search of a step (grid update, the Morton re-sort when
    /// the step count is due, the lists; with a skin, the filter and a rebuild only when the
    /// lists are stale) on the current state, without stepping. For the
    /// per-pass benchmarks of `sph-benches`; a simulation is advanced only by
    /// [`Simulation::step`].
    pub fn bench_neighbor_search(&mut self) {
        self.neighbor_search();
    }

    /// Benchmark hook: the density and pressure pass (and the wall pressure) on the current
    /// state and the lists of the last neighbour search, without stepping.
    pub fn bench_density(&mut self) {
        // A zero step: the continuity form computes its rates and leaves the densities.
        self.density_pass(0.0);
    }

    /// Benchmark hook: the pressure + viscosity + gravity pass on the current state, densities
    /// and lists, without stepping (the accelerations are overwritten).
    pub fn bench_forces(&mut self) {
        self.force_pass();
    }

    fn run_passes(&mut self, stage: Stage, dt: Real) -> Result<PassOutcome, StepError> {
        let mut outcome = PassOutcome::default();
        let mut lists_valid = true;
        let n0 = self.particles.len();
        for pass in self.passes.iter_mut().filter(|p| p.stage() == stage) {
            if !pass.should_run(self.step) {
                continue;
            }
            let ctx = StepContext {
                params: &self.params,
                layers: &self.layers,
                neighbors: lists_valid.then_some(&self.neighbors),
                boundary: &self.boundary,
                boundary_neighbors: lists_valid.then_some(&self.boundary_neighbors),
                dt,
                step: self.step,
                time: self.time,
            };
            let t = Instant::now();
            let o = pass.run(&ctx, &mut self.particles)?;
            self.timings.record(pass.name(), t.elapsed());
            outcome.splits += o.splits;
            outcome.merges += o.merges;
            lists_valid &= self.particles.len() == n0 && o.splits == 0 && o.merges == 0;
            if !lists_valid {
                self.verlet = None;
                self.events_last_step = true;
                let (last, consecutive) = self.events_at;
                if last != Some(self.step) {
                    let after_last = last.map_or(consecutive, |l| l + 1 == self.step);
                    self.events_at = (Some(self.step), after_last);
                }
            }
        }
        Ok(outcome)
    }

    /// Advances one step of Algorithm 2.
    ///
    /// On error the step counter and the time are not advanced. A [`StepError::CflViolation`]
    /// or [`StepError::SupersonicParticle`] is found before anything changes, so the particles
    /// are those of the last good step; after the other errors the particles are partially
    /// advanced (re-sorted, densities recomputed, possibly velocities) and must not be written
    /// out as a valid frame. Stepping again repeats the error.
    ///
    /// Called from outside a rayon pool, the step runs on a worker of the global pool: its
    /// parallel passes then fork inside the pool, instead of each being a job sent in from
    /// outside that wakes a worker and then the caller (two cross-thread wake-ups per pass).
    pub fn step(&mut self) -> Result<StepReport, StepError> {
        if rayon::current_thread_index().is_none() {
            return rayon::scope(|_| self.step_on_worker());
        }
        self.step_on_worker()
    }

    /// [`Self::step`], on a rayon worker thread.
    fn step_on_worker(&mut self) -> Result<StepReport, StepError> {
        let t = Instant::now();
        let dt = self.next_dt()?;
        // The particles change from here on, also when the step fails.
        self.fastest_after_step = None;
        if self.materials.multi {
            let count = self.materials.rest_density.len();
            let m = &self.particles.material;
            if let Some(i) = reduce::first_idx(m.len(), |i| m[i] as usize >= count) {
                return Err(StepError::UnknownMaterial {
                    id: self.particles.id[i],
                    material: m[i],
                    count,
                    step: self.step + 1,
                });
            }
        }
        let mut checks = t.elapsed();
        self.neighbor_search();
        self.events_last_step = false;
        let mut refinement = self.run_passes(Stage::BeforeDensity, dt)?;

        // Density and pressure (eqs 4, 13), then the wall pressure.
        self.density_pass(dt);
        let t = Instant::now();
        self.check_compression()?;
        checks += t.elapsed();

        // Forces (eqs 14, 15, gravity), then the configured extra forces.
        self.force_pass();
        if !self.forces.is_empty() {
            let mut acc = std::mem::take(&mut self.particles.a);
            let ctx = StepContext {
                params: &self.params,
                layers: &self.layers,
                neighbors: Some(&self.neighbors),
                boundary: &self.boundary,
                boundary_neighbors: Some(&self.boundary_neighbors),
                dt,
                step: self.step,
                time: self.time,
            };
            for f in &mut self.forces {
                let t = Instant::now();
                f.apply(&ctx, &mut self.particles, &mut acc);
                self.timings.record(f.name(), t.elapsed());
            }
            self.particles.a = acc;
        }
        // The velocity update joins the advection pass (`advance`) unless a pass runs
        // between the two this step.
        let fused = !(self.passes.iter())
            .any(|p| p.stage() == Stage::AfterVelocity && p.should_run(self.step));
        let mut integrate = Duration::ZERO;
        if !fused {
            let t = Instant::now();
            // One scan on the good path: a component that is not finite makes the largest
            // magnitude infinite, and only then is the first such particle looked for.
            self.last_max_accel = max_acceleration(&self.particles.a);
            if !self.last_max_accel.is_finite() {
                let a = &self.particles.a;
                self.check_finite("acceleration", a.len(), |i| a[i].is_finite())?;
            }
            checks += t.elapsed();
            // Velocity (symplectic Euler, first half).
            let t = Instant::now();
            let p = &mut self.particles;
            p.v.par_iter_mut()
                .zip(p.a.par_iter())
                .for_each(|(v, a)| *v += *a * dt);
            integrate += t.elapsed();
            let after = self.run_passes(Stage::AfterVelocity, dt)?;
            refinement.splits += after.splits;
            refinement.merges += after.merges;
        }

        // Advection (after the velocity update when fused), the finiteness checks and the
        // domain check, in one pass: a status per particle.
        let t = Instant::now();
        let mut status = std::mem::take(&mut self.status);
        let p = &mut self.particles;
        let a = fused.then_some(&p.a[..]);
        let found = advance(&self.params.domain, dt, a, &mut p.x, &mut p.v, &mut status);
        if fused {
            self.last_max_accel = found.max_accel;
        }
        if found.not_finite > 0 {
            for (code, quantity) in [
                (ACCELERATION_NOT_FINITE, "acceleration"),
                (VELOCITY_NOT_FINITE, "velocity"),
                (POSITION_NOT_FINITE, "position"),
            ] {
                self.check_finite(quantity, status.len(), |i| status[i] != code)?;
            }
        }
        let removed = found.outside;
        // Looked up before the leaving particles are removed: the index is of this order.
        let fastest = found.fastest.map_or((0.0, None), |(v2, i)| {
            (v2.sqrt(), Some(self.particles.id[i]))
        });
        integrate += t.elapsed();
        let t = Instant::now();
        let time = self.time + dt;
        (self.monitor).after_advection(
            &self.params,
            &self.particles,
            (&self.solids, self.wall_thickness),
            removed,
            |i| status[i] == OUTSIDE,
            self.step + 1,
            time,
        )?;
        if removed > 0 {
            let keep: Vec<bool> = status.iter().map(|&s| s != OUTSIDE).collect();
            self.particles.retain(&keep);
            // Rebuilt at the next step, with the skin: particles leave rarely (a splash over
            // an open tank's rim), unlike the splits and merges of every adaptivity step.
            self.verlet = None;
            self.removed_total += removed;
        }
        self.status = status;
        self.timings.record(pass_names::INTEGRATE, integrate);

        self.time += dt;
        self.step += 1;
        let n = self.particles.len();
        let rho = &self.particles.density;
        let (table, material) = (&self.materials, &self.particles.material);
        let rho0 = |i: usize| table.rest_density[table.index(material, i)];
        let (error_sum, max_compression) = reduce::sum_and_max_idx(n, |i| {
            let e = rho[i] / rho0(i) - 1.0;
            (e.abs(), e)
        });
        let mean_density_error = if n == 0 { 0.0 } else { error_sum / n as Real };
        self.fastest_after_step = Some(fastest);
        let max_speed = fastest.0;
        checks += t.elapsed();
        self.timings.record(pass_names::CHECKS, checks);
        Ok(StepReport {
            step: self.step,
            time: self.time,
            dt,
            removed,
            max_speed,
            mean_density_error,
            max_compression,
            per_layer: self.particles.count_per_layer(),
            refinement,
        })
    }

    /// Steps until the simulated time reaches `t_end` (s); returns the last report.
    pub fn run_until(&mut self, t_end: Real) -> Result<Option<StepReport>, StepError> {
        let mut last = None;
        while self.time < t_end - 1e-12 {
            last = Some(self.step()?);
        }
        Ok(last)
    }
}

/// The state of the Verlet lists (held by `neighbors` and `boundary_neighbors`,
/// [`NeighborLists::build_verlet`]): the positions they were built at, the skin, the largest
/// pair radius, and the check of their relative displacements.
struct Verlet {
    x: BuildPositions,
    skin: Real,
    radius: Real,
    check: RelativeDisplacement,
}

impl Verlet {
    fn memory_bytes(&self) -> usize {
        self.x.memory_bytes() + self.check.memory_bytes()
    }
}

#[allow(dead_code)]
fn assert_send() {
    fn is_send<T: Send>() {}
    is_send::<Simulation>();
}

/// Kernel instances of both layers, for passes outside this crate that evaluate kernels.
pub fn layer_kernels<K: Kernel>(layers: &LayerParams) -> [K; 2] {
    [K::new(layers.support[0]), K::new(layers.support[1])]
}
