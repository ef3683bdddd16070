//! Uniform neighbour grid with Morton-ordered cells, and CSR neighbour lists.
//!
//! **Invariant:** this module knows nothing of SPH. It works on positions, radii and a
//! [`Domain`] only.
//!
//! Cells have an edge of at least the largest search radius, so a query visits the 3x3x3 block
//! of cells around its own (fewer along a periodic axis with fewer than three cells). Particles
//! are ordered by the Morton code of their cell ([`NeighborGrid::order`]); the particle store
//! applies that order every few steps so neighbours sit close in memory.

pub mod morton;
mod neighbor_lists;

pub use neighbor_lists::NeighborLists;

use crate::domain::Domain;
use crate::math::{Real, Vec3};
use rayon::prelude::*;

/// Largest number of cells a grid may have (dense cell table of 8 bytes per cell).
pub const MAX_CELLS: u64 = 1 << 27;

/// A uniform grid over a [`Domain`], rebuilt from positions with [`NeighborGrid::update`].
#[derive(Clone, Debug)]
pub struct NeighborGrid {
    domain: Domain,
    origin: Vec3,
    inv_cell: Vec3,
    dims: [u32; 3],
    /// Point indices sorted by (Morton code of their cell, index).
    order: Vec<u32>,
    /// Morton code of each point's cell, indexed like `order`.
    keys: Vec<(u64, u32)>,
    /// `(start, count)` into `order` for each cell, by linear cell index.
    cells: Vec<(u32, u32)>,
}

/// Reason a grid cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GridError {
    /// The domain is too large for the cell size.
    #[error(
        "the domain {size:?} m with cell edge {cell} m needs {cells} grid cells; at most {max} are allowed (enlarge the particle spacing or shrink the domain)"
    )]
    TooManyCells {
        /// Domain size.
        size: [Real; 3],
        /// Requested cell edge.
        cell: Real,
        /// Cells needed.
        cells: u64,
        /// The limit, [`MAX_CELLS`].
        max: u64,
    },
    /// A periodic axis is shorter than twice the search radius, so a pair could see two images.
    #[error(
        "periodic axis {axis} is {length} m long; it must be at least twice the search radius, {min} m"
    )]
    PeriodicTooShort {
        /// 0, 1 or 2.
        axis: usize,
        /// Length of that axis.
        length: Real,
        /// Twice the radius.
        min: Real,
    },
}

impl NeighborGrid {
    /// A grid over `domain` whose cells are at least `cell` wide.
    pub fn new(domain: Domain, cell: Real) -> Result<Self, GridError> {
        let size = domain.size();
        let mut dims = [1u32; 3];
        let mut inv_cell = Vec3::ZERO;
        let mut total: u64 = 1;
        for k in 0..3 {
            if domain.periodic[k] {
                if size[k] < 2.0 * cell {
                    return Err(GridError::PeriodicTooShort {
                        axis: k,
                        length: size[k],
                        min: 2.0 * cell,
                    });
                }
                let n = (size[k] / cell).floor().max(1.0);
                dims[k] = n as u32;
                inv_cell[k] = n / size[k];
            } else {
                let n = (size[k] / cell).ceil().max(1.0) + 1.0;
                if n > (1u64 << 21) as Real {
                    total = u64::MAX;
                } else {
                    dims[k] = n as u32;
                }
                inv_cell[k] = 1.0 / cell;
            }
            total = total.saturating_mul(dims[k] as u64);
        }
        if total > MAX_CELLS {
            return Err(GridError::TooManyCells {
                size: size.to_array(),
                cell,
                cells: total,
                max: MAX_CELLS,
            });
        }
        Ok(Self {
            domain,
            origin: domain.min,
            inv_cell,
            dims,
            order: Vec::new(),
            keys: Vec::new(),
            cells: vec![(0, 0); total as usize],
        })
    }

    /// The domain the grid covers.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// Cells per axis.
    pub fn dims(&self) -> [u32; 3] {
        self.dims
    }

