//! Solid walls as boundary particles (Akinci, Ihmsen, Akinci, Solenthaler, Teschner 2012,
//! "Versatile rigid-fluid coupling for incompressible SPH", ACM TOG 31(4), eqs 4-5, 10).
//!
//! Each boundary particle `b` carries a volume `V_b` and contributes `rho0 V_b W` to fluid
//! density (eq 4/5 of Akinci et al.); see [`Boundary::set_lattice_volumes`] for how `V_b` is
//! chosen for lattice-sampled walls. The pressure force on a fluid particle uses
//! pressure mirroring (`p_b = p_i`, `rho_b = rho_i`) in the symmetric form of eq 14.

use crate::domain::Domain;
use crate::grid::{Chunk, NeighborLists};
use crate::kernel::{Kernel, pair_pass};
use crate::lanes::{LANES, separations};
use crate::math::{Real, Vec3};
use crate::particles::Particles;
use crate::simd::{ParticleMap, Simd, par_map};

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
        // One fluid layer present: its kernel for every pair, no layer lookup per pair.
        let only = fluid.only_layer();
        let (single, layer) = (only.is_some(), only.unwrap_or(0));
        let map = WallPressure {
            k,
            layer,
            domain,
            gravity,
            clamp,
            lists: wall_to_fluid,
            x: &self.x,
            fluid,
        };
        pair_pass!(
            domain.is_periodic(),
            single,
            extrapolate::<K>(&map, &mut self.pressure)
        );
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

/// The inputs of [`Boundary::extrapolate_pressure`].
struct WallPressure<'a, K> {
    k: &'a [K; 2],
    /// The fluid layer present, when only one is.
    layer: usize,
    domain: &'a Domain,
    gravity: Vec3,
    clamp: bool,
    lists: &'a NeighborLists,
    x: &'a [Vec3],
    fluid: &'a Particles,
}

/// [`Boundary::extrapolate_pressure`] specialised on periodicity and on one fluid layer, in
/// parallel blocks compiled for the CPU's vector instructions ([`par_map`]). Each wall
/// particle's sums run over its list in order, one pair at a time, as before.
fn extrapolate<K: Kernel, const PERIODIC: bool, const SINGLE: bool>(
    map: &WallPressure<'_, K>,
    out: &mut [Real],
) {
    par_map(&Extrapolated::<K, PERIODIC, SINGLE>(map), out);
}

/// One wall particle's pressure, eq 27 of Adami et al. 2012.
struct Extrapolated<'w, 'a, K, const PERIODIC: bool, const SINGLE: bool>(&'w WallPressure<'a, K>);

impl<K: Kernel, const PERIODIC: bool, const SINGLE: bool> ParticleMap
    for Extrapolated<'_, '_, K, PERIODIC, SINGLE>
{
    type Out = Real;

    #[inline(always)]
    fn at<S: Simd>(&self, _: S, b: usize) -> Real {
        let m = self.0;
        let f = m.fluid;
        // Every column cut to the positions' length: one bounds check per pair.
        let n = f.x.len();
        let (x, pressure, density, layer) =
            (&f.x, &f.pressure[..n], &f.density[..n], &f.layer[..n]);
        let xb = m.x[b];
        let (mut sp, mut sw, mut sh) = (0.0, 0.0, Vec3::ZERO);
        m.lists.of(b).iter().for_each(|j| {
            let j = j as usize;
            let r_wf = m.domain.separation_as::<PERIODIC>(xb, x[j]);
            let kj = &m.k[if SINGLE { m.layer } else { layer[j].index() }];
            let w = kj.w(r_wf.length());
            sp += pressure[j] * w;
            sh += r_wf * (density[j] * w);
            sw += w;
        });
        let p = if sw > 0.0 {
            (sp + m.gravity.dot(sh)) / sw
        } else {
            0.0
        };
        if m.clamp { p.max(0.0) } else { p }
    }
}
