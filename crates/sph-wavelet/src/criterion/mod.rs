//! The refinement criteria of §4.1-4.2: the wavelet-transformed kinetic energy (eqs 9-11),
//! surface particles from the implicit surface (eq 12) and the approximate distance field
//! (Algorithm 1), and the wavelet-transformed material indicator of multi-fluid scenes
//! ([`interface`], issue #8). Each is a pure function over a [`Neighborhood`]; [`crate::refine`] wraps
//! them as passes that store their results in named particle columns.

pub mod distance_field;
pub mod interface;
pub mod surface;
pub mod wavelet_energy;

pub use distance_field::{DistanceField, distance_field};
pub use interface::{INTERFACE_COLUMN, material_interface};
pub use surface::{SurfaceDetector, detect_surface};
pub use wavelet_energy::{WaveletForm, mexican_hat, mexican_hat_lanes, wavelet_energy};

use sph_core::grid::{Chunk, NeighborGrid, NeighborLists, Neighbors};
use sph_core::lanes::{LANES, live_or, separations_in};
use sph_core::simd::{Lanes4, Simd};
use sph_core::{Boundary, Domain, Layer, LayerParams, Particles, Real, StepContext, Vec3};

/// Column of the wavelet-transformed energy `e^` (eq 11).
pub const ENERGY_COLUMN: &str = "wavelet_energy";
/// Column of the distance to the surface `d` (Algorithm 1), in metres.
pub const DISTANCE_COLUMN: &str = "surface_distance";
/// Column of the surface flag (1 on surface particles, 0 elsewhere).
pub const SURFACE_COLUMN: &str = "surface";

/// What a criterion reads: positions, layers and the fluid-fluid neighbour lists (pairs within
/// `max(h_i, h_j)`), plus the boundary particles when the step has them.
#[derive(Clone, Copy)]
pub struct Neighborhood<'a> {
    /// The simulation box (minimum-image separations).
    pub domain: &'a Domain,
    /// Per-layer support, spacing and mass.
    pub layers: &'a LayerParams,
    /// Positions.
    pub x: &'a [Vec3],
    /// Layers.
    pub layer: &'a [Layer],
    /// Fluid-fluid neighbour lists.
    pub lists: &'a Neighbors,
    /// Boundary particles and the fluid-boundary lists, if any.
    pub boundary: Option<(&'a Boundary, &'a Neighbors)>,
}

impl<'a> Neighborhood<'a> {
    /// Support radius of particle `i`.
    #[inline]
    pub fn h(&self, i: usize) -> Real {
        self.layers.support[self.layer[i].index()]
    }

    /// The view of a step, with `lists` standing in when the step's own lists are stale.
    pub fn of_step(
        ctx: &StepContext<'a>,
        p: &'a Particles,
        lists: &'a Neighbors,
    ) -> Neighborhood<'a> {
        Neighborhood {
            domain: &ctx.params.domain,
            layers: ctx.layers,
            x: &p.x,
            layer: &p.layer,
            lists,
            boundary: ctx.boundary_neighbors.map(|b| (ctx.boundary, b)),
        }
    }
}

/// Builds fluid-fluid neighbour lists as the solver does (pairs within `max(h_i, h_j)`), for
/// tests and for a pass that runs after the step's lists went stale.
pub fn build_lists(
    domain: &Domain,
    layers: &LayerParams,
    x: &[Vec3],
    layer: &[Layer],
) -> Neighbors {
    let mut grid = NeighborGrid::new(*domain, layers.max_support())
        .expect("the solver's grid fits, so this one does");
    grid.update(x);
    let h = |i: usize| layers.support[layer[i].index()];
    Neighbors::exact(NeighborLists::build(&grid, x, h, x, h, true))
}

/// The Mexican hat `psi(|x_ij| / s)` of eq 10 for the neighbours `chunk` (at most [`LANES`]
/// of them) of the particle at `xi`, one per lane: 0 outside the scale (`|x_ij| >= s`,
/// `inv_s2 = 1 / s^2`) and in the padding lanes of a short chunk. The terms of eq 9, shared by
/// the energy and the material-interface criteria, are summed on these lanes
/// ([`sph_core::simd`]).
#[inline(always)]
pub(crate) fn psi_lanes<S: Simd>(
    s: S,
    nb: &Neighborhood<'_>,
    xi: Vec3,
    chunk: &Chunk<LANES>,
    inv_s2: Real,
) -> S::V {
    let [dx, dy, dz] = separations_in(s, nb.domain, xi, nb.x, chunk);
    // `Vec3::length_squared`'s order, `(x x + y y) + z z`; a padding lane at `q^2 = 1`.
    let q2 = live_or(
        s,
        chunk,
        (dx * dx + dy * dy + dz * dz) * s.splat(inv_s2),
        1.0,
    );
    let one = s.splat(1.0);
    // Every lane evaluated, then masked (a select, not a branch).
    S::V::lt_select(q2, one, mexican_hat_lanes(s, q2.min(one)), s.splat(0.0))
}

/// Returns the step's neighbour lists, or freshly built ones if they are stale.
pub(crate) fn lists_for<'a>(
    ctx: &StepContext<'a>,
    p: &Particles,
    scratch: &'a mut Option<Neighbors>,
) -> &'a Neighbors {
    match ctx.neighbors {
        Some(l) => l,
        None => scratch.insert(build_lists(&ctx.params.domain, ctx.layers, &p.x, &p.layer)),
    }
}
