//! [`Scene`] → [`Simulation`].

use super::{FluidShape, Scene, SceneError};
use sph_core::{BuildError, FluidBlock, Simulation, SimulationBuilder};

impl Scene {
    /// Builds the simulation with every pass the scene configures; [`Simulation::pipeline`]
    /// then lists exactly the passes a run executes.
    pub fn build(&self) -> Result<Simulation, SceneError> {
        let mut sim = self.build_core()?;
        build_optional_passes(self, &mut sim)?;
        sim.set_checks(self.checks)
            .map_err(|e| SceneError::invalid(e.field, e.value, e.allowed))?;
        for f in &self.output.fields {
            if let Some(&col) = f
                .pass_columns()
                .iter()
                .find(|c| sim.particles().find_column(c).is_none())
            {
                return Err(SceneError::Unavailable(format!(
                    "output field \"{}\" needs the particle column `{col}`, which no built pass provides",
                    f.name()
                )));
            }
        }
        Ok(sim)
    }

    /// Builds the solver part only: particles, boundaries and the built-in passes, without
    /// the optional `[adaptivity]` and `[surface_tension]` passes.
    pub fn build_core(&self) -> Result<Simulation, SceneError> {
        let mut b = SimulationBuilder::new(self.params.clone()).jitter(self.jitter, self.seed);
        for r in &self.fluid {
            let (min, max) = r.shape.bounds();
            b = b.fluid_block(FluidBlock {
                min,
                max,
                layer: r.layer,
                velocity: r.velocity,
                material: r.material,
            });
        }
        for s in &self.solids {
            b = b.solid(s.solid);
        }
        if self.adaptivity.is_some() {
            // Walls at the finest spacing the run can reach: a Small particle then sees the
            // wall lattice a uniform fine run sees (measured on dam_break_adaptive.toml: walls
            // at the Large spacing fail their check at t = 0.503 s, at the Small one 0.650 s).
            b = b.boundary_spacing(self.params.layers().spacing[1]);
        }
        let mut sim = b.build().map_err(|e| self.build_error(e))?;
        self.shape_particles(&mut sim);
        Ok(sim)
    }

    /// Trims spheres out of their bounding boxes and adds initial velocity fields (a
    /// Taylor–Green vortex or a Rayleigh–Taylor interface mode).
    ///
    /// The builder pushes block after block in lattice order and nothing has reordered the
    /// store yet, so region `i` owns the next `lattice(bounds_i).len()` particles.
    fn shape_particles(&self, sim: &mut Simulation) {
        let needs_work = self.fluid.iter().any(|r| {
            matches!(r.shape, FluidShape::Sphere { .. })
                || r.taylor_green.is_some()
                || r.interface_mode.is_some()
        });
        if !needs_work {
            return;
        }
        let layers = *sim.layers();
        let p = sim.particles_mut();
        let mut keep = Vec::with_capacity(p.len());
        let mut k = 0;
        for r in &self.fluid {
            let (min, max) = r.shape.bounds();
            for lattice_point in
                SimulationBuilder::lattice(min, max, layers.spacing[r.layer.index()])
            {
                keep.push(r.shape.contains(lattice_point));
                if let Some(tg) = r.taylor_green {
                    p.v[k] += tg.velocity(p.x[k]);
                }
                if let Some(m) = r.interface_mode {
                    p.v[k] += m.velocity(p.x[k]);
                }
                k += 1;
            }
        }
        debug_assert_eq!(k, p.len(), "regions own every particle");
        if keep.iter().any(|k| !k) {
            p.retain(&keep);
        }
    }

    /// Names the scene objects in a solver error.
    fn build_error(&self, e: BuildError) -> SceneError {
        let region = |i: usize| {
            self.fluid
                .get(i)
                .map_or("a fluid region", |r| r.name.as_str())
        };
        let solid = |i: usize| self.solids.get(i).map_or("a solid", |s| s.name.as_str());
        SceneError::Build(match e {
            BuildError::FluidOverlapsSolid {
                block,
                solid: s,
                count,
            } => format!(
                "{} overlaps {}: {count} of its particles lie inside the solid (for a sphere, its bounding box is checked)",
                region(block),
                solid(s)
            ),
            BuildError::FluidOutsideDomain { block, .. } => {
                format!("{} extends outside the domain", region(block))
            }
            BuildError::SolidOutsideDomain {
                solid: s,
                thickness,
            } => format!(
                "the walls of {} are {thickness} m thick and reach outside the domain; enlarge the domain by that much",
                solid(s)
            ),
            other => other.to_string(),
        })
    }
}

/// Builds the optional passes of `fluid.shifting`, `[adaptivity]` and `[surface_tension]`
/// into `sim`.
///
/// `[adaptivity]` installs sph-wavelet's four passes (surface detection, distance field and
/// wavelet energy before density, split/merge after the velocity update; the solver's `n` is
/// already in [`sph_core::SimParams::split_count`]). `[surface_tension]` then installs the
/// colour-field pass, the force (when `sigma > 0`) and air resistance (when
/// `air_resistance > 0`), in that order, so air resistance follows split/merge as in
/// Algorithm 2. A scene without the tables builds none of them. Both configs were validated
/// with the scene; an error here names the scene field.
pub fn build_optional_passes(scene: &Scene, sim: &mut Simulation) -> Result<(), SceneError> {
    // Shifting first: it needs this step's lists, which a split or merge invalidates.
    if let Some(&c) = scene.shifting() {
        let pass = sph_core::shifting::ShiftingPass::new(c)
            .map_err(|e| SceneError::invalid(e.field, e.value, e.allowed))?;
        sim.add_pass(Box::new(pass));
    }
    if let Some(a) = &scene.adaptivity {
        sph_wavelet::install(sim, a.config)
            .map_err(|e| SceneError::invalid(e.field, e.value, e.allowed))?;
    }
    if let Some(st) = &scene.surface_tension {
        st.install(sim)
            .map_err(|e| SceneError::invalid(e.field, e.value, e.allowed))?;
    }
    Ok(())
}
