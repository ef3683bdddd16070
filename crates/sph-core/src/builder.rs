//! Building a simulation in code: fluid blocks on a lattice, tanks and box obstacles sampled
//! with boundary particles.

use crate::boundary::Boundary;
use crate::grid::GridError;
use crate::math::{Real, Vec3};
use crate::params::{ParamError, SimParams};
use crate::particles::{Layer, NewParticle, Particles};
use crate::rng::SplitMix64;
use crate::simulation::Simulation;

/// A box of fluid filled on a cubic lattice of its layer's spacing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidBlock {
    /// Lower corner (m).
    pub min: Vec3,
    /// Upper corner (m).
    pub max: Vec3,
    /// Layer of its particles.
    pub layer: Layer,
    /// Initial velocity (m/s).
    pub velocity: Vec3,
    /// Material index: 0 without a material table, else an index into
    /// [`SimParams::materials`]. Its particles have the material's rest density and the mass
    /// [`SimParams::particle_mass`].
    pub material: u16,
}

/// A solid sampled with boundary particles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Solid {
    /// A tank whose inner faces are the given box: walls on every non-periodic axis, the top
    /// (+z) face left open when `open_top`.
    Tank {
        /// Inner lower corner (m).
        min: Vec3,
        /// Inner upper corner (m).
        max: Vec3,
        /// Leave the +z face open.
        open_top: bool,
    },
    /// A solid box obstacle.
    Block {
        /// Lower corner (m).
        min: Vec3,
        /// Upper corner (m).
        max: Vec3,
    },
}

impl Solid {
    /// Whether `x` lies inside the solid material (not the fluid space of a tank).
    fn contains(&self, x: Vec3, periodic: [bool; 3]) -> bool {
        self.depth(x, periodic) > 0.0
    }

    /// How far `x` lies inside the solid material (m): beyond a tank's face (the farthest
    /// axis, periodic axes and an open top not counting), or to a block's nearest face;
    /// zero or negative outside.
    pub fn depth(&self, x: Vec3, periodic: [bool; 3]) -> Real {
        match *self {
            Solid::Tank { min, max, open_top } => (0..3)
                .filter(|&k| !periodic[k])
                .map(|k| {
                    let above = if k == 2 && open_top {
                        Real::NEG_INFINITY
                    } else {
                        x[k] - max[k]
                    };
                    (min[k] - x[k]).max(above)
                })
                .fold(Real::NEG_INFINITY, Real::max),
            Solid::Block { min, max } => (0..3)
                .map(|k| (x[k] - min[k]).min(max[k] - x[k]))
                .fold(Real::INFINITY, Real::min),
        }
    }

    /// How far `x` lies inside the solid's wall particles, sampled `thickness` thick
    /// ([`SimulationBuilder`]): [`Solid::depth`], except that an open tank's walls end
    /// `thickness` above its rim, so a point beside them and higher up (a splash flying over
    /// the rim) is outside them, and one in that top band is no deeper than it is below
    /// their top.
    pub fn sampled_depth(&self, x: Vec3, periodic: [bool; 3], thickness: Real) -> Real {
        let depth = self.depth(x, periodic);
        match *self {
            Solid::Tank {
                max,
                open_top: true,
                ..
            } if !periodic[2] => depth.min(max.z + thickness - x.z),
            _ => depth,
        }
    }
}

/// Why a simulation could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// A parameter is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The neighbour grid does not fit.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// There is no fluid particle.
    #[error(
        "the scene has no fluid particles (every fluid block is empty or smaller than one spacing)"
    )]
    NoFluid,
    /// A fluid block extends outside the domain.
    #[error(
        "fluid block {block} ({min:?} .. {max:?}) extends outside the domain {dmin:?} .. {dmax:?}"
    )]
    FluidOutsideDomain {
        /// Index of the block.
        block: usize,
        /// Its lower corner.
        min: [Real; 3],
        /// Its upper corner.
        max: [Real; 3],
        /// Domain lower corner.
        dmin: [Real; 3],
        /// Domain upper corner.
        dmax: [Real; 3],
    },
    /// A fluid block overlaps a solid.
    #[error("fluid block {block} overlaps solid {solid}: {count} of its particles lie inside it")]
    FluidOverlapsSolid {
        /// Index of the block.
        block: usize,
        /// Index of the solid.
        solid: usize,
        /// Particles inside.
        count: usize,
    },
    /// A fluid block names a material the parameters do not have.
    #[error(
        "fluid block {block} has material {material}; allowed: 0 .. {count} (the indices of SimParams::materials, 0 without materials)"
    )]
    UnknownMaterial {
        /// Index of the block.
        block: usize,
        /// Its material index.
        material: u16,
        /// Number of materials (1 without a material table).
        count: usize,
    },
    /// A solid's walls reach outside the domain.
    #[error(
        "solid {solid} with walls {thickness} m thick reaches outside the domain; enlarge the domain by the wall thickness"
    )]
    SolidOutsideDomain {
        /// Index of the solid.
        solid: usize,
        /// Wall thickness (m).
        thickness: Real,
    },
}

