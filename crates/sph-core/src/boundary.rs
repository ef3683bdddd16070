//! Solid walls as boundary particles (Akinci, Ihmsen, Akinci, Solenthaler, Teschner 2012,
//! "Versatile rigid-fluid coupling for incompressible SPH", ACM TOG 31(4), eqs 4-5, 10).
//!
//! Each boundary particle `b` carries a volume `V_b` and contributes `rho0 V_b W` to fluid
//! density (eq 4/5 of Akinci et al.); see [`Boundary::set_lattice_volumes`] for how `V_b` is
//! chosen for lattice-sampled walls. The pressure force on a fluid particle uses
//! pressure mirroring (`p_b = p_i`, `rho_b = rho_i`) in the symmetric form of eq 14.

use crate::domain::Domain;
use crate::grid::{Chunk, NeighborLists};
use crate::kernel::Kernel;
use crate::lanes::{LANES, separations};
use crate::math::{Real, Vec3};
use crate::particles::Particles;
use crate::simd::Simd;
use rayon::prelude::*;

/// Static boundary particles.
#[derive(Clone, Debug, Default)]
pub struct Boundary {
    /// Positions (m).
    pub x: Vec<Vec3>,
    /// Volumes `V_b` (m^3).
    pub volume: Vec<Real>,
    /// Extrapolated wall pressure (Pa), [`crate::params::BoundaryModel::Adami2012`] only.
    pub pressure: Vec<Real>,
}

impl Boundary {
    /// Number of boundary particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// `true` without boundary particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Sets every volume to that of a lattice particle, `1 / sum_j W` over a lattice of
    /// `spacing` (see [`crate::kernel::lattice_sum`]). Walls here are sampled on a lattice at
    /// least one support thick, so every boundary particle a fluid particle sees has a full
    /// lattice neighbourhood in the wall's interior; Akinci's `1 / sum_k W_bk` over boundary
    /// neighbours alone would over-count the face layer (measured: 1.17 s^3 for a 2-layer
    /// wall, which compressed the first fluid row by several per cent).
    pub fn set_lattice_volumes(
        &mut self,
        kernel: crate::kernel::KernelKind,
        spacing: Real,
        support: Real,
    ) {
        let v = 1.0 / kernel.lattice_sum(spacing, support);
        self.volume = vec![v; self.x.len()];
        self.pressure = vec![0.0; self.x.len()];
    }

    /// Adami et al. 2012 eq 27 for a wall at rest: `p_w = (sum_f p_f W_wf + g . sum_f rho_f
    /// (x_w - x_f) W_wf) / sum_f W_wf`, 0 for a wall particle with no fluid neighbour.
    /// Negative values are clamped when the fluid clamps them.
    pub(crate) fn extrapolate_pressure<K: Kernel>(
        &mut self,
        k: &[K; 2],
        domain: &Domain,
        gravity: Vec3,
        clamp: bool,
        wall_to_fluid: &NeighborLists,
        fluid: &Particles,
    ) {
        let x = &self.x;
        self.pressure
            .par_iter_mut()
            .enumerate()
            .for_each(|(b, pb)| {
                let (mut sp, mut sw, mut sh) = (0.0, 0.0, Vec3::ZERO);
                for &f in wall_to_fluid.of(b) {
                    let f = f as usize;
                    let r_wf = domain.separation(x[b], fluid.x[f]);
                    let w = k[fluid.layer[f].index()].w(r_wf.length());
                    sp += fluid.pressure[f] * w;
                    sh += r_wf * (fluid.density[f] * w);
                    sw += w;
                }
                let p = if sw > 0.0 {
                    (sp + gravity.dot(sh)) / sw
                } else {
                    0.0
                };
                *pb = if clamp { p.max(0.0) } else { p };
            });
    }

    /// Separations `x_i - x_b` and volumes `V_b` of one chunk of `x_i`'s wall neighbours, on
    /// lanes (`crate::lanes`); a padding lane holds 0 and 0, so it adds exactly 0.
    #[inline(always)]
    pub(crate) fn gather<S: Simd, const PERIODIC: bool>(
        &self,
        s: S,
        domain: &Domain,
        xi: Vec3,
        chunk: &Chunk<LANES>,
    ) -> ([S::V; 3], S::V) {
        let mut vb = [0.0; LANES];
        crate::for_each_lane!(chunk, |l, b| {
            vb[l] = self.volume[b];
        });
        (
            separations::<S, PERIODIC>(s, domain, xi, &self.x, chunk),
            s.load(vb),
        )
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.x.capacity() * std::mem::size_of::<Vec3>()
            + self.volume.capacity() * std::mem::size_of::<Real>()
    }
}