    /// Integer cell of a position, clamped into the grid.
    #[inline]
    pub fn cell_of(&self, x: Vec3) -> [u32; 3] {
        let c = (x - self.origin) * self.inv_cell;
        let mut out = [0u32; 3];
        for k in 0..3 {
            out[k] = (c[k].floor().max(0.0) as u32).min(self.dims[k] - 1);
        }
        out
    }

    #[inline]
    fn linear(&self, c: [u32; 3]) -> usize {
        (c[0] as usize)
            + self.dims[0] as usize * (c[1] as usize + self.dims[1] as usize * c[2] as usize)
    }

    /// Rebuilds the cell table for `x`.
    pub fn update(&mut self, x: &[Vec3]) {
        let n = x.len();
        let mut keys = std::mem::take(&mut self.keys);
        keys.clear();
        keys.par_extend(
            x.par_iter()
                .enumerate()
                .map(|(i, &p)| (morton::encode(self.cell_of(p)), i as u32)),
        );
        keys.par_sort_unstable();
        self.keys = keys;
        self.order.clear();
        self.order.par_extend(self.keys.par_iter().map(|k| k.1));
        self.fill_cells(x);
        debug_assert_eq!(self.order.len(), n);
    }

    /// Tells the grid that the points were just reordered by [`NeighborGrid::order`]: point
    /// `k` is now the one that was `order[k]`. The cell table stays valid.
    pub fn points_reordered(&mut self) {
        for (k, (o, key)) in self.order.iter_mut().zip(self.keys.iter_mut()).enumerate() {
            *o = k as u32;
            key.1 = k as u32;
        }
    }

    fn fill_cells(&mut self, x: &[Vec3]) {
        self.cells.par_iter_mut().for_each(|c| *c = (0, 0));
        let mut k = 0usize;
        while k < self.order.len() {
            let key = self.keys[k].0;
            let start = k;
            while k < self.order.len() && self.keys[k].0 == key {
                k += 1;
            }
            let cell = self.linear(self.cell_of(x[self.order[start] as usize]));
            self.cells[cell] = (start as u32, (k - start) as u32);
        }
    }

    /// Point indices in Morton order of their cells.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Calls `f(j)` for every point `j` in the cells around position `x`, in a fixed order
    /// (stencil cells z-major, then the points of a cell in grid order).
    #[inline]
    pub fn for_each_candidate(&self, x: Vec3, mut f: impl FnMut(u32)) {
        let c = self.cell_of(x);
        let (nz, cz) = self.axis_stencil(c, 2);
        let (ny, cy) = self.axis_stencil(c, 1);
        let (nx, cx) = self.axis_stencil(c, 0);
        for &z in &cz[..nz] {
            for &y in &cy[..ny] {
                let row = self.dims[0] as usize * (y as usize + self.dims[1] as usize * z as usize);
                for &xc in &cx[..nx] {
                    let (start, count) = self.cells[row + xc as usize];
                    for &j in &self.order[start as usize..(start + count) as usize] {
                        f(j);
                    }
                }
            }
        }
    }

    /// The distinct neighbouring coordinates of cell `c` along axis `k`.
    #[inline]
    fn axis_stencil(&self, c: [u32; 3], k: usize) -> (usize, [u32; 3]) {
        let d = self.dims[k];
        let ck = c[k];
        let mut out = [0u32; 3];
        let mut n = 0;
        if self.domain.periodic[k] {
            for off in [d - 1, 0, 1] {
                let v = (ck + off) % d;
                if !out[..n].contains(&v) {
                    out[n] = v;
                    n += 1;
                }
            }
        } else {
            let lo = ck.saturating_sub(1);
            let hi = (ck + 1).min(d - 1);
            for v in lo..=hi {
                out[n] = v;
                n += 1;
            }
        }
        (n, out)
    }

    /// Bytes held by the grid.
    pub fn memory_bytes(&self) -> usize {
        self.order.capacity() * 4 + self.keys.capacity() * 16 + self.cells.capacity() * 8
    }
}