/// Builds a [`Simulation`].
///
/// ```
/// use sph_core::{Domain, FluidBlock, Layer, SimParams, SimulationBuilder, Solid, Vec3};
/// let domain = Domain::new(Vec3::splat(-0.05), Vec3::new(0.45, 0.25, 0.45));
/// let params = SimParams::new(domain, 0.02);
/// let mut sim = SimulationBuilder::new(params)
///     .fluid_block(FluidBlock {
///         min: Vec3::ZERO,
///         max: Vec3::new(0.1, 0.2, 0.2),
///         layer: Layer::Large,
///         velocity: Vec3::ZERO,
///         material: 0,
///     })
///     .solid(Solid::Tank { min: Vec3::ZERO, max: Vec3::new(0.4, 0.2, 0.4), open_top: true })
///     .build()
///     .unwrap();
/// let report = sim.step().unwrap();
/// assert_eq!(report.step, 1);
/// assert_eq!(sim.particles().len(), 5 * 10 * 10);
/// for (name, t) in sim.timings().entries().iter().map(|e| (e.name, e.total)) {
///     println!("{name}: {t:?}");
/// }
/// ```
#[derive(Clone, Debug)]
#[must_use = "a builder does nothing until build() is called"]
pub struct SimulationBuilder {
    params: SimParams,
    blocks: Vec<FluidBlock>,
    solids: Vec<Solid>,
    boundary_spacing: Option<Real>,
    jitter: Real,
    seed: u64,
}

impl SimulationBuilder {
    /// Starts from parameters.
    pub fn new(params: SimParams) -> Self {
        Self {
            params,
            blocks: Vec::new(),
            solids: Vec::new(),
            boundary_spacing: None,
            jitter: 0.0,
            seed: 0,
        }
    }

    /// Adds a fluid block.
    pub fn fluid_block(mut self, b: FluidBlock) -> Self {
        self.blocks.push(b);
        self
    }

    /// Adds a solid.
    pub fn solid(mut self, s: Solid) -> Self {
        self.solids.push(s);
        self
    }

    /// Spacing of boundary particles (default: the smallest spacing of the fluid blocks).
    pub fn boundary_spacing(mut self, s: Real) -> Self {
        self.boundary_spacing = Some(s);
        self
    }

    /// Displaces every fluid particle by a uniform random offset of up to `fraction` of its
    /// spacing per axis, from `seed`.
    pub fn jitter(mut self, fraction: Real, seed: u64) -> Self {
        self.jitter = fraction;
        self.seed = seed;
        self
    }

