//! # sph-core
//!
//! Two-scale weakly compressible SPH after "A Hybrid Method for Adaptive SPH Fluid Simulation"
//! (the paper; equation numbers below are its own).
//!
//! - **Particles:** a structure-of-arrays store ([`Particles`]) that alone reorders and
//!   compacts its columns; two layers ([`Layer::Large`], [`Layer::Small`]) whose mass and
//!   support are fixed per scene ([`LayerParams`]).
//! - **Neighbour search:** a uniform grid over the domain with Morton-ordered cells and CSR
//!   neighbour lists shared by every pass ([`grid`]).
//! - **Kernels:** the paper's trio of Müller et al. 2003, cubic spline and Wendland C2
//!   ([`kernel`]).
//! - **Physics:** summation density with the symmetrised two-scale kernel (eq 4) or the
//!   continuity equation with delta-SPH diffusion ([`DensityMethod`]), Tait's
//!   equation (eq 13), symmetric pressure force (eq 14), viscosity (eq 15), Monaghan artificial
//!   viscosity, gravity; Akinci 2012 boundary particles; periodic axes.
//! - **Several fluids:** [`Material`]s in [`SimParams::materials`]; with two or more, the
//!   number-density form of Solenthaler & Pajarola 2008 adapted to two particle sizes
//!   ([`multifluid`]); a particle's material survives sorting, split and merge.
//! - **Time stepping:** symplectic Euler with a fixed or CFL-adaptive step; non-finite values,
//!   CFL violations and supersonic particles are returned as [`StepError`].
//! - **Reference cases:** the scenes and error measures of the validation tests and the
//!   accuracy benchmark ([`cases`]).
//! - **Extension:** [`Force`] and [`Pass`] plug in surface tension, refinement criteria and
//!   split/merge at the stages of Algorithm 2; unconfigured passes are never built.
//! - **Determinism:** every per-particle pass is a parallel map with a fixed neighbour order,
//!   and every reduction sums fixed chunks, so results are bitwise identical for any number of
//!   threads.
//!
//! This crate does no I/O.
//!
//! ```
//! use sph_core::{Domain, FluidBlock, Layer, SimParams, SimulationBuilder, Solid, Vec3};
//! let tank = Solid::Tank { min: Vec3::ZERO, max: Vec3::new(0.4, 0.1, 0.3), open_top: true };
//! let mut params = SimParams::new(Domain::new(Vec3::splat(-0.05), Vec3::new(0.45, 0.15, 0.4)), 0.01);
//! params.fluid.speed_of_sound = 15.0;
//! let mut sim = SimulationBuilder::new(params)
//!     .fluid_block(FluidBlock { min: Vec3::ZERO, max: Vec3::new(0.1, 0.1, 0.2),
//!                               layer: Layer::Large, velocity: Vec3::ZERO, material: 0 })
//!     .solid(tank)
//!     .build()?;
//! for _ in 0..10 {
//!     sim.step()?;
//! }
//! let p = sim.particles();
//! assert!(p.x.iter().all(|x| x.is_finite()));
//! println!("{}", sim.timings().table());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

mod advance;
pub mod air_resistance;
pub mod boundary;
pub mod builder;
pub mod cases;
pub mod checks;
pub(crate) mod continuity;
pub(crate) mod density;
pub mod domain;
pub mod energy;
pub mod eos;
pub mod error;
pub(crate) mod force;
pub mod grid;
pub mod interface;
pub mod kernel;
pub mod lanes;
pub mod material;
pub mod math;
pub mod multifluid;
pub mod params;
pub mod particles;
pub mod pass;
pub mod reduce;
pub mod refine;
pub mod rng;
pub mod shifting;
pub mod simd;
pub mod simulation;
pub mod timing;

pub use air_resistance::AirResistancePass;
pub use boundary::Boundary;
pub use builder::{BuildError, FluidBlock, SimulationBuilder, Solid};
pub use checks::{EnergyCheck, EnergyScale, LeavingDomain, RunChecks};
pub use domain::Domain;
pub use error::StepError;
pub use force::surface_tension::{self, SurfaceTensionConfig, SurfaceTensionModel};
pub use kernel::{Kernel, KernelKind};
pub use material::Material;
pub use math::{Real, Vec3};
pub use params::{
    BoundaryModel, DensityMethod, FluidParams, LayerParams, NegativePressure, ParamError,
    SimParams, TimeStepping, TwoScaleForm,
};
pub use particles::{ColumnId, Layer, NewParticle, ParticleId, Particles};
pub use pass::{Force, Pass, PassOutcome, Stage, StepContext};
pub use simulation::{Simulation, StepReport, pass_names};
pub use timing::{PassTiming, PassTimings};
