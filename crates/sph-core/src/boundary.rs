//! Solid walls as boundary particles (Akinci, Ihmsen, Akinci, Solenthaler, Teschner 2012,
//! "Versatile rigid-fluid coupling for incompressible SPH", ACM TOG 31(4), eqs 4-5, 10).
//!
//! Each boundary particle `b` carries a volume `V_b = 1 / sum_k W(x_b - x_k)` over its boundary
//! neighbours, so an irregular or multi-layer wall contributes `rho0 V_b W` to fluid density
//! without over-counting (eq 4/5 of Akinci et al.). The pressure force on a fluid particle uses
//! pressure mirroring (`p_b = p_i`, `rho_b = rho_i`) in the symmetric form of eq 14.

use crate::domain::Domain;
use crate::grid::{NeighborGrid, NeighborLists};
use crate::kernel::Kernel;
use crate::math::{Real, Vec3};
use crate::with_kernel;
use rayon::prelude::*;

/// Static boundary particles.
#[derive(Clone, Debug, Default)]
pub struct Boundary {
    /// Positions (m).
    pub x: Vec<Vec3>,
    /// Akinci volumes `V_b` (m^3).
    pub volume: Vec<Real>,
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

    /// Computes the Akinci volumes with the given kernel and support.
    pub fn compute_volumes(
        &mut self,
        kernel: crate::kernel::KernelKind,
        support: Real,
        domain: Domain,
    ) {
        if self.x.is_empty() {
            return;
        }
        let mut grid =
            NeighborGrid::new(domain, support).expect("boundary grid fits the domain grid");
        grid.update(&self.x);
        let lists = NeighborLists::build(&grid, &self.x, |_| support, &self.x, |_| support, true);
        let x = &self.x;
        self.volume = with_kernel!(kernel, K => {
            let k = K::new(support);
            (0..x.len())
                .into_par_iter()
                .map(|b| {
                    let s: Real = k.w_zero()
                        + lists.of(b).iter().map(|&j| k.w(domain.separation(x[b], x[j as usize]).length())).sum::<Real>();
                    1.0 / s
                })
                .collect()
        });
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.x.capacity() * std::mem::size_of::<Vec3>()
            + self.volume.capacity() * std::mem::size_of::<Real>()
    }
}