    /// The lattice points of a block (cell centres of a spacing-`s` grid inside the box).
    pub fn lattice(min: Vec3, max: Vec3, s: Real) -> Vec<Vec3> {
        let n = ((max - min) / s + Vec3::splat(1e-9)).floor();
        let (nx, ny, nz) = (
            n.x.max(0.0) as usize,
            n.y.max(0.0) as usize,
            n.z.max(0.0) as usize,
        );
        let mut out = Vec::with_capacity(nx * ny * nz);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    out.push(min + (Vec3::new(i as Real, j as Real, k as Real) + 0.5) * s);
                }
            }
        }
        out
    }

    /// Boundary particles of one solid, `layers` thick at spacing `s`.
    fn sample_solid(&self, solid: &Solid, s: Real, thickness: Real) -> Vec<Vec3> {
        let d = &self.params.domain;
        let (lo, hi) = match *solid {
            Solid::Tank { min, max, .. } => {
                (min - Vec3::splat(thickness), max + Vec3::splat(thickness))
            }
            Solid::Block { min, max } => (min, max),
        };
        let (mut lo, mut hi) = (lo, hi);
        for k in 0..3 {
            if d.periodic[k] {
                lo[k] = d.min[k];
                hi[k] = d.max[k];
            }
        }
        Self::lattice(lo, hi, s)
            .into_iter()
            .filter(|&x| match *solid {
                Solid::Tank { .. } => solid.contains(x, d.periodic),
                // Only the shell a fluid particle can see.
                Solid::Block { min, max } => {
                    (0..3).any(|k| x[k] - min[k] < thickness || max[k] - x[k] < thickness)
                }
            })
            .collect()
    }

    /// Validates and builds.
    pub fn build(self) -> Result<Simulation, BuildError> {
        self.params.validate()?;
        let layers = self.params.layers();
        let d = self.params.domain;
        let mut particles = Particles::new();
        let mut rng = SplitMix64::new(self.seed);
        for (bi, b) in self.blocks.iter().enumerate() {
            let outside =
                (0..3).any(|k| b.min[k] < d.min[k] - 1e-12 || b.max[k] > d.max[k] + 1e-12);
            if outside {
                return Err(BuildError::FluidOutsideDomain {
                    block: bi,
                    min: b.min.to_array(),
                    max: b.max.to_array(),
                    dmin: d.min.to_array(),
                    dmax: d.max.to_array(),
                });
            }
            if b.material as usize >= self.params.material_count() {
                return Err(BuildError::UnknownMaterial {
                    block: bi,
                    material: b.material,
                    count: self.params.material_count(),
                });
            }
            let mass = self.params.particle_mass(b.material, b.layer);
            let rest_density = self.params.material_fluid(b.material).rest_density;
            let s = layers.spacing[b.layer.index()];
            let pts = Self::lattice(b.min, b.max, s);
            for (si, solid) in self.solids.iter().enumerate() {
                let count = pts
                    .iter()
                    .filter(|&&x| solid.contains(x, d.periodic))
                    .count();
                if count > 0 {
                    return Err(BuildError::FluidOverlapsSolid {
                        block: bi,
                        solid: si,
                        count,
                    });
                }
            }
            for x in pts {
                let x = if self.jitter > 0.0 {
                    let j = Vec3::new(
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                    );
                    d.wrap(x + j * self.jitter * s)
                } else {
                    x
                };
                particles.push(NewParticle {
                    x,
                    v: b.velocity,
                    mass,
                    layer: b.layer,
                    material: b.material,
                    density: rest_density,
                });
            }
        }
        if particles.is_empty() {
            return Err(BuildError::NoFluid);
        }
        let has_small = self.blocks.iter().any(|b| b.layer == Layer::Small);
        let sb = self.boundary_spacing.unwrap_or(if has_small {
            layers.spacing[1]
        } else {
            layers.spacing[0]
        });
        // Thick enough that the largest support sees a full wall.
        let thickness = (layers.max_support() / sb).ceil() * sb;
        let mut boundary = Boundary::default();
        for (si, solid) in self.solids.iter().enumerate() {
            let pts = self.sample_solid(solid, sb, thickness);
            if pts.iter().any(|&x| !d.contains(x)) {
                return Err(BuildError::SolidOutsideDomain {
                    solid: si,
                    thickness,
                });
            }
            boundary.x.extend(pts);
        }
        boundary.set_lattice_volumes(self.params.kernel, sb, self.params.support_factor * sb);
        Simulation::from_parts(self.params, particles, boundary, self.solids, thickness)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Domain, FluidBlock, Layer, SimParams, Solid, Vec3};

    /// The penetration depth follows the sampled wall particles: an open tank's side wall
    /// ends one wall thickness above the rim, where its highest particles are; a splash
    /// beside it and higher up is outside it, though it is beyond the wall's inner face.
    #[test]
    fn an_open_tank_s_walls_end_where_their_particles_do() {
        let s = 0.01;
        let max = Vec3::new(0.4, 0.1, 0.3);
        let tank = Solid::Tank {
            min: Vec3::ZERO,
            max,
            open_top: true,
        };
        let domain = Domain::new(Vec3::splat(-0.05), Vec3::new(0.45, 0.15, 0.45));
        let sim = SimulationBuilder::new(SimParams::new(domain, s))
            .fluid_block(FluidBlock {
                min: Vec3::ZERO,
                max: Vec3::new(0.1, 0.1, 0.1),
                layer: Layer::Large,
                velocity: Vec3::ZERO,
                material: 0,
            })
            .solid(tank)
            .build()
            .unwrap();
        let thickness = sim.wall_thickness;
        let periodic = [false; 3];
        // The highest wall particles sit half a spacing below the walls' top.
        let top = sim
            .boundary()
            .x
            .iter()
            .map(|x| x.z)
            .fold(Real::MIN, Real::max);
        assert!(
            (top + 0.5 * s - (max.z + thickness)).abs() < 1e-9,
            "top {top}"
        );
        // In the side wall (y < 0), a spacing and a half below the walls' top: as deep as the
        // face depth there (half a spacing), capped by the distance to the top.
        let in_wall = Vec3::new(0.2, -0.5 * s, max.z + thickness - 1.5 * s);
        assert!((tank.sampled_depth(in_wall, periodic, thickness) - 0.5 * s).abs() < 1e-12);
        // In the top band, closer to the top than to the face: the distance to the top.
        let band = Vec3::new(0.2, -2.0 * s, max.z + thickness - 0.25 * s);
        assert!((tank.sampled_depth(band, periodic, thickness) - 0.25 * s).abs() < 1e-12);
        // Over the rim beside the wall: beyond the face (depth > 0), but outside the walls.
        let over = Vec3::new(0.2, -0.5 * s, max.z + thickness + 0.5 * s);
        assert!(tank.depth(over, periodic) > 0.0);
        assert!(tank.sampled_depth(over, periodic, thickness) < 0.0);
        // A closed tank and a block are as they were.
        let closed = Solid::Tank {
            min: Vec3::ZERO,
            max,
            open_top: false,
        };
        assert_eq!(
            closed.sampled_depth(over, periodic, thickness),
            closed.depth(over, periodic)
        );
    }
}
